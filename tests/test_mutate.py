"""The mutant generator (dut/mutate.py) and the mutation session's runner (benches/mutation.py):
enough sites of every class, none in a comment, one change per mutant, and a mutant the sobol
bench must see reported killed by it."""

from __future__ import annotations

import pytest

from sampler_uvm.benches import mutation
from sampler_uvm.dut import mutate, toolchain


def test_candidates_cover_every_class_outside_comments():
    found = mutate.candidates(toolchain.RTL_DIR)
    assert len(found) >= 200, f"only {len(found)} mutant sites"
    assert {m.operator for m in found} == set(mutate.CLASSES)
    for m in found:
        line = (toolchain.RTL_DIR / m.file).read_text().split("\n")[m.line - 1]
        assert line[m.column:m.column + len(m.original)] == m.original, m.diff()
        assert "//" not in line[:m.column], f"{m.diff()} is inside a comment"
        assert "FAULT" not in line, f"{m.diff()} is a fault site"


def test_each_mutant_changes_one_site(tmp_path):
    for m in mutate.sample(toolchain.RTL_DIR, 40, seed=3):
        out = m.apply(toolchain.RTL_DIR, tmp_path / "rtl")
        for path in toolchain.RTL_DIR.iterdir():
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


@pytest.mark.rtl
def test_runner_reports_a_sobol_mutant_killed(tmp_path):
    """sobol's second dimension with one partial XOR turned into OR: wrong wherever two bytes'
    direction numbers overlap, and the runner must say so, naming the bench that saw it. (The
    same mutant in the first dimension is equivalent: van der Corput's bytes set disjoint bits,
    where OR is XOR.)"""
    mutant = next(m for m in mutate.candidates(toolchain.RTL_DIR)
                  if m.file == "sobol.v" and m.original == "^"
                  and "x1_lane" in (toolchain.RTL_DIR / m.file).read_text().split("\n")[m.line - 1])
    cases = mutation.cases_for(mutant, mutation.bench_cases(),
                               toolchain.module_hierarchy(toolchain.RTL_DIR))
    assert cases and all(c.startswith(("sobol", "axis_sobol", "axis_owen", "axis_vndf"))
                         for c in cases), cases
    outcome = mutation.run_mutant(mutant, cases[:1], tmp_path, count=500, timeout_s=600)
    assert outcome.verdict == "killed", (f"{mutant.diff()}: {outcome.verdict} "
                                         f"({outcome.detail})")
    assert outcome.killed_by == cases[0]
