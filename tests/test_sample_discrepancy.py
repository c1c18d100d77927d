"""Discrepancy of VNDF samples pulled back to the unit square (stats/sample_discrepancy.py):
the pull-back inverts the caps map, the golden sampler is accepted at its nominal rate, every
deliberate mistake is rejected, and the RTL (batch runner) is tested over a grid of (alpha, view
angle) with the Sidak correction; the paper configuration's excess is explained exactly."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from sampler_uvm.dut import fixed_point, model
from sampler_uvm.stats import chi2_vndf, golden, mistakes
from sampler_uvm.stats import sample_discrepancy as sd

SIGNIFICANCE = 0.01
GRID = [(alpha, theta) for alpha in (0.02, 0.5, 0.9) for theta in (0.0, 45.0, 80.0)]
PER_TEST = chi2_vndf.sidak(SIGNIFICANCE, len(GRID))
RTL_SAMPLES, RTL_PIXELS = 1 << 12, 64
LUT_BINS = 1 << model.PAPER_CONFIG.lut_bits


def _views(theta_degrees: float, n: int) -> np.ndarray:
    return np.tile(fixed_point.direction(np.radians(theta_degrees)), (n, 1))


def _scrambled_points(n: int, pixels: np.ndarray) -> np.ndarray:
    """The design's Owen-scrambled points (model) of each pixel, in sample order, in [0, 1)."""
    index = np.tile(np.arange(n, dtype=np.uint64), len(pixels))
    u0, u1 = model.scrambled_sobol(index, np.repeat(pixels.astype(np.uint64), n))
    return np.stack([u0, u1], axis=-1) / 2.0**32


def _golden_test(rng, n, pixels, alpha, theta, sampler=golden.vndf_caps):
    """A float64 sampler fed by the design's scrambled points of random pixels, pulled back and
    tested against as many fresh reference scrambles."""
    points = _scrambled_points(n, rng.integers(0, 1 << 32, pixels))
    wi = _views(theta, len(points))
    m = sampler(points[:, 0], points[:, 1], alpha, wi)
    values = sd.t_squared(sd.pull_back(m, alpha, wi), n)
    return sd.discrepancy_test(values, sd.reference_t_squared(n, pixels, rng))


def test_pull_back_inverts_the_caps_map(sampler_seed):
    """Float64 round trip within 1e-11 in u over 10^6 random points per configuration: the
    azimuth's conditioning 1 / sin(theta_c) stays below 1e3 for u1 above 1e-6."""
    rng = np.random.default_rng(sampler_seed)
    n = 10**6
    for alpha in (0.02, 0.5, 1.0):
        for theta in (0.0, 45.0, 89.9):
            u = rng.random((n, 2))
            wi = _views(theta, n)
            back = sd.pull_back(golden.vndf_caps(u[:, 0], u[:, 1], alpha, wi), alpha, wi)
            error = np.abs(back - u)
            error[:, 0] = np.minimum(error[:, 0], 1.0 - error[:, 0])  # u0 is an angle
            worst = int(np.argmax(error.max(axis=1)))
            assert error[worst].max() < 1e-11, (
                f"alpha {alpha}, theta {theta}: u {u[worst].tolist()} came back as "
                f"{back[worst].tolist()}; seed {sampler_seed}")


def test_golden_false_positive_rate_is_nominal(sampler_seed, figures):
    """Over 200 seeds (1024 samples of 32 pixels against 32 reference scrambles) the rejection
    rate at 0.01 is binomially consistent with 0.01 (99.9% interval of Binomial(200, 0.01):
    0..7), and the p-values are uniform (Kolmogorov-Smirnov at 0.001): the test is calibrated,
    neither liberal nor blunted. The golden's inputs are the design's Laine-Karras scramble, so
    this also shows its mean T^2 is the ideal scramble's."""
    rng = np.random.default_rng(sampler_seed)
    results = [_golden_test(rng, 1 << 10, 32, 0.3, 30.0) for _ in range(200)]
    p_values = np.array([r.p_value for r in results])
    rejected = int(np.sum(p_values < SIGNIFICANCE))
    uniformity = stats.kstest(p_values, "uniform").pvalue
    excess = np.mean([r.excess for r in results])
    figures.append(f"pulled-back discrepancy, golden false-positive rate at 0.01: {rejected}/200,"
                   f" at 0.05: {np.mean(p_values < 0.05):.3f}; p-values uniform (KS p "
                   f"{uniformity:.2f}); mean T^2 excess of the design's scramble over scipy's "
                   f"{excess:+.2%}")
    assert rejected <= 7, f"{rejected}/200 rejected; seed {sampler_seed}"
    assert uniformity > 0.001, f"p-values not uniform (KS p {uniformity}); seed {sampler_seed}"


