"""The faults built into the RTL for the proofs that the environment's checkers fire
(tests/test_faults.py). A build with the SAMPLER_FAULTS define carries every fault; the plusarg
+sampler_fault=N at run time chooses one (rtl/sampler_faults.vh holds the same numbers).
"""

from __future__ import annotations

DEFINE = "SAMPLER_FAULTS"
PLUSARG = "sampler_fault"

# name: (number, what it breaks)
FAULTS = {
    "u_read_as_signed": (1, "u1 (Q0.32) sign-extended as if Q1.31: the paper's u > 0.51 failure"),
    "shim_one_cycle_late": (2, "alpha and wi reach the GGX core one stage after their sample"),
    "ready_without_credit": (3, "s_axis_tready always high: a beat taken with every credit "
                                "spent overwrites one waiting in the output FIFO"),
    "tvalid_flicker": (4, "m_axis_tvalid toggles while the sink stalls (the FIFO still "
                          "holds the beat)"),
    "ready_extra_stall": (5, "s_axis_tready stays low one extra cycle after the credits return"),
    "fifo_kept_through_reset": (6, "reset clears the datapath's valid bits but not the output "
                                   "FIFO"),
    "beat_taken_in_reset": (7, "s_axis_tready high in reset, and a beat offered then enters the "
                               "datapath"),
    "latency_plus_one": (8, "one more stage before the output FIFO than LATENCY says"),
    "ii_bubble": (9, "s_axis_tready low one cycle in 64"),
    "tlast_dropped": (10, "m_axis_tlast never set"),
    "error_flipped": (11, "the error flag inverted"),
    "hang": (12, "after 64 responses the output never becomes valid again"),
    "payload_changes_while_held": (13, "m_axis_tdata changes while the beat waits for tready"),
    "invented_response": (14, "m_axis_tvalid high in the first cycle after reset"),
    "combinational_ready": (15, "s_axis_tready gated by m_axis_tready: the combinational path "
                                "the registered credit removes (caught by the RTL benches)"),
    "tvalid_x": (16, "m_axis_tvalid X after reset (seen by a four-state simulator)"),
}


def plusargs(name: str) -> list[str]:
    return [f"+{PLUSARG}={FAULTS[name][0]}"]
