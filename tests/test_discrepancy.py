"""Star discrepancies (stats/discrepancy.py) against the reference values, brute force,
an exactly summed Warnock formula, and scipy."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from scipy.stats import qmc

from sampler_uvm.dut import model
from sampler_uvm.stats import discrepancy
from sampler_uvm.tests import golden_vectors


def _exact_sum(values) -> Fraction:
    """The exact sum of floats: math.fsum is only correctly rounded, so its rounding error is
    summed again (it is a float sum too) until nothing is left."""
    rest, total = list(values), Fraction(0)
    while (rounded := math.fsum(rest)) != 0.0:
        total += Fraction(rounded)
        rest.append(-rounded)
    return total


def _warnock_exact(points: np.ndarray) -> float:
    """Warnock's formula over the float64 terms (as scipy forms them), every sum exact."""
    x, y = points[:, 0], points[:, 1]
    n = len(x)
    pairs = sum((_exact_sum((1 - np.maximum(x[i], x)) * (1 - np.maximum(y[i], y)))
                 for i in range(n)), Fraction(0))
    t_squared = (Fraction(1, 9) - _exact_sum((1 - x * x) * (1 - y * y)) / (2 * n)
                 + pairs / (n * n))
    return math.sqrt(t_squared)


def test_raw_sobol_16_points_match_reference():
    values = golden_vectors.load()["discrepancy_raw_sobol_N16"]
    points = model.sobol_gray(np.arange(16)) / 2.0**32
    assert discrepancy.star_exact(points) == values["star_Linf"]
    assert discrepancy.star_brute_force(points) == values["star_Linf"]
    assert discrepancy.l2_star(points) == pytest.approx(values["L2_star"], rel=1e-12)


@pytest.mark.parametrize("n", [1, 2, 7, 33, 100])
def test_star_exact_equals_brute_force(n, sampler_seed):
    rng = np.random.default_rng(sampler_seed + n)
    for points in (rng.random((n, 2)), np.floor(rng.random((n, 2)) * 4) / 4):  # and with ties
        expected = discrepancy.star_brute_force(points)
        assert discrepancy.star_exact(points) == expected, points.tolist()
        assert discrepancy.star_grid(points) == expected, points.tolist()


@pytest.mark.parametrize("n", [1000, 4096])
def test_star_exact_equals_grid_counts(n, sampler_seed):
    rng = np.random.default_rng(sampler_seed + n)
    for points in (rng.random((n, 2)), np.floor(rng.random((n, 2)) * 64) / 64):
        assert discrepancy.star_exact(points) == discrepancy.star_grid(points)


def test_star_exact_rejects_what_it_cannot_measure():
    with pytest.raises(ValueError, match="empty"):
        discrepancy.star_exact(np.zeros((0, 2)))
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        discrepancy.l2_star(np.array([[0.5, 1.5]]))


@pytest.mark.parametrize("n", [3, 64, 1024, 4096])
def test_l2_star_equals_exact_warnock_and_scipy(n, sampler_seed, figures):
    """Within 1e-12 of the exactly summed formula, and of scipy wherever scipy's own float64
    O(N^2) sum is within 1e-12 of it: at N = 4096 scipy is typically off by a few 1e-12, and
    that is the only difference allowed (its figure is printed beside ours)."""
    points = np.random.default_rng(sampler_seed + n).random((n, 2))
    exact = _warnock_exact(points)
    ours = discrepancy.l2_star(points)
    scipy_value = qmc.discrepancy(points, method="L2-star")
    figures.append(f"L2-star N={n}: ours - exact {ours / exact - 1:+.1e} relative, scipy - exact "
                   f"{scipy_value / exact - 1:+.1e}")
    assert ours == pytest.approx(exact, rel=1e-12)
    assert abs(ours - scipy_value) <= 1e-12 * exact + abs(scipy_value - exact)
