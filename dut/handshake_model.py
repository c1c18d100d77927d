"""Cycle models of this project's two handshake blocks. The AXI-Stream shell of the sampler's
pipelines (axis_vndf_sampler, axis_ggx_vndf, axis_owen_scrambler; rtl/axis_pipeline_shell.v): a
free-running datapath whose responses enter an output FIFO of DEPTH entries, read into an output
register; s_axis_tready is a registered credit, high while fewer than DEPTH beats are
outstanding (taken and not handed over); rst clears the valid bits, the FIFO's count, the output
valid and the credits. The skid buffer (rtl/axis_skid_buffer.v): a beat passes straight through
unless the sink stalls, when the one taken waits in the skid register; s_axis_tready is
!skid_valid, a register; rst empties the skid.

From the tvalid the source drives and the tready the sink drives in each cycle a model predicts
the DUT's s_axis_tready and m_axis_tvalid of every cycle, so that a checker can name the cycle
where a bubble, a lost cycle or an early valid happens. Its state is unknown until the first
clock edge with rst high.
"""

from __future__ import annotations

from enum import StrEnum

SHELL_LATENCY = 2  # rtl/sampler_shell.vh: the FIFO's write, then its read into the output


class Handshake(StrEnum):
    """Which cycle model a design's handshake answers to (a profile's `handshake`)."""

    SHELL = "shell"  # axis_pipeline_shell: its localparams latency and fifo_depth size it
    SKID_BUFFER = "skid_buffer"


class HandshakeModel:
    def __init__(self, latency: int, depth: int):
        """latency: s_axis to m_axis (the block's LATENCY); depth: its FIFO_DEPTH."""
        stages = latency - SHELL_LATENCY
        if stages < 1:
            raise ValueError(f"the datapath has at least one stage, LATENCY {latency} >= "
                             f"{SHELL_LATENCY + 1}")
        self.latency = latency
        self.depth = depth
        if self.depth < latency + 1:
            raise ValueError(f"FIFO depth {self.depth} below LATENCY + 1 = {latency + 1}: II = 1 "
                             "needs every beat outstanding and one more")
        self.stages = stages
        self.known = False
        self.valid_bits = 0  # bit k: datapath stage k + 1 holds a beat; the top bit enters the FIFO
        self.stored = 0  # beats in the FIFO
        self.out_valid = False  # the output register holds a beat: m_axis_tvalid
        self.outstanding = 0  # taken, not yet handed over
        self.credit = True  # s_axis_tready: the outstanding count of the last edge below depth
        self._mask = (1 << stages) - 1

    places = "credits"  # what occupancy counts, for the tracker's messages

    @property
    def s_ready(self) -> bool:
        return self.credit

    @property
    def m_valid(self) -> bool:
        return self.out_valid

    def m_valid_given(self, s_valid: bool) -> bool:
        """m_axis_tvalid in a cycle the source offers s_valid: the output register's alone."""
        return self.out_valid

    @property
    def occupancy(self) -> int:
        """Beats inside: in the datapath, the FIFO and the output register."""
        return self.outstanding

    def full_since(self, cycle: int | None) -> str:
        return (f"every credit is spent ({self.occupancy} beats outstanding in a FIFO of "
                f"{self.depth}, since cycle {cycle}), so a beat taken now could overflow it")

    def clock(self, rst: bool, s_valid: bool, m_ready: bool) -> None:
        """One rising edge, with the inputs of the cycle before it."""
        if rst:
            self.known = True
            self.valid_bits = self.stored = self.outstanding = 0
            self.out_valid = False
            self.credit = True
            return
        taken = s_valid and self.credit
        handed_over = self.out_valid and m_ready
        enters_fifo = bool(self.valid_bits >> (self.stages - 1) & 1)
        load = self.stored > 0 and (not self.out_valid or m_ready)
        self.valid_bits = (self.valid_bits << 1 | int(taken)) & self._mask
        self.stored += int(enters_fifo) - int(load)
        self.out_valid = load or (self.out_valid and not m_ready)
        self.outstanding += int(taken) - int(handed_over)
        self.credit = self.outstanding < self.depth


