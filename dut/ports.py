"""The DUT top levels the environment drives. A port level is a
top level with its request and response ports and its model: TOP is axis_vndf_sampler,
GGX_BLOCK is axis_ggx_vndf (u given directly, a 64-bit tag echoed back). Their ports are read
from their profiles (profiles/ours/), the one description of each port's fields; the RTL reads
the same offsets from rtl/sampler_ports.vh and tests/test_ports.py checks that the two agree.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import cache, cached_property

import numpy as np

from sampler_uvm.dut import model
from sampler_uvm.dut.layout import Field, Lanes, Port
from sampler_uvm.dut.model import SamplerConfig
from sampler_uvm.dut.profile import PROFILE_DIR, DutProfile, load

ERROR_LSB = 64  # the error flag's bit in m_axis_tuser at both levels (rtl/sampler_ports.vh)


@dataclass(frozen=True)
class PortLevel:
    """A DUT top level: its profile (its pins, localparams and its ports' fields) and what the
    model says it answers."""

    name: str
    toplevel: str
    profile: str  # the profile file of its DUT, under profiles/
    u_given: bool  # u0, u1 come in the request (block) or from the Sobol stage (top)
    ids: tuple[str, ...] = field(default=())  # request fields the response echoes
    lanes: int = 1  # requests and responses per beat (a lanes top, LANES_TOPLEVEL)

    @cached_property
    def design(self) -> DutProfile:
        return load(PROFILE_DIR / self.profile)

    @property
    def request(self) -> Port:
        return self.design.input.port

    @property
    def response(self) -> Port:
        return self.design.output.port

    @cached_property
    def request_beats(self) -> Lanes:
        """How requests pack into the input's beats: one per lane."""
        return Lanes(self.request, self.lanes)

    @cached_property
    def response_beats(self) -> Lanes:
        return Lanes(self.response, self.lanes)

    def u(self, columns: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        """(u0, u1) as u32 of these requests: given, or the model's scrambled Sobol point."""
        if self.u_given:
            return columns["u0"].astype(np.uint64), columns["u1"].astype(np.uint64)
        return model.scrambled_sobol(columns["sample_index"], columns["pixel_id"])

    def expected(self, columns: dict[str, np.ndarray],
                 config: SamplerConfig) -> dict[str, np.ndarray]:
        """The model's response fields (int64 columns) to requests given as columns."""
        if self.u_given:
            m = model.ggx_vndf(columns["u0"], columns["u1"], columns["alpha"], columns["wi"],
                               config)
            error = model.ggx_vndf_error(columns["alpha"], columns["wi"], config)
        else:
            m, error = model.sample(columns["sample_index"], columns["pixel_id"],
                                    columns["alpha"], columns["wi"], config)
        m = np.asarray(m, dtype=np.int64)
        n = len(m)
        last = np.asarray(columns.get("last", np.zeros(n)), dtype=np.int64)
        out = {"m_x": m[:, 0], "m_y": m[:, 1], "m_z": m[:, 2], "pad": np.zeros(n, np.int64),
               "error": np.asarray(error, dtype=np.int64), "last": last}
        out.update({name: np.asarray(columns[name]).astype(np.int64) for name in self.ids})
        return {name: out[name] for name in self.response.names}


TOP = PortLevel("top", "axis_vndf_sampler", "ours/axis_vndf_sampler.toml", u_given=False,
                ids=("sample_index", "pixel_id"))
GGX_BLOCK = PortLevel("block", "axis_ggx_vndf", "ours/axis_ggx_vndf.toml", u_given=True,
                      ids=("tag",))
LEVELS = {level.name: level for level in (TOP, GGX_BLOCK)}
# the top's lanes side by side behind one handshake (rtl/axis_vndf_sampler_lanes.v): each lane
# has the top's ports and pins, the beat count of them
LANES_TOPLEVEL = "axis_vndf_sampler_lanes"


@cache
def with_lanes(level: PortLevel, lanes: int) -> PortLevel:
    """The port level with lanes requests per beat: the level itself for one, the lanes top for
    more (the top's level only: the lanes top is built of tops)."""
    if lanes < 1:
        raise ValueError(f"lanes must be 1 or more, got {lanes}")
    if lanes == 1:
        return level
    if level is not TOP:
        raise ValueError(f"lanes are the top's ({TOP.name!r}), not the {level.name!r} level's")
    return replace(level, toplevel=LANES_TOPLEVEL, lanes=lanes)


OWEN_SCRAMBLER_PROFILE = "ours/axis_owen_scrambler.toml"


def profile_ports(file: str) -> tuple[Port, Port]:
    """The (request, response) ports of a profile under profiles/."""
    design = load(PROFILE_DIR / file)
    return design.input.port, design.output.port

# The Sobol block's command and output beats (no profile: a command of (start, count) asks for
# count points, which the profile bench's one response per request does not describe).
SOBOL_REQUEST = Port((Field("start", "tdata", 0, 32), Field("count", "tdata", 32, 32)),
                     {"tdata": 64})
SOBOL_RESPONSE = Port((Field("x0", "tdata", 0, 32), Field("x1", "tdata", 32, 32),
                       Field("last", "tlast", 0, 1)), {"tdata": 64, "tlast": 1})