@pytest.mark.parametrize("mistake", list(mistakes.MISTAKES))
def test_mistakes_are_rejected(mistake, sampler_seed, figures):
    rng = np.random.default_rng(sampler_seed)
    for alpha, theta in [(0.05, 60.0), (0.5, 45.0)]:
        result = _golden_test(rng, 1 << 10, 32, alpha, theta, mistakes.MISTAKES[mistake])
        figures.append(f"pulled-back discrepancy {mistake} alpha {alpha}/{theta:.0f}deg: "
                       f"T^2 excess {result.excess:+.1%}, p {result.p_value:.1e}")
        assert result.rejects(PER_TEST), (mistake, alpha, theta, result)


def _rtl_results(config, seed, record):
    """Per grid point: the RTL's samples of RTL_PIXELS random pixels pulled back, tested;
    recorded for the report as pulled_back_<config>."""
    rng = np.random.default_rng(seed)
    results = []
    for alpha, theta in GRID:
        pixels = rng.integers(0, 1 << 32, RTL_PIXELS, dtype=np.uint64)
        results.append((alpha, theta, pixels,
                        sd.rtl_test(config, alpha, theta, pixels, RTL_SAMPLES, rng)))
    record(f"pulled_back_{config.name}", config=config.name, pixels=RTL_PIXELS,
           samples_per_pixel=RTL_SAMPLES, sidak_threshold=PER_TEST,
           rows=[{"alpha": a, "view_deg": t, "mean_T2": r.mean_t_squared,
                  "reference_T2": r.reference_mean, "excess": r.excess, "p_value": r.p_value,
                  "result": "reject" if r.rejects(PER_TEST) else "accept", "T2": r.values,
                  "reference": r.reference} for a, t, _, r in results])
    return results


@pytest.mark.rtl
@pytest.mark.parametrize("config_name", ["high_precision", "signed_off"])
def test_rtl_passes(config_name, sampler_seed, figures, record):
    results = _rtl_results(model.CONFIGS[config_name], sampler_seed, record)
    figures.append(f"pulled-back discrepancy RTL {config_name} (T^2 excess, p): " + ", ".join(
        f"a{a}/{t:.0f}deg {r.excess:+.2%} {r.p_value:.2f}" for a, t, _, r in results)
        + f" (Sidak per test {PER_TEST:.1e})")
    bad = [(a, t, r) for a, t, _, r in results if r.rejects(PER_TEST)]
    assert not bad, f"rejected: {bad}; seed {sampler_seed}"


@pytest.mark.rtl
@pytest.mark.parametrize("config_name", ["paper", "advised"])
def test_rtl_nearest_entry_excess_is_its_lut(config_name, sampler_seed, figures, record):
    """The paper's 10-bit sin/cos table (the paper's and the advised tops') holds sin at bin
    centres, so the RTL's azimuth is u0 moved to the centre of its 1/1024 bin: its pulled-back
    T^2 is rejected against the ideal, and equals, within 1%, the T^2 of the design's points
    with u0 snapped to the bin centres (nothing else in the datapath moves the points that
    much: not the Newton step fewer, nor the guard)."""
    config = model.CONFIGS[config_name]
    assert (config.lut_bits, config.interp) == (10, 0)
    results = _rtl_results(config, sampler_seed, record)
    for alpha, theta, pixels, result in results:
        snapped = _scrambled_points(RTL_SAMPLES, pixels)
        snapped[:, 0] = (np.floor(snapped[:, 0] * LUT_BINS) + 0.5) / LUT_BINS
        predicted = sd.t_squared(snapped, RTL_SAMPLES).mean()
        figures.append(f"pulled-back discrepancy RTL {config_name} a{alpha}/{theta:.0f}deg: "
                       f"T^2 excess {result.excess:+.2%} (p {result.p_value:.0e}), bin-centre "
                       f"prediction {predicted / result.reference_mean - 1:+.2%}")
        assert result.rejects(PER_TEST), (alpha, theta, result)
        assert result.mean_t_squared == pytest.approx(predicted, rel=0.01), (alpha, theta)
