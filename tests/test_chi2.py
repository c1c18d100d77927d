"""Chi-square goodness of fit of VNDF samples (stats/chi2_vndf.py): the golden sampler is
accepted at its nominal rate, deliberate mistakes are rejected, and the RTL (through the batch
runner, 10^6 samples per configuration) is tested over a grid of (alpha, view angle) with the
Sidak correction."""

from __future__ import annotations

import numpy as np
import pytest

from sampler_uvm.dut import fixed_point, model
from sampler_uvm.flow import batch
from sampler_uvm.stats import chi2_vndf, golden, mistakes

SIGNIFICANCE = 0.01
GRID = [(alpha, theta) for alpha in (0.02, 0.05, 0.5, 0.9) for theta in (0.0, 45.0, 80.0)]
PER_TEST = chi2_vndf.sidak(SIGNIFICANCE, len(GRID))
SAMPLES = 10**6


def _view(theta_degrees: float) -> np.ndarray:
    return fixed_point.direction(np.radians(theta_degrees))


def _golden(rng, n, alpha, wi, sampler=golden.vndf_caps):
    return sampler(rng.random(n), rng.random(n), alpha, np.tile(wi, (n, 1)))


@pytest.mark.parametrize("alpha, theta", GRID + [(0.3, 89.9)])
def test_cell_integrals_do_not_bias_the_statistic(alpha, theta, figures):
    """The 4 x 4 rule per cell against a 32 x 32 one: the bias the quadrature error adds to
    the statistic, N sum (delta^2 / expected), stays under a tenth of the statistic's standard
    deviation sqrt(2 dof) at the N used here (cells cut by the terminator hold most of it)."""
    ws = chi2_vndf.stretched_view(alpha, _view(theta))
    used, zero = chi2_vndf.cell_integrals(ws)
    fine, _ = chi2_vndf.cell_integrals(ws, gauss_nodes=32)
    held = fine > 0
    bias = SAMPLES * np.sum((used[held] - fine[held]) ** 2 / fine[held])
    spread = np.sqrt(2.0 * np.count_nonzero(~zero))
    figures.append(f"chi2 quadrature bias alpha {alpha}/{theta}deg: {bias:.2g} at 10^6 samples "
                   f"({bias / spread:.1e} of the statistic's sd; x10 at 10^7)")
    assert bias < 0.1 * spread
    assert np.sum(used) == pytest.approx(1.0, abs=1e-6)


@pytest.mark.parametrize("alpha", [0.02, 0.05])
def test_fixed_quadrature_of_the_vndf_itself_fails_for_small_alpha(alpha):
    """Why the test works on the stretched hemisphere: the same 4 x 4 rule over the same cells,
    applied to the VNDF in half-vector space, misses its spike at small alpha by far more than
    any chi-square could tolerate (the total should be 1)."""
    wi = _view(60.0)
    nodes, weights = np.polynomial.legendre.leggauss(chi2_vndf.GAUSS_NODES)
    m = chi2_vndf.cell_points((1 + nodes) / 2).reshape(-1, 3)
    cell_weights = np.outer(weights, weights).ravel() / 4 * chi2_vndf.CELL_AREA
    total = np.sum(golden.vndf_pdf(m, alpha, np.tile(wi, (len(m), 1))).reshape(
        -1, len(cell_weights)) * cell_weights)
    assert abs(total - 1.0) > 0.05, total


def test_golden_sampler_accepted_over_the_grid(sampler_seed):
    rng = np.random.default_rng(sampler_seed)
    for alpha, theta in GRID:
        result = chi2_vndf.chi2_test(_golden(rng, SAMPLES, alpha, _view(theta)), alpha,
                                     _view(theta))
        assert not result.rejects(PER_TEST), (alpha, theta, result.p_value, result.zero_cell_hits)


def test_golden_false_positive_rate_is_nominal(sampler_seed, figures):
    """Over 200 seeds at 10^5 samples the rejection rate at 0.01 is binomially consistent with
    0.01 (the 99.9% interval of Binomial(200, 0.01) is 0..7)."""
    alpha, wi = 0.3, _view(30.0)
    rejected = sum(
        chi2_vndf.chi2_test(_golden(np.random.default_rng(sampler_seed * 1000 + k), 10**5,
                                    alpha, wi), alpha, wi).rejects(SIGNIFICANCE)
        for k in range(200))
    figures.append(f"chi2 golden false-positive rate at 0.01: {rejected}/200")
    assert rejected <= 7


@pytest.mark.parametrize("mistake", list(mistakes.MISTAKES))
def test_mistakes_are_rejected(mistake, sampler_seed):
    rng = np.random.default_rng(sampler_seed)
    for alpha, theta in [(0.05, 60.0), (0.5, 45.0)]:
        wi = _view(theta)
        m = _golden(rng, SAMPLES, alpha, wi, mistakes.MISTAKES[mistake])
        result = chi2_vndf.chi2_test(m, alpha, wi)
        assert result.rejects(PER_TEST), (mistake, alpha, theta, result.p_value)


