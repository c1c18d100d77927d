"""The mutant generator (flow/mutate.py) and the mutation session's runner (benches/mutation.py):
enough sites of every class, none in a comment, one change per mutant; the curated catalogue
found by text, spanning the classes, and its gate slice killed."""

from __future__ import annotations

import pytest

from sampler_uvm.benches import mutation
from sampler_uvm.flow import catalogue, mutate, toolchain


def test_candidates_cover_every_class_outside_comments():
    found = mutate.candidates(toolchain.RTL_DIR)
    assert len(found) >= 200, f"only {len(found)} mutant sites"
    assert {m.operator for m in found} == set(mutate.CLASSES)
    for m in found:
        line = (toolchain.RTL_DIR / m.file).read_text().split("\n")[m.line - 1]
        assert line[m.column:m.column + len(m.original)] == m.original, m.diff()
        assert "//" not in line[:m.column], f"{m.diff()} is inside a comment"


def test_each_mutant_changes_one_site(tmp_path):
    for m in mutate.sample(toolchain.RTL_DIR, 40, seed=3):
        out = m.apply(toolchain.RTL_DIR, tmp_path / "rtl")
        for path in (p for p in toolchain.RTL_DIR.iterdir() if p.is_file()):
            before = path.read_text().split("\n")
            after = (out / path.name).read_text().split("\n")
            changed = [i for i, (a, b) in enumerate(zip(before, after, strict=True)) if a != b]
            expected = [m.line - 1] if path.name == m.file else []
            assert changed == expected, f"{m.diff()}: lines {changed} of {path.name} changed"


def test_sample_is_seeded_and_spans_the_classes():
    first = mutate.sample(toolchain.RTL_DIR, 30, seed=7)
    assert first == mutate.sample(toolchain.RTL_DIR, 30, seed=7)
    assert first != mutate.sample(toolchain.RTL_DIR, 30, seed=8)
    assert {m.operator for m in first} == set(mutate.CLASSES)


def test_catalogue_names_one_line_per_mutant_and_spans_the_classes():
    """Every curated edit is found by its text alone (so line numbers may move), changes what it
    says, and the catalogue holds every class the generator has, a sideband delay and the
    reset and stall bugs."""
    entries = catalogue.load()
    for entry in entries:
        for m in entry.located(toolchain.RTL_DIR):
            line = (toolchain.RTL_DIR / m.file).read_text().split("\n")[m.line - 1]
            assert line[m.column:m.column + len(m.original)] == m.original, m.diff()
    session = [e for e in entries if e.session]
    assert set(mutate.CLASSES) <= {e.kind for e in session}
    assert {"sideband delay", "handshake"} <= {e.kind for e in session}
    assert {"fifo_reset_gated_by_ready", "beat_taken_in_reset", "ready_extra_stall"} <= {
        e.name for e in session}
    assert any(e.gate for e in session)
    assert all(len(e.edits) == 1 and not e.declare for e in entries if e.proof or
               (e.session and not e.fault)), "a proof's and the session's mutants are one edit"


def test_locate_refuses_a_text_that_names_no_line_or_several():
    with pytest.raises(ValueError, match="on 0 lines"):
        mutate.locate(toolchain.RTL_DIR, "sobol.v", "^", "|", "logic", line_with="no such text")
    with pytest.raises(ValueError, match="expected exactly one"):
        mutate.locate(toolchain.RTL_DIR, "fixed_norm3.v", "if (ce)", "if (1'b1)", "enable",
                      line_with="if (ce)")


GATE_SLICE = [e for e in mutation.curated() if e.entry.gate]


@pytest.mark.rtl
@pytest.mark.parametrize("entry", GATE_SLICE, ids=[e.name for e in GATE_SLICE])
def test_catalogue_gate_slice_is_killed(entry, tmp_path):
    """The catalogue's fastest slice, on the block benches of the smallest blocks that contain
    each mutant (the full catalogue, every killer listed: nox -s mutants -- --catalogue)."""
    assert entry.mutant is not None
    cases = mutation.cases_for(entry.mutant, mutation.bench_cases(),
                               toolchain.module_hierarchy())
    assert cases, f"{entry.diff()}: no bench contains {entry.mutant.file}"
    outcome = mutation.run_mutant(entry.mutant, cases[:2], tmp_path, count=500, timeout_s=600)
    assert outcome.verdict == "killed", (f"{entry.name} ({entry.diff()}: {entry.entry.why}) "
                                         f"{outcome.verdict}: {outcome.detail}; reproduce: "
                                         f"python -m sampler_uvm.benches.mutation --catalogue")
