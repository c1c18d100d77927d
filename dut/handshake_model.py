"""Cycle model of the AXI-Stream shell of the clock-enabled blocks (axis_vndf_sampler,
axis_ggx_vndf): an input skid buffer (rtl/axis_skid_buffer.v: s_axis_tready = !skid_valid) in
front of a LATENCY-stage pipeline whose registers all move on ce = !m_axis_tvalid ||
m_axis_tready, its valid bits cleared by rst (rtl/axis_pipeline_shell.v).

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
