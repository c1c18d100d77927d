"""Proof that each of the environment's checkers fires: the faults of the fault build
(flow/catalogue.toml: one build with every fault's edits, one chosen at run time by
+sampler_fault=N) each fail the environment with the message of the checker the proof is about,
and the same runs without a fault pass. Where another checker would see the same fault first,
the proof leaves that one unconnected (checkers_off) and says so."""

from __future__ import annotations

import re
from dataclasses import dataclass

import pytest

from sampler_uvm.env.runner import default_build_root, run_env_test
from sampler_uvm.flow import catalogue, toolchain
from sampler_uvm.vocabulary.run_config import EnvConfig
from sampler_uvm.vocabulary.traffic import SINK_PROFILES, SOURCE_PROFILES

FAULT_ROOT = default_build_root() / "faults"


@dataclass(frozen=True)
class Run:
    test: str = "RandomTest"
    source: str = "random"
    sink: str = "random"
    checkers_off: tuple[str, ...] = ()
    source_valid_in_reset: bool = False
    count: int = 1500
    simulator: str = "verilator"
    lanes: int = 1

    def config(self, seed: int, repro: str) -> EnvConfig:
        return EnvConfig(simulator=self.simulator, seed=seed, count=self.count,
                         source=SOURCE_PROFILES.make(self.source, probability=0.2),
                         sink=SINK_PROFILES.make(self.sink, probability=0.4),
                         checkers_off=self.checkers_off,
                         source_valid_in_reset=self.source_valid_in_reset, repro=repro,
                         lanes=self.lanes)


RANDOM = Run()
NO_HANDSHAKE = Run(checkers_off=("handshake",))
# a tvalid that drops under backpressure is also a protocol violation in the same cycle; which
# checker reports first is the order of subscription, so the handshake proof goes without it
NO_PROTOCOL = Run(checkers_off=("protocol",))
SMOKE = Run("SmokeTest", "none", "always", count=256)
SMOKE_NO_HANDSHAKE = Run("SmokeTest", "none", "always", ("handshake",), count=256)
SMOKE_ICARUS = Run("SmokeTest", "none", "always", count=256, simulator="icarus")
SMOKE_ICARUS_NO_HANDSHAKE = Run("SmokeTest", "none", "always", ("handshake",), count=256,
                                simulator="icarus")
# its last phase holds tready low past the output FIFO's depth while the source streams
BACKPRESSURE_NO_HANDSHAKE = Run("BackpressureTest", "none", "random", ("handshake",), count=1000)
RESETS = Run("ResetStimulusTest", "none", "random", count=1600)
RESETS_NO_HANDSHAKE = Run("ResetStimulusTest", "none", "random", ("handshake",), count=1600)
# the two-lane top (axis_vndf_sampler_lanes) under random gaps and stalls: its control is the
# regression's run on it, every lane's response against the model
LANES = Run(count=400, lanes=2)
RESETS_VALID_IN_RESET = Run("ResetStimulusTest", "none", "random", source_valid_in_reset=True,
                            count=1600)

