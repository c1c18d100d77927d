"""The proofs (flow/formal.py): every handshake block's proof passes by k-induction with its
covers reached, and every curated mutant fails its proof from reset, with a trace; the mutation
session's equivalence judge (flow/equivalence.py) proves an equivalent mutant and refutes real
ones. On one worker: the first call of the WebAssembly Yosys compiles it, once."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from sampler_uvm.flow import equivalence, formal, mutate, toolchain

pytestmark = [
    pytest.mark.xdist_group("formal"),
    pytest.mark.skipif(bool(formal.missing_tools()),
                       reason=f"{', '.join(formal.missing_tools())} missing: "
                              f"{formal.INSTALL_HINT}"),
]
OUT = Path(os.environ.get("SAMPLER_BUILD_ROOT", "build")) / "formal-tests"


def _in_gate(proof: str) -> tuple:
    """The marks of a test of this proof: slow (nox -s formal only) where the proof says so."""
    return () if formal.PROOFS[proof].in_gate else (pytest.mark.slow,)


@pytest.mark.parametrize("name", [pytest.param(name, marks=_in_gate(name))
                                  for name in formal.PROOFS])
@pytest.mark.parametrize("mode", list(formal.PROOF_MODES))
def test_the_proof_passes(name: str, mode: formal.Mode, record):
    result = formal.run(formal.PROOFS[name], mode, OUT)
    record(f"formal_{name}_{mode}", **result.row())
    assert result.status is formal.Status.PASS, (
        f"{name} {mode}: {result.status} {result.detail}; folder {result.folder}; "
        f"reproduce: {result.command}")


@pytest.mark.parametrize("mutant", formal.load_mutants(), ids=lambda m: m.name)
def test_the_mutant_fails_its_proof_from_reset(mutant: formal.FormalMutant, record):
    result = formal.run_mutant(mutant, OUT)
    record(f"formal_mutant_{mutant.name}", mutant=mutant.name, kind=mutant.kind,
           edit=mutant.mutant.diff(), why=mutant.why, **result.row())
    assert result.status is formal.Status.FAIL and result.trace is not None, (
        f"{mutant.name} ({mutant.mutant.diff()}): proof {mutant.proof} gave {result.status} "
        f"{result.detail}, expected a counterexample from reset; "
        f"reproduce: python -m sampler_uvm.flow.formal --mutants {mutant.name}")
    assert result.trace.is_file()


@pytest.mark.rtl
@pytest.mark.parametrize("mutant", [pytest.param(m, marks=_in_gate(m.proof), id=m.name)
                                    for m in formal.load_mutants() if m.replay])
def test_the_counterexample_replayed_fails_the_environment_too(mutant: formal.FormalMutant,
                                                               record):
    """The proof's counterexample, its inputs cycle for cycle, through the profile bench: the
    environment's checks (the handshake's cycle model, held beats, unknown bits, the responses
    in order against the reference) fail on the design built with the mutant and pass on the
    design as it is."""
    from sampler_uvm.env import profile_run

    found, clean, cycles = profile_run.replay_mutant(mutant, OUT)
    record(f"formal_replay_{mutant.name}", mutant=mutant.name, replay=mutant.replay,
           cycles=cycles,
           mutant_findings=[f.summary for f in found], design_findings=len(clean))
    assert found, (f"{mutant.name}: its counterexample ({cycles} cycles) replayed on "
                   f"{mutant.replay} with the mutant: the environment saw nothing")
    assert not clean, [f.summary for f in clean]


def test_every_proof_has_a_mutant_and_every_mutant_an_edit():
    mutants = formal.load_mutants()
    assert {m.proof for m in mutants} == set(formal.PROOFS)
    for m in mutants:
        line = (toolchain.RTL_DIR / m.mutant.file).read_text().split("\n")[m.mutant.line - 1]
        assert m.mutant.original in line and m.mutant.original != m.mutant.replacement


@pytest.mark.parametrize("arguments, message", [
    (["--only", "nope"], "no proof nope"),
    (["--mutants", "nope"], "no mutant nope"),
])
def test_bad_arguments_exit_2(arguments, message, capsys):
    with pytest.raises(SystemExit) as stop:
        formal.main([*arguments, "--out", str(OUT)])
    assert stop.value.code == 2 and message in capsys.readouterr().err


@pytest.mark.parametrize("top", formal.REGISTERED_READY_TOPS)
def test_no_combinational_path_from_the_sink_s_ready_to_the_source_s(top: str):
    path = formal.combinational_ready(top, OUT)
    assert path is None, f"{top}: {path}; reproduce: python -m sampler_uvm.flow.formal"


def test_a_ready_that_follows_the_sink_is_found_structurally():
    """The skid buffer's mutant whose s_axis_tready follows m_axis_tready: axis_sobol, which
    holds it, then has the path."""
    mutant = next(m for m in formal.load_mutants() if m.name == "skid_ready_follows_the_sink")
    rtl = mutant.mutant.apply(toolchain.RTL_DIR, OUT / "ready-mutant" / "rtl")
    path = formal.combinational_ready("axis_sobol", OUT / "ready-mutant", rtl)
    assert path is not None and "axis_sobol/s_axis_tready" in path, path


# (file, line_with, original, replacement, proven equivalent): sobol's first dimension sets
# disjoint bits in its four lanes, so OR joins them as XOR does; in the second they overlap. The
# digit sign is real only at the constants the datapath instantiates (at the module's default
# constant, 1, no digit is negative and the edit is invisible); the skid buffer's reset is what
# clears a beat taken during a stall.
JUDGED = {
    "sobol_first_dimension_or": ("sobol.v", "out_x0 <= x0_lane_q1[0] ^", "^", "|", True),
    "sobol_second_dimension_or": ("sobol.v", "out_x1 <= x1_lane_q1[0] ^", "^", "|", False),
    "digit_sign": ("constant_multiply.v", "node_value = a - b;", "a - b", "a + b", False),
    "skid_reset_removed": ("axis_skid_buffer.v", "    if (rst)", "if (rst)", "if (1'b0)",
                           False),
}


@pytest.fixture(scope="module")
def instances():
    """The instances' parameters of the top in the paper configuration (one elaboration)."""
    return equivalence.instance_parameters(OUT / "equivalence", tops=("axis_vndf_sampler",
                                                                      "axis_sobol"),
                                           configs=equivalence.CONFIGS[:1])


