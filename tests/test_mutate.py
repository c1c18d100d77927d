"""The mutant generator (flow/mutate.py) and the mutation session's runner (benches/mutation.py):
enough sites of every class, none in a comment, one change per mutant; the curated catalogue
found by text, spanning the classes, and its gate slice killed."""

from __future__ import annotations

import pytest

from sampler_uvm.benches import mutation
from sampler_uvm.flow import mutate, toolchain


def test_candidates_cover_every_class_outside_comments():
    found = mutate.candidates(toolchain.RTL_DIR)
    assert len(found) >= 200, f"only {len(found)} mutant sites"
    assert {m.operator for m in found} == set(mutate.CLASSES)
    for m in found:
        line = (toolchain.RTL_DIR / m.file).read_text().split("\n")[m.line - 1]
        assert line[m.column:m.column + len(m.original)] == m.original, m.diff()
        assert "//" not in line[:m.column], f"{m.diff()} is inside a comment"
        assert "FAULT" not in line, f"{m.diff()} is a fault site"
    fault_only = {(path.name, number) for path in toolchain.RTL_DIR.glob("*.v")
                  for number in _fault_build_lines(path)}
    assert fault_only, "the top and the shell keep their fault registers in `ifdef blocks"
    inside = [m.diff() for m in found if (m.file, m.line) in fault_only]
    assert not inside, f"mutants of logic only a fault build has: {inside}"


def _fault_build_lines(path):
    """Line numbers between `ifdef SAMPLER_FAULTS and its `endif."""
    inside = False
    for number, line in enumerate(path.read_text().split("\n"), start=1):
        if line.startswith("`ifdef SAMPLER_FAULTS"):
            inside = True
        elif inside and line.startswith("`endif"):
            inside = False
        elif inside:
            yield number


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
    entries = mutation.catalogue()
    edits = [e.mutant for e in entries if e.mutant is not None]
    for m in edits:
        line = (toolchain.RTL_DIR / m.file).read_text().split("\n")[m.line - 1]
        assert line[m.column:m.column + len(m.original)] == m.original, m.diff()
    assert set(mutate.CLASSES) <= {e.kind for e in entries}
    assert {"sideband delay", "handshake"} <= {e.kind for e in entries}
    assert {"fifo_reset_gated_by_ready", "beat_taken_in_reset", "ready_extra_stall"} <= {
        e.name for e in entries}
    assert any(e.gate for e in entries)


def test_locate_refuses_a_text_that_names_no_line_or_several():
    with pytest.raises(ValueError, match="on 0 lines"):
        mutate.locate(toolchain.RTL_DIR, "sobol.v", "^", "|", "logic", line_with="no such text")
    with pytest.raises(ValueError, match="expected exactly one"):
        mutate.locate(toolchain.RTL_DIR, "fixed_norm3.v", "if (ce)", "if (1'b1)", "enable",
                      line_with="if (ce)")


GATE_SLICE = [e for e in mutation.catalogue() if e.gate]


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
    assert outcome.verdict == "killed", (f"{entry.name} ({entry.diff()}: {entry.why}) "
                                         f"{outcome.verdict}: {outcome.detail}; reproduce: "
                                         f"python -m sampler_uvm.benches.mutation --catalogue")
