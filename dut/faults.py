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
    "skid_always_ready": (3, "s_axis_tready always high: a beat offered while the skid buffer "
                             "holds one overwrites it"),
    "tvalid_flicker": (4, "m_axis_tvalid toggles while the sink stalls (the pipeline still "
                          "holds)"),
    "skid_extra_stall": (5, "s_axis_tready stays low one extra cycle after every stall"),
    "valid_reset_gated_by_ce": (6, "reset clears the valid bits only on an enabled cycle"),
    "skid_reset_priority": (7, "a beat offered during reset while the pipeline holds is taken"),
    "latency_plus_one": (8, "one more output stage than LATENCY says"),
    "ii_bubble": (9, "s_axis_tready low one cycle in 64"),
    "tlast_dropped": (10, "m_axis_tlast never set"),
    "error_flipped": (11, "the error flag inverted"),
    "hang": (12, "after 64 responses the output never becomes valid again"),
    "payload_changes_while_held": (13, "m_axis_tdata changes while the beat waits for tready"),
    "invented_response": (14, "m_axis_tvalid high in the first cycle after reset"),
    "combinational_ready": (15, "s_axis_tready gated by m_axis_tready: the combinational path "
                                "the skid buffer removes (caught by the RTL benches)"),
    "tvalid_x": (16, "m_axis_tvalid X after reset (seen by a four-state simulator)"),
}


def plusargs(name: str) -> list[str]:
    return [f"+{PLUSARG}={FAULTS[name][0]}"]
