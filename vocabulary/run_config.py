"""The one configuration object of an environment run, handed down through pyuvm's ConfigDB.

The pytest/nox side builds an EnvConfig, serialises it into the SAMPLER_ENV_CONFIG environment
variable of the simulator process, and the base test puts it into ConfigDB under "env_config"
for every component. It sits at the environment's lowest layer because every component reads
it.
"""

from __future__ import annotations

import functools
import json
import os
import zlib
from dataclasses import asdict, dataclass, field, fields
from enum import StrEnum

import numpy as np

from sampler_uvm.dut.model import SamplerConfig
from sampler_uvm.dut.ports import LEVELS, PortLevel, with_lanes
from sampler_uvm.dut.profile import PROFILE_DIR, DutProfile, load
from sampler_uvm.vocabulary.traffic import (
    SINK_PROFILES,
    SOURCE_PROFILES,
    AlwaysReady,
    NoGaps,
    Traffic,
)

ENV_VARIABLE = "SAMPLER_ENV_CONFIG"


class Checker(StrEnum):
    """The checkers a run may leave out, so that a fault proof reaches the one it is about when
    another would fire first on the same fault."""

    PROTOCOL = "protocol"
    HANDSHAKE = "handshake"
    SCOREBOARD = "scoreboard"
    ACCURACY = "accuracy"
    LATENCY = "latency"


@functools.cache
def _profile(name: str) -> DutProfile:
    return load(PROFILE_DIR / name)


@dataclass(frozen=True)
class EnvConfig:
    simulator: str = "verilator"
    level: str = "top"  # a key of dut.ports.LEVELS
    rtl: SamplerConfig = field(default_factory=SamplerConfig)
    seed: int = 1
    source: Traffic = field(default_factory=NoGaps)
    sink: Traffic = field(default_factory=AlwaysReady)
    count: int = 2000
    coverage_file: str = ""  # where the run writes its coverage database ("" = nowhere)
    repro: str = ""  # the command that reproduces this run, quoted in every failure
    checkers_off: tuple[Checker, ...] = ()  # Checker members or their names
    source_valid_in_reset: bool = False  # the source breaks AXI4-Stream: tvalid through reset
    lanes: int = 1  # requests per beat: more than one drives the lanes top (dut.ports)

    def __post_init__(self) -> None:
        if self.level not in LEVELS:
            raise ValueError(f"level must be one of {tuple(LEVELS)}, got {self.level!r}")
        with_lanes(LEVELS[self.level], self.lanes)  # lanes >= 1, and more only at the top
        SOURCE_PROFILES.check(self.source)
        SINK_PROFILES.check(self.sink)
        names = tuple(c.value for c in Checker)
        unknown = sorted(str(c) for c in self.checkers_off if c not in names)
        if unknown:
            raise ValueError(f"checkers_off names {unknown}; valid: {names}")
        object.__setattr__(self, "checkers_off", tuple(Checker(c) for c in self.checkers_off))

    def checks(self, checker: Checker) -> bool:
        return checker not in self.checkers_off

    @property
    def port_level(self) -> PortLevel:
        return with_lanes(LEVELS[self.level], self.lanes)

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
        return json.dumps({**{f.name: getattr(self, f.name) for f in fields(self)},
                           "rtl": asdict(self.rtl), "source": self.source.to_dict(),
                           "sink": self.sink.to_dict(),
                           "checkers_off": [c.value for c in self.checkers_off]})

    @classmethod
    def from_json(cls, text: str) -> EnvConfig:
        data = json.loads(text)
        return cls(**{**data, "rtl": SamplerConfig(**data["rtl"]),
                      "source": SOURCE_PROFILES.from_dict(data["source"]),
                      "sink": SINK_PROFILES.from_dict(data["sink"]),
                      "checkers_off": tuple(data["checkers_off"])})

    @classmethod
    def from_environment(cls) -> EnvConfig:
        text = os.environ.get(ENV_VARIABLE)
        if text is None:
            raise RuntimeError(f"{ENV_VARIABLE} is not set: run environment tests through "
                               "sampler_uvm.env.runner (pytest tests/test_env.py)")
        return cls.from_json(text)
