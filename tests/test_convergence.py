"""Convergence of a VNDF-sampled integral (scoreboards/convergence.py): fitted log-log RMSE
slopes for pseudo-random, raw Sobol, Owen-scrambled Sobol and the RTL (batch runner)."""

from __future__ import annotations

import numpy as np
import pytest

from sampler_uvm.dut import batch, model
from sampler_uvm.scoreboards import convergence, mistakes
from sampler_uvm.sequences import stimulus

LOG2_MAX = 14
PIXELS = 64


@pytest.fixture(scope="module")
def setup(sampler_seed):
    alpha_q31 = int(stimulus.q31(0.5))
    wi_q31 = stimulus.q31([np.sin(np.radians(40.0)), 0.0, np.cos(np.radians(40.0))])
    alpha, wi = alpha_q31 / 2.0**31, wi_q31 / 2.0**31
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


@pytest.mark.rtl
@pytest.mark.parametrize("config_name", list(model.CONFIGS))
def test_rtl_converges_like_golden(config_name, setup, figures):
    alpha_q31, wi_q31, reference, curves = setup
    n = 1 << LOG2_MAX
    index = np.tile(np.arange(n, dtype=np.uint64), PIXELS)
    pixel = np.repeat(np.arange(PIXELS, dtype=np.uint64), n)
    h, error = batch.run_batch(index, pixel, np.full(n * PIXELS, alpha_q31),
                               np.tile(wi_q31, (n * PIXELS, 1)), model.CONFIGS[config_name])
    assert not error.any()
    rtl = convergence.rtl_curve(h.reshape(PIXELS, n, 3), reference, LOG2_MAX)
    owen = curves["Owen-scrambled Sobol (golden)"]
    figures.append(f"convergence RTL {config_name}: slope {rtl.slope:+.2f} (golden Owen "
                   f"{owen.slope:+.2f}); RMSE at N = {n}: {rtl.rmse[-1]:.2e} (golden "
                   f"{owen.rmse[-1]:.2e})")
    assert abs(rtl.slope - owen.slope) < 0.05
    assert rtl.rmse[-1] < 1.2 * owen.rmse[-1]


@pytest.mark.parametrize("mistake", list(mistakes.MISTAKES))
def test_convergence_sees_a_wrong_sampler(mistake, setup, sampler_seed, figures):
    """A wrong sampler converges to another value: at 2^14 samples its RMSE against the
    reference stands far above the correct sampler's."""
    alpha_q31, wi_q31, reference, curves = setup
    wrong = convergence.golden_curves(alpha_q31 / 2.0**31, wi_q31 / 2.0**31, LOG2_MAX, PIXELS,
                                      sampler_seed, reference, mistakes.MISTAKES[mistake])
    owen = curves["Owen-scrambled Sobol (golden)"]
    ratio = wrong[2].rmse[-1] / owen.rmse[-1]
    figures.append(f"convergence {mistake}: RMSE at 2^{LOG2_MAX} {ratio:.0f}x the golden's")
    assert ratio > 10, f"{mistake}: RMSE only {ratio:.1f}x the golden's; seed {sampler_seed}"
