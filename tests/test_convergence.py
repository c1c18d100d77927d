"""Convergence of a VNDF-sampled integral (stats/convergence.py): fitted log-log RMSE
slopes for pseudo-random, raw Sobol, Owen-scrambled Sobol and the RTL (batch runner)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from sampler_uvm.dut import fixed_point, model
from sampler_uvm.flow import batch
from sampler_uvm.stats import convergence, mistakes, sweep

# the curves are computed once per module: one pytest-xdist worker runs its tests
pytestmark = pytest.mark.xdist_group("convergence")
LOG2_MAX = 14
PIXELS = 64
SIGNIFICANCE = 0.01


@pytest.fixture(scope="module")
def setup(sampler_seed):
    alpha_q31 = int(fixed_point.q31(0.5))
    wi_q31 = fixed_point.view_q31(40.0)
    alpha, wi = float(fixed_point.from_q31(alpha_q31)), fixed_point.from_q31(wi_q31)
    reference = convergence.reference_value(alpha, wi)
    curves = convergence.golden_curves(alpha, wi, LOG2_MAX, PIXELS, sampler_seed, reference)
    return alpha_q31, wi_q31, reference, {c.method: c for c in curves}


def test_golden_rates(setup, figures):
    _, _, _, curves = setup
    slopes = {name: c.slope for name, c in curves.items()}
    figures.append("convergence slopes (golden): " + ", ".join(
        f"{name} {slope:+.2f}" for name, slope in slopes.items()))
    assert -0.6 < slopes["pseudo-random"] < -0.4
    assert slopes["raw Sobol"] < -0.7
    assert slopes["Owen-scrambled Sobol (golden)"] < -0.95


def judged_to(config: model.SamplerConfig) -> int:
    """The sample count a datapath's convergence is judged to: the largest spp of the scenes
    the advisor gives it (measurements/sweep_table.json), else the whole curve (2^LOG2_MAX)."""
    advised = [advice["spp"] for advice in sweep.load_table().get("advice", {}).values()
               if advice.get("advised") == config.name]
    return min(max(advised), 1 << LOG2_MAX) if advised else 1 << LOG2_MAX


@pytest.mark.rtl
@pytest.mark.parametrize("config_name", list(model.CONFIGS))
def test_rtl_converges_like_golden(config_name, setup, sampler_seed, figures, record):
    """The RTL's own pixels (drawn apart from the golden's) converge like the golden, to the
    spp the datapath is meant for: the advised top to its scenes' largest (its per-sample error
    is a floor of about 1.4e-3 / sqrt(N) on this integrand, which passes the golden's RMSE near
    N = 2^14; the record keeps the whole curve)."""
    alpha_q31, wi_q31, reference, curves = setup
    n = 1 << LOG2_MAX
    pixels = np.random.default_rng(sampler_seed + 1).integers(0, 1 << 32, PIXELS,
                                                                 dtype=np.uint64)
    h, error = batch.run_batch(np.tile(np.arange(n, dtype=np.uint64), PIXELS),
                               np.repeat(pixels, n), np.full(n * PIXELS, alpha_q31),
                               np.tile(wi_q31, (n * PIXELS, 1)), model.CONFIGS[config_name])
    assert not error.any()
    rtl = convergence.rtl_curve(h.reshape(PIXELS, n, 3), reference, LOG2_MAX)
    owen = curves["Owen-scrambled Sobol (golden)"]
    config = model.CONFIGS[config_name]
    judged = judged_to(config)
    comparison = convergence.compare(rtl.up_to(judged), owen.up_to(judged))
    record(f"convergence_{config.name}", config=config.name, reference=reference, pixels=PIXELS,
           alpha=float(fixed_point.from_q31(alpha_q31)), view_deg=40.0, judged_to=judged,
           f_test_p=comparison.p_value,
           result="reject" if comparison.rejects(SIGNIFICANCE) else "accept",
           curves=[{"method": c.method, "counts": c.counts, "rmse": c.rmse, "slope": c.slope}
                   for c in (*curves.values(), rtl)])
    whole = convergence.compare(rtl, owen)
    figures.append(f"convergence RTL {config_name}: judged to N = {judged}: slope difference "
                   f"{comparison.slope_difference:+.3f}, F-test p {comparison.p_value:.2f}; to "
                   f"N = {n}: slope {rtl.slope:+.2f} (golden Owen {owen.slope:+.2f}), RMSE "
                   f"{rtl.rmse[-1]:.2e} (golden {owen.rmse[-1]:.2e}), F-test p "
                   f"{whole.p_value:.2f}")
    assert not comparison.rejects(SIGNIFICANCE), (comparison, f"seed {sampler_seed}")


def test_golden_false_positive_rate_is_nominal(setup, sampler_seed, figures):
    """Two independent golden sets, 50 times: compare() rejects at 0.01 no more often than
    Binomial(50, 0.011) allows at 99.9% (0..4; the slope tolerance adds about 0.1%), and the
    F-test's p-values are uniform (Kolmogorov-Smirnov at 0.001)."""
    alpha_q31, wi_q31, reference, _ = setup
    rng = np.random.default_rng(sampler_seed)
    alpha, wi = float(fixed_point.from_q31(alpha_q31)), fixed_point.from_q31(wi_q31)
    comparisons = [convergence.compare(
        *(convergence.owen_curve(alpha, wi, LOG2_MAX, PIXELS, rng, reference) for _ in "ab"))
        for _ in range(50)]
    rejected = sum(c.rejects(SIGNIFICANCE) for c in comparisons)
    uniformity = stats.kstest([c.p_value for c in comparisons], "uniform").pvalue
    figures.append(f"convergence golden vs golden: {rejected}/50 rejected at 0.01, largest "
                   f"slope difference {max(abs(c.slope_difference) for c in comparisons):.3f}, "
                   f"F p-values uniform (KS p {uniformity:.2f})")
    assert rejected <= 4, f"{rejected}/50; seed {sampler_seed}"
    assert uniformity > 0.001, f"KS p {uniformity}; seed {sampler_seed}"


@pytest.mark.parametrize("mistake", list(mistakes.MISTAKES))
def test_convergence_sees_a_wrong_sampler(mistake, setup, sampler_seed, figures):
    """A wrong sampler converges to another value: at 2^14 samples its RMSE against the
    reference stands far above the correct sampler's."""
    alpha_q31, wi_q31, reference, curves = setup
    wrong = convergence.owen_curve(float(fixed_point.from_q31(alpha_q31)),
                                   fixed_point.from_q31(wi_q31), LOG2_MAX, PIXELS,
                                   np.random.default_rng(sampler_seed + 2), reference,
                                   mistakes.MISTAKES[mistake])
    comparison = convergence.compare(wrong, curves["Owen-scrambled Sobol (golden)"])
    figures.append(f"convergence {mistake}: RMSE at 2^{LOG2_MAX} "
                   f"{np.sqrt(comparison.mse_ratio):.0f}x the golden's")
    assert comparison.rejects(SIGNIFICANCE), (mistake, comparison, f"seed {sampler_seed}")
