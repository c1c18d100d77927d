"""Cycle model of the AXI-Stream shell of the clock-enabled blocks (axis_vndf_sampler,
axis_ggx_vndf, axis_owen_scrambler): an input skid buffer (rtl/axis_skid_buffer.v:
s_axis_tready = !skid_valid) in front of a LATENCY-stage pipeline whose registers all move on
ce = !m_axis_tvalid || m_axis_tready, its valid bits cleared by rst (rtl/axis_pipeline_shell.v).

From the tvalid the source drives and the tready the sink drives in each cycle it predicts the
DUT's s_axis_tready and m_axis_tvalid of every cycle, so that a checker can name the cycle where
a bubble, a lost cycle or an early valid happens. Its state is unknown until the first clock
edge with rst high.
"""

from __future__ import annotations


class HandshakeModel:
    def __init__(self, latency: int):
        if latency < 1:
            raise ValueError(f"the pipeline has at least one stage, LATENCY {latency}")
        self.latency = latency
        self.known = False
        self.skid_valid = False
        self.valid_bits = 0  # bit k: stage k + 1 holds a beat; bit LATENCY - 1 is m_axis_tvalid
        self._mask = (1 << latency) - 1

    @property
    def s_ready(self) -> bool:
        return not self.skid_valid

    @property
    def m_valid(self) -> bool:
        return bool(self.valid_bits >> (self.latency - 1) & 1)

    @property
    def occupancy(self) -> int:
        """Beats inside: in the pipeline's stages and the skid buffer."""
        return bin(self.valid_bits).count("1") + int(self.skid_valid)

    def clock(self, rst: bool, s_valid: bool, m_ready: bool) -> None:
        """One rising edge, with the inputs of the cycle before it."""
        if rst:
            self.known = True
            self.skid_valid = False
            self.valid_bits = 0
            return
        ce = not self.m_valid or m_ready
        pipeline_in = s_valid or self.skid_valid
        if s_valid and self.s_ready and not ce:
            self.skid_valid = True  # taken while the pipeline holds
        elif ce:
            self.skid_valid = False
        if ce:
            self.valid_bits = (self.valid_bits << 1 | int(pipeline_in)) & self._mask


class HandshakeTracker:
    """The model clocked from a run's observed tvalid, tready and rst, cycle by cycle, compared
    with the DUT's s_axis_tready and m_axis_tvalid before each edge; it remembers what names an
    error (the last stall, the cycle the skid buffer took its beat). Shared by the environment's
    handshake checker and the block benches."""

    def __init__(self, latency: int):
        self.model = HandshakeModel(latency)
        self.last_stall: int | None = None  # last cycle the output waited (tvalid, !tready)
        self.skid_taken_at: int | None = None
        self.checked = 0  # cycles compared (from the first reset edge on)

    def step(self, cycle: int, in_reset: bool, s_valid: int | None, m_ready: int | None,
             s_ready: int | None, m_valid: int | None) -> str | None:
        """Compare the cycle's s_ready and m_valid (None: X or Z) with the model, then clock the
        model through the cycle's edge. Returns what is wrong, or None."""
        model = self.model
        error = None
        if model.known:
            self.checked += 1
            error = self._compare(cycle, s_ready, m_valid)
        if not in_reset and m_valid == 1 and m_ready != 1:
            self.last_stall = cycle
        was_skid = model.skid_valid
        model.clock(in_reset, s_valid == 1, m_ready == 1)
        if model.skid_valid and not was_skid:
            self.skid_taken_at = cycle
        return error

    def _stall_context(self, cycle: int) -> str:
        if self.last_stall is None:
            return "no stall before it"
        return (f"{cycle - self.last_stall - 1} cycle(s) after the stall that ended at cycle "
                f"{self.last_stall}")

    def _compare(self, cycle: int, s_ready: int | None, m_valid: int | None) -> str | None:
        model = self.model
        for name, seen, expected in (("s_axis_tready", s_ready, model.s_ready),
                                     ("m_axis_tvalid", m_valid, model.m_valid)):
            if seen is None:
                return f"{name} is X or Z, the model says {int(expected)}"
        if s_ready != int(model.s_ready):
            if model.s_ready:
                return ("s_axis_tready low, the model says high: a bubble "
                        + self._stall_context(cycle))
            return (f"s_axis_tready high, the model says low: the skid buffer holds the beat it "
                    f"took at cycle {self.skid_taken_at}, so a beat offered now could overwrite it")
        if m_valid != int(model.m_valid):
            if model.m_valid:
                return (f"m_axis_tvalid low, the model says high: a response is late or lost "
                        f"({model.occupancy} beats inside, " + self._stall_context(cycle) + ")")
            return (f"m_axis_tvalid high, the model says low: an early or invented response "
                    f"({model.occupancy} beats inside)")
        return None
