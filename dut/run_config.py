"""The one configuration object of an environment run, handed down through pyuvm's ConfigDB.

The pytest/nox side builds an EnvConfig, serialises it into the SAMPLER_ENV_CONFIG environment
variable of the simulator process, and the base test puts it into ConfigDB under "env_config"
for every component. It sits at the bottom layer because every component reads it.
"""

from __future__ import annotations

import functools
import json
import os
import zlib
from dataclasses import asdict, dataclass, field

import numpy as np

from sampler_uvm.dut.model import SamplerConfig
from sampler_uvm.dut.ports import LEVELS, PortLevel
from sampler_uvm.dut.profile import PROFILE_DIR, DutProfile, load

ENV_VARIABLE = "SAMPLER_ENV_CONFIG"
SOURCE_PROFILES = ("none", "random", "bursts", "long_idles")
SINK_PROFILES = ("always", "random", "periodic", "long_stalls", "stall_when_full")
# checkers a run may leave unconnected, so that a fault proof reaches the one it is about when
# another would fire first on the same fault
CHECKERS = ("protocol", "handshake", "scoreboard", "accuracy", "latency")


@functools.cache
def _profile(name: str) -> DutProfile:
    return load(PROFILE_DIR / name)


@dataclass(frozen=True)
class Profile:
    """A valid-gap (source) or backpressure (sink) profile."""

    kind: str = "none"
    probability: float = 0.5  # random: chance of a gap / a stall each cycle
    period: int = 16  # bursts / periodic: cycle length
    duty: int = 12  # bursts / periodic: cycles on per period
    idle: int = 200  # long_idles / long_stalls: length of the long pause


@dataclass(frozen=True)
class EnvConfig:
    simulator: str = "verilator"
    level: str = "top"  # a key of dut.ports.LEVELS
    rtl: SamplerConfig = field(default_factory=SamplerConfig)
    seed: int = 1
    source: Profile = field(default_factory=Profile)
    sink: Profile = field(default_factory=lambda: Profile(kind="always"))
    count: int = 2000
    coverage_file: str = ""  # where the run writes its coverage database ("" = nowhere)
    repro: str = ""  # the command that reproduces this run, quoted in every failure
    checkers_off: tuple[str, ...] = ()  # names from CHECKERS
    source_valid_in_reset: bool = False  # the source breaks AXI4-Stream: tvalid through reset

    def __post_init__(self) -> None:
        if self.level not in LEVELS:
            raise ValueError(f"level must be one of {tuple(LEVELS)}, got {self.level!r}")
        if self.source.kind not in SOURCE_PROFILES:
            raise ValueError(f"source profile must be one of {SOURCE_PROFILES}, got "
                             f"{self.source.kind!r}")
        if self.sink.kind not in SINK_PROFILES:
            raise ValueError(f"sink profile must be one of {SINK_PROFILES}, got "
                             f"{self.sink.kind!r}")
        unknown = set(self.checkers_off) - set(CHECKERS)
        if unknown:
            raise ValueError(f"checkers_off names {sorted(unknown)}; valid: {CHECKERS}")

    @property
    def port_level(self) -> PortLevel:
        return LEVELS[self.level]

    @property
    def profile(self) -> DutProfile:
        """The profile of the level's DUT (profiles/ours/): its pins and localparams."""
        return _profile(self.port_level.profile)

    def rng(self, stream: str) -> np.random.Generator:
        """The run's random stream of one user (a sequence, the source's gaps, the sink's
        stalls), seeded from the run's seed and the stream's name: independent of every other,
        so what a sequence requests does not depend on when the drivers drew."""
        return np.random.default_rng([self.seed, zlib.crc32(stream.encode())])

    def to_json(self) -> str:
        return json.dumps(asdict(self))

    @classmethod
    def from_json(cls, text: str) -> EnvConfig:
        data = json.loads(text)
        return cls(**{**data, "rtl": SamplerConfig(**data["rtl"]),
                      "source": Profile(**data["source"]), "sink": Profile(**data["sink"]),
                      "checkers_off": tuple(data["checkers_off"])})

    @classmethod
    def from_environment(cls) -> EnvConfig:
        text = os.environ.get(ENV_VARIABLE)
        if text is None:
            raise RuntimeError(f"{ENV_VARIABLE} is not set: run environment tests through "
                               "sampler_uvm.env.runner (pytest tests/test_env.py)")
        return cls.from_json(text)