class SkidBufferModel:
    """axis_skid_buffer: m_axis_tvalid is the source's tvalid or a beat in the skid register,
    combinationally; s_axis_tready is the skid register empty."""

    places = "places"
    depth = 2  # the beat passing through and the one in the skid register

    def __init__(self) -> None:
        self.known = False
        self.skid_valid = False

    @property
    def s_ready(self) -> bool:
        return not self.skid_valid

    def m_valid_given(self, s_valid: bool) -> bool:
        return s_valid or self.skid_valid

    @property
    def occupancy(self) -> int:
        return int(self.skid_valid)

    def full_since(self, cycle: int | None) -> str:
        return (f"the skid register holds a beat (since cycle {cycle}), so a beat taken now "
                f"would overwrite it")

    def clock(self, rst: bool, s_valid: bool, m_ready: bool) -> None:
        if rst:
            self.known = True
            self.skid_valid = False
        elif s_valid and self.s_ready and not m_ready:
            self.skid_valid = True  # taken while the sink holds: kept
        elif m_ready:
            self.skid_valid = False


class HandshakeTracker:
    """The model clocked from a run's observed tvalid, tready and rst, cycle by cycle, compared
    with the DUT's s_axis_tready and m_axis_tvalid before each edge; it remembers what names an
    error (the last stall, the cycle the credits ran out). Shared by the environment's handshake
    checker and the block benches."""

    def __init__(self, model: HandshakeModel | SkidBufferModel):
        self.model = model
        self.last_stall: int | None = None  # last cycle the output waited (tvalid, !tready)
        self.credits_spent_at: int | None = None  # last cycle s_axis_tready went low
        self.checked = 0  # cycles compared (from the first reset edge on)

    def step(self, cycle: int, in_reset: bool, s_valid: int | None, m_ready: int | None,
             s_ready: int | None, m_valid: int | None) -> str | None:
        """Compare the cycle's s_ready and m_valid (None: X or Z) with the model, then clock the
        model through the cycle's edge. Returns what is wrong, or None."""
        model = self.model
        error = None
        if model.known:
            self.checked += 1
            error = self._compare(cycle, s_ready, m_valid, s_valid == 1)
        if not in_reset and m_valid == 1 and m_ready != 1:
            self.last_stall = cycle
        had_credit = model.s_ready
        model.clock(in_reset, s_valid == 1, m_ready == 1)
        if had_credit and not model.s_ready:
            self.credits_spent_at = cycle + 1
        return error

    def _stall_context(self, cycle: int) -> str:
        if self.last_stall is None:
            return "no stall before it"
        return (f"{cycle - self.last_stall - 1} cycle(s) after the stall that ended at cycle "
                f"{self.last_stall}")

    def _compare(self, cycle: int, s_ready: int | None, m_valid: int | None, s_valid: bool
                 ) -> str | None:
        model = self.model
        valid = model.m_valid_given(s_valid)
        for name, seen, expected in (("s_axis_tready", s_ready, model.s_ready),
                                     ("m_axis_tvalid", m_valid, valid)):
            if seen is None:
                return f"{name} is X or Z, the model says {int(expected)}"
        if s_ready != int(model.s_ready):
            if model.s_ready:
                return (f"s_axis_tready low, the model says high: a bubble "
                        f"({model.occupancy} of {model.depth} {model.places} in use, "
                        + self._stall_context(cycle) + ")")
            return ("s_axis_tready high, the model says low: "
                    + model.full_since(self.credits_spent_at))
        if m_valid != int(valid):
            if valid:
                return (f"m_axis_tvalid low, the model says high: a response is late or lost "
                        f"({model.occupancy} beats inside, " + self._stall_context(cycle) + ")")
            return (f"m_axis_tvalid high, the model says low: an early or invented response "
                    f"({model.occupancy} beats inside)")
        return None