# (fault, the run, the checker's message as a regex)
PROOFS = {
    "scoreboard_u_read_as_signed": (
        "u_read_as_signed", RANDOM, r"differs from the model[^\n]*\n[^\n]*u1=\d+ \(0\.[5-9]"),
    "scoreboard_shim": ("shim_one_cycle_late", RANDOM, r"sideband shim off by -1 cycles"),
    "handshake_overwrite": ("ready_without_credit", RANDOM,
                            r"s_axis_tready high, the model says low: every credit is spent"),
    # the FIFO overflows only when a stall outlasts its depth with the source streaming
    "scoreboard_lost_beat": ("ready_without_credit", BACKPRESSURE_NO_HANDSHAKE,
                             r"\d+ beat\(s\) lost \(or reordered\) before response"),
    "handshake_tvalid_low": ("tvalid_flicker", NO_PROTOCOL,
                             r"m_axis_tvalid low, the model says high"),
    "protocol_tvalid_dropped": ("tvalid_flicker", NO_HANDSHAKE,
                                r"tvalid dropped before its handshake"),
    "handshake_bubble_after_stall": (
        "ready_extra_stall", RANDOM,
        r"s_axis_tready low, the model says high: a bubble \(\d+ of \d+ credits in use, \d+ "
        r"cycle\(s\) after the stall"),
    "handshake_stale_valid_in_reset": ("fifo_kept_through_reset", RESETS,
                                       r"m_axis_tvalid high, the model says low"),
    # a stale response paired with the first request after the reset is too early for it
    "latency_stale_response_after_reset": ("fifo_kept_through_reset", RESETS_NO_HANDSHAKE,
                                           r"latency: response \d+ came (\d+ cycles after its "
                                           r"request|at cycle \d+ with no request outstanding)"),
    # tready high in a reset while every credit is spent, or, with credits left, the response
    # of the beat taken: which comes first depends on the backpressure when the reset comes
    "handshake_beat_taken_in_reset": ("beat_taken_in_reset", RESETS_VALID_IN_RESET,
                                      r"(s_axis_tready high|m_axis_tvalid high), the model says "
                                      r"low"),
    "handshake_late_response": ("latency_plus_one", RANDOM,
                                r"m_axis_tvalid low, the model says high: a response is late"),
    "latency_plus_one": ("latency_plus_one", SMOKE_NO_HANDSHAKE,
                         r"latency: response 0 came \d+ cycles after its request .*expected "
                         r"exactly cycle \d+ .*the sink never stalled"),
    "handshake_ii_bubble": ("ii_bubble", SMOKE, r"s_axis_tready low, the model says high"),
    "latency_ii": ("ii_bubble", SMOKE_NO_HANDSHAKE,
                   r"II: \d+ responses took \d+ cycles from the first request, expected"),
    "scoreboard_tlast": ("tlast_dropped", RANDOM, r"last\s+expected\s+1 actual\s+0\s+<- differs"),
    "scoreboard_error_flag": ("error_flipped", RANDOM,
                              r"error\s+expected\s+\d actual\s+\d\s+<- differs"),
    "hang": ("hang", NO_HANDSHAKE, r"hang: no response for \d+ cycles"),
    "protocol_payload_held": ("payload_changes_while_held", RANDOM,
                              r"payload changed while waiting for tready"),
    "protocol_invented_response": ("invented_response", SMOKE,
                                   r"response 1 without a request \(0 requests accepted"),
    "handshake_x": ("tvalid_x", SMOKE_ICARUS, r"m_axis_tvalid is X or Z, the model says 0"),
    "protocol_x_after_reset": ("tvalid_x", SMOKE_ICARUS_NO_HANDSHAKE,
                               r"tvalid=[xXzZ] tready=1 after reset \(expected 0 or 1\)"),
    "monitor_x_in_beat": ("tdata_x", SMOKE_ICARUS,
                          r"X or Z on the output's tdata in the beat taken at cycle \d+"),
    # the first response to differ is lane 1's (odd), and it is lane 0's sideband's answer
    "scoreboard_lane_crossed": ("lane_takes_its_neighbours_view", LANES,
                                r"response \d*[13579] \(cycle \d+\) differs from the model"
                                r"(.|\n)*sideband shim off by -1"),
}
PROVEN_ELSEWHERE = {"combinational_ready": "tests/test_rtl.py::test_bench_check_fires"}
CONTROLS = {"random": RANDOM, "random_no_handshake": NO_HANDSHAKE,
            "random_no_protocol": NO_PROTOCOL, "smoke": SMOKE,
            "smoke_no_handshake": SMOKE_NO_HANDSHAKE, "resets": RESETS,
            "resets_no_handshake": RESETS_NO_HANDSHAKE,
            "resets_valid_in_reset": RESETS_VALID_IN_RESET,
            "backpressure_no_handshake": BACKPRESSURE_NO_HANDSHAKE, "smoke_icarus": SMOKE_ICARUS,
            "smoke_icarus_no_handshake": SMOKE_ICARUS_NO_HANDSHAKE, "lanes": LANES}


def _run(name: str, run: Run, fault: str | None, seed: int):
    if run.simulator == "icarus" and not toolchain.icarus_available():
        pytest.skip(f"{name} needs Icarus: {toolchain.ICARUS_INSTALL_HINT}")
    repro = f"python -m pytest tests/test_faults.py -k {name} --sampler-seed {seed}"
    return run_env_test(run.test, run.config(seed, repro), FAULT_ROOT, run_name=name,
                        faults=True, plusargs=catalogue.plusargs(fault) if fault else [])


def test_every_fault_has_a_proof_and_the_design_none():
    proven = {fault for fault, _, _ in PROOFS.values()} | set(PROVEN_ELSEWHERE)
    assert proven == set(catalogue.faults()), "every fault of the catalogue has a proof"
    sites = [f"{path.name}: {line.strip()}" for path in toolchain.rtl_sources()
             for line in path.read_text().split("\n")
             if catalogue.PLUSARG in line or "FAULT" in line]
    assert not sites, f"the design's RTL holds fault sites: {sites}"


@pytest.mark.rtl
@pytest.mark.parametrize("name", list(CONTROLS))
def test_runs_pass_without_a_fault(name, sampler_seed):
    """The proofs' runs on the same build with no fault chosen: what fails below is the
    fault."""
    result = _run(f"control_{name}", CONTROLS[name], None, sampler_seed)
    assert result.passed, f"control run {name} failed; log {result.run_dir / 'sim.log'}:\n" \
                          f"{result.tail()}"


@pytest.mark.rtl
@pytest.mark.parametrize("name", [pytest.param(name, marks=pytest.mark.fault(fault))
                                  for name, (fault, _, _) in PROOFS.items()])
def test_checker_fires_on_its_fault(name, sampler_seed):
    fault, run, message = PROOFS[name]
    result = _run(name, run, fault, sampler_seed)
    assert not result.passed, (f"fault {fault} ({catalogue.faults()[fault].why}) went "
                               f"unnoticed; log {result.run_dir / 'sim.log'}")
    assert re.search(message, result.log), (
        f"fault {fault} failed the run but without {message!r}; log tail:\n{result.tail()}")