@pytest.mark.parametrize("name", list(JUDGED))
def test_the_equivalence_judge_proves_only_what_holds(name: str, instances, record):
    file, line_with, original, replacement, equivalent = JUDGED[name]
    mutant = mutate.locate(toolchain.RTL_DIR, file, original, replacement, "judged",
                           line_with=line_with)
    verdict = equivalence.check(mutant, OUT / "equivalence" / name, instances)
    record(f"equivalence_{name}", mutant=mutant.diff(), verdict=str(verdict.kind),
           depth=verdict.depth, seconds=round(verdict.seconds, 1))
    expected = equivalence.Kind.PROVEN if equivalent else equivalence.Kind.DIFFERS
    assert verdict.kind is expected, (
        f"{name} ({mutant.diff()}): expected {expected}, got {verdict.text()}; reproduce: "
        f"python -m sampler_uvm.flow.equivalence {file} {mutant.line} {mutant.column} "
        f"'{original}' '{replacement}'")


def test_a_replay_design_stands_for_its_proof_at_the_proofs_parameters():
    """Every proof's mutant is replayed; its profile loads and pairs with a proof; a profile
    standing for a proof's formal top (profiles/replays/) at other parameters is refused before
    any build."""
    import dataclasses

    from sampler_uvm.env import profile_run

    replayed = [m for m in formal.load_mutants() if m.replay]
    assert len(replayed) == len(formal.load_mutants()), "a proof's mutant without a replay"
    for mutant in replayed:
        design, proof = profile_run.replay_design(mutant)
        assert design.sources.top in (proof.block, proof.replay_top), mutant.name
    shell = next(m for m in replayed if m.proof == "shell_latency_5")
    moved = dataclasses.replace(shell, proof="shell_latency_1")
    with pytest.raises(ValueError, match=r"'LATENCY': \(1, 5\).*not the proven block"):
        profile_run.replay_design(moved)
