"""The stability maps (stats/stability.py): the gate's slice finds the failures ALGORITHMS.md
section 4 and float32 predict, and nowhere else the float64 references fail; the failure table
flags a method with an injected fault; `nox -s stability` runs the full grid (slow)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, seed, settings, target
from hypothesis import strategies as st

from sampler_uvm.dut import fixed_point
from sampler_uvm.sequences import corpus
from sampler_uvm.stats import golden, methods, stability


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


# u at the edges of the maps and anywhere, alpha over the maps' range, views above the horizon
U = st.one_of(st.sampled_from(stability.U_EDGES), st.floats(0.0, 1.0, exclude_max=True))
FAILURE_SEARCH = {"u0": U, "u1": U, "alpha": st.floats(1e-4, 1.0),
                  "theta_degrees": st.floats(0.0, 89.99)}
# float32 directions: a few ulps of 2^-24 per step, below 1e-6 rad where nothing goes wrong
FLOAT32_FAILURE_RAD = 1e-5


@pytest.mark.parametrize("mapping", list(methods.REFERENCE_PDFS))
def test_search_finds_where_float32_fails(mapping, sampler_seed, request):
    """hypothesis, steered towards the largest angle between the float32 method and its float64
    one, must find a failure (an angle over 1e-5 rad, or no answer); the worst request goes to
    the corner corpus as the RTL would receive it, so the RTL is replayed there too."""
    every = methods.all_methods()
    single, double = every[f"{mapping}_f32"], every[f"{mapping}_f64"]
    worst: dict = {"angle": -1.0}

    @seed(sampler_seed)
    @settings(max_examples=400, deadline=None, database=None)
    @given(**FAILURE_SEARCH)
    def search(u0, u1, alpha, theta_degrees):
        wi = fixed_point.direction(np.radians(theta_degrees), np.radians(30.0))[None, :]
        m32, _ = single.sample([u0], [u1], [alpha], wi)
        m64, _ = double.sample([u0], [u1], [alpha], wi)
        with np.errstate(invalid="ignore"):
            angle = float(golden.angle_between(m32, m64)[0])
        angle = np.pi if not np.isfinite(angle) else angle  # no answer: the worst there is
        target(np.log10(max(angle, 1e-18)), label="log10 angle, float32 to float64")
        if angle > worst["angle"]:
            worst.update(angle=angle, at=(u0, u1, alpha, wi[0]))

    search()
    u0, u1, alpha, wi = worst["at"]
    u0_u32, u1_u32, alpha_q31, wi_q31 = methods.rtl_inputs([u0], [u1], [alpha], wi[None, :])
    corpus.add("ggx", [{"u0_u32": u0_u32[0], "u1_u32": u1_u32[0], "alpha_q31": alpha_q31[0],
                        "wi_q31": wi_q31[0].tolist()}],
               f"{request.node.nodeid} --sampler-seed {sampler_seed}",
               f"{mapping} float32: largest angle to float64 found, {worst['angle']:.3g} rad at "
               f"u0 {u0!r}, u1 {u1!r}, alpha {alpha!r}")
    assert worst["angle"] > FLOAT32_FAILURE_RAD, (
        f"{mapping}: the search expected a float32 failure over {FLOAT32_FAILURE_RAD} rad, found "
        f"at most {worst['angle']:.3g} at {worst['at']}; reproduce: python -m pytest "
        f"tests/test_stability.py -k {mapping} --sampler-seed {sampler_seed}")


@pytest.mark.slow
def test_full_stability_maps(sampler_seed, record):
    """nox -s stability: the whole grid, recorded for the report."""
    maps = stability.build_maps(stability.FULL_GRID, sampler_seed, progress=True)
    record("stability_full", **maps)
    for row in maps["failures"]:
        print(f"{row['method']:26s} {row['measure']:8s} {row['cells']:>10s}  alpha "
              f"{row['alpha']:>18s}  view {row['view_degrees']:>14s}  {row['failure']}")
    assert maps["cells"], "no cells measured"
