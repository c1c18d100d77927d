"""The stability maps (stats/stability.py): the gate's slice finds the failures ALGORITHMS.md
section 4 and float32 predict, and nowhere else the float64 references fail; the failure table
flags a method with an injected fault; `nox -s stability` runs the full grid (slow)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from sampler_uvm.stats import methods, stability


def _cells(maps: dict, method: str) -> list[dict]:
    return [c for c in maps["cells"] if c["method"] == method]


def _failing(maps: dict, method: str, measure: str) -> dict | None:
    return next((r for r in maps["failures"]
                 if r["method"] == method and r["measure"] == measure), None)


@pytest.fixture(scope="module")
def gate_maps(sampler_seed):
    return stability.build_maps(stability.GATE_GRID, sampler_seed)


def test_gate_slice_finds_the_known_failures(gate_maps, sampler_seed, record):
    maps = gate_maps
    repro = f"python -m pytest tests/test_stability.py --sampler-seed {sampler_seed}"
    record("stability_gate", **maps)
    # float64: NaN only at the view along -z, where the caps' h = c + ws is zero and the VNDF
    # density's denominator wi_z + |stretched wi| is zero (ALGORITHMS.md section 4)
    for mapping in ("heitz2018", "dupuy_benyoub2023", "eto_tokuyoshi2023"):
        views = {c["view_degrees"] for c in _cells(maps, f"{mapping}_f64") if c["nan"] > 0}
        assert views == {180.0}, (f"{mapping}_f64: NaN expected at the 180 degree view only, "
                                  f"seen at {sorted(views)}; reproduce: {repro}")
    # float32 holds u1 = 1 - 2^-32 as 1.0f: walter2007's tan^2 theta = a^2 u / (1 - u) is
    # infinite and its sample sits on the horizon with pdf 0; the caps at normal incidence
    # cancel h to zero (NaN); float64 keeps both apart
    assert _failing(maps, "walter2007_f32", "zero_pdf") is not None, repro
    assert _failing(maps, "walter2007_f64", "zero_pdf") is None, repro
    normal = [c for c in _cells(maps, "dupuy_benyoub2023_f32") if c["view_degrees"] == 0.0]
    assert all(c["nan"] > 0 for c in normal), (normal, repro)
    assert all(c["nan"] == 0 for c in _cells(maps, "dupuy_benyoub2023_f64")
               if c["view_degrees"] == 0.0), repro
    # fixed point always answers (an error request gives (0, 0, 1)): no NaN anywhere
    for config in methods.RTL_CONFIGS:
        assert all(c["nan"] == 0 for c in _cells(maps, f"rtl_{config}")), (config, repro)
    # the chi-square of the float64 methods passes at the slice's one point
    rejected = [r for r in maps["chi2"] if r["fails"] and methods.all_methods()[
        r["method"]].arithmetic.startswith("float64")]
    assert not rejected, (rejected, repro)


def test_the_failure_table_flags_an_injected_fault(sampler_seed):
    """A caps method that loses its answer for u0 > 0.99 and turns m by 0.01 rad at alpha <
    0.005 (below the benign region): the table must name both failures, and the first alpha at
    which the turn appears."""
    caps = methods.all_methods()["dupuy_benyoub2023_f64"]

    def faulty(u0, u1, alpha, wi):
        m, pdf = caps.sample(u0, u1, alpha, wi)
        m = m.copy()
        turn = np.asarray(alpha) < 0.005
        c, s = np.cos(0.01), np.sin(0.01)
        m[turn, 0], m[turn, 2] = c * m[turn, 0] + s * m[turn, 2], c * m[turn, 2] - s * m[turn, 0]
        m[np.asarray(u0) > 0.99] = np.nan
        return m, pdf

    every = {"faulty": dataclasses.replace(caps, name="faulty", sample=faulty)}
    maps = stability.build_maps(stability.GATE_GRID, sampler_seed, methods_by_name=every)
    nan = _failing(maps, "faulty", "nan")
    angle = _failing(maps, "faulty", "angle")
    assert nan is not None and nan["cells"] == f"{len(maps['cells'])} of {len(maps['cells'])}"
    assert angle is not None and angle["first_alpha"] == 1e-4, maps["failures"]


@pytest.mark.slow
def test_full_stability_maps(sampler_seed, record):
    """nox -s stability: the whole grid, recorded for the report."""
    maps = stability.build_maps(stability.FULL_GRID, sampler_seed, progress=True)
    record("stability_full", **maps)
    for row in maps["failures"]:
        print(f"{row['method']:26s} {row['measure']:8s} {row['cells']:>10s}  alpha "
              f"{row['alpha']:>18s}  view {row['view_degrees']:>14s}  {row['failure']}")
    assert maps["cells"], "no cells measured"
