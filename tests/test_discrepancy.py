"""Star discrepancies (scoreboards/discrepancy.py) against the reference values, brute force,
an exactly summed Warnock formula, and scipy."""

from __future__ import annotations

import json
import math
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from scipy.stats import qmc

from sampler_uvm.dut import model
from sampler_uvm.scoreboards import discrepancy

GOLDEN = Path(__file__).resolve().parents[2] / "shared" / "reference" / "golden_vectors.json"


def _warnock_exact(points: np.ndarray) -> float:
    """Warnock's formula with every sum exact (fsum) and the combination in rationals."""
    x, y = points[:, 0], points[:, 1]
    n = len(x)
    pairs = (1 - np.maximum(x[:, None], x[None, :])) * (1 - np.maximum(y[:, None], y[None, :]))
    t_squared = (Fraction(1, 9) - Fraction(math.fsum((1 - x * x) * (1 - y * y))) / (2 * n)
                 + Fraction(math.fsum(pairs.ravel())) / (n * n))
    return math.sqrt(float(t_squared))


def test_raw_sobol_16_points_match_reference():
    values = json.loads(GOLDEN.read_text())["discrepancy_raw_sobol_N16"]
    points = model.sobol_gray(np.arange(16)) / 2.0**32
    assert discrepancy.star_exact(points) == values["star_Linf"]
    assert discrepancy.star_brute_force(points) == values["star_Linf"]
    assert discrepancy.l2_star(points) == pytest.approx(values["L2_star"], rel=1e-12)


@pytest.mark.parametrize("n", [1, 2, 7, 33, 100])
def test_star_exact_equals_brute_force(n, sampler_seed):
    points = np.random.default_rng(sampler_seed + n).random((n, 2))
    assert discrepancy.star_exact(points) == discrepancy.star_brute_force(points)


@pytest.mark.parametrize("n", [3, 64, 1024, 4096])
def test_l2_star_equals_exact_warnock(n, sampler_seed, figures):
    """Within 1e-12 of the exactly summed formula; scipy's float64 O(N^2) sum is itself off
    by more than that at N = 4096 (its figure is printed beside ours)."""
    points = np.random.default_rng(sampler_seed + n).random((n, 2))
    exact = _warnock_exact(points)
    ours = discrepancy.l2_star(points)
    scipy_value = qmc.discrepancy(points, method="L2-star")
    figures.append(f"L2-star N={n}: ours - exact {ours / exact - 1:+.1e} relative, scipy - exact "
                   f"{scipy_value / exact - 1:+.1e}")
    assert ours == pytest.approx(exact, rel=1e-12)
    if n <= 64:
        assert ours == pytest.approx(scipy_value, rel=1e-12)