def _rtl_p_values(config, seed, record=None, lanes=1, grid=GRID):
    """(alpha, theta, p, zero-cell hits) over the grid from the top with `lanes` lanes; the rows
    and histograms recorded for the report as chi2_<config> when a record is given. A lanes
    top draws its own requests (seed and lanes), not the one-lane top's again."""
    rng = np.random.default_rng(seed if lanes == 1 else [seed, lanes])
    values, rows = [], []
    for alpha, theta in grid:
        alpha_q31, wi_q31 = int(fixed_point.q31(alpha)), fixed_point.view_q31(theta)
        # random pixels and indices: every request its own scramble, so samples are independent
        index = rng.integers(0, 1 << 32, SAMPLES, dtype=np.uint64)
        pixel = rng.integers(0, 1 << 32, SAMPLES, dtype=np.uint64)
        h, error = batch.run_batch(index, pixel, np.full(SAMPLES, alpha_q31),
                                   np.tile(wi_q31, (SAMPLES, 1)), config, seed=seed,
                                   lanes=lanes)
        assert not error.any()
        result = chi2_vndf.chi2_test(fixed_point.from_q31(h), fixed_point.from_q31(alpha_q31),
                                     fixed_point.from_q31(wi_q31))
        values.append((alpha, theta, result.p_value, result.zero_cell_hits))
        rows.append({"alpha": alpha, "view_deg": theta, "samples": SAMPLES,
                     "statistic": result.statistic, "dof": result.dof,
                     "p_value": result.p_value, "zero_cell_hits": result.zero_cell_hits,
                     "sidak_threshold": PER_TEST,
                     "result": "reject" if result.rejects(PER_TEST) else "accept",
                     "observed": result.observed, "expected": result.expected})
    if record:
        record(f"chi2_{config.name}", config=config.name, rows=rows)
    return values


@pytest.mark.rtl
@pytest.mark.parametrize("config_name", ["high_precision", "signed_off"])
def test_rtl_passes_chi2(config_name, sampler_seed, figures, record):
    values = _rtl_p_values(model.CONFIGS[config_name], sampler_seed, record)
    figures.append(f"chi2 RTL {config_name} p-values: " + ", ".join(
        f"a{a}/{t:.0f}deg {p:.1e}" for a, t, p, _ in values) + f" (Sidak per test {PER_TEST:.1e})")
    bad = [v for v in values if v[2] < PER_TEST or v[3]]
    assert not bad, f"rejected (alpha, theta, p, zero-cell hits): {bad}; seed {sampler_seed}"


@pytest.mark.rtl
def test_rtl_two_lanes_pass_chi2(sampler_seed, figures):
    """The grid's corners through the two-lane top (half its samples from each lane), held to
    the whole grid's Sidak threshold; the bit-exact batch test ties every other point to the
    one-lane top's."""
    corners = [(alpha, theta) for alpha, theta in GRID if alpha in (0.02, 0.9)
               and theta in (0.0, 80.0)]
    values = _rtl_p_values(model.HIGH_PRECISION_CONFIG, sampler_seed, lanes=2, grid=corners)
    figures.append("chi2 RTL high_precision two lanes p-values: " + ", ".join(
        f"a{a}/{t:.0f}deg {p:.1e}" for a, t, p, _ in values) + f" (Sidak per test {PER_TEST:.1e})")
    bad = [v for v in values if v[2] < PER_TEST or v[3]]
    assert not bad, f"rejected (alpha, theta, p, zero-cell hits): {bad}; seed {sampler_seed}"


@pytest.mark.rtl
@pytest.mark.parametrize("config_name", ["paper", "advised"])
def test_rtl_nearest_entry_table_measured(config_name, sampler_seed, figures, record):
    """The paper's 10-bit nearest-entry sin/cos table (the paper's and the advised tops'):
    recorded, not asserted to pass. At 10^6 samples its azimuth quantization (pi / 1024) is
    visible to the test at small alpha; no sample may fall where the VNDF has no density."""
    config = model.CONFIGS[config_name]
    assert (config.lut_bits, config.interp) == (10, 0)
    values = _rtl_p_values(config, sampler_seed, record)
    rejected = [f"a{a}/{t:.0f}deg {p:.1e}" for a, t, p, z in values if p < PER_TEST or z]
    figures.append(f"chi2 RTL {config_name} config: {len(rejected)} of {len(values)} grid points "
                   f"rejected at Sidak {PER_TEST:.1e}: {', '.join(rejected) or 'none'}")
    assert all(z == 0 for *_, z in values), "RTL samples in zero-density cells"
