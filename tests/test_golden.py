"""The float64 references sample what their densities say (stats/golden.py)."""

from __future__ import annotations

import numpy as np
import pytest

from sampler_uvm.dut import fixed_point
from sampler_uvm.stats import chi2_vndf, golden

CASES = [(0.05, 30.0), (0.3, 60.0), (0.8, 85.0)]


def _view(theta_degrees: float) -> np.ndarray:
    return fixed_point.direction(np.radians(theta_degrees))


def _mean_within(values: np.ndarray, target: float) -> None:
    """The sample mean is within 5 standard errors of target."""
    error = values.std() / np.sqrt(len(values))
    assert abs(values.mean() - target) < 5 * error + 1e-12, (values.mean(), target, error)


@pytest.mark.parametrize("alpha, theta", CASES)
def test_heitz_samples_the_vndf(alpha, theta, sampler_seed):
    rng = np.random.default_rng(sampler_seed)
    n, wi = 10**6, _view(theta)
    m = golden.vndf_heitz(rng.random(n), rng.random(n), alpha, np.tile(wi, (n, 1)))
    assert not chi2_vndf.chi2_test(m, alpha, wi).rejects(0.001)


@pytest.mark.parametrize("alpha, theta", CASES)
def test_walter_samples_its_pdf(alpha, theta, sampler_seed):
    """E over ndf_walter samples of vndf_pdf / ndf_pdf = integral of the VNDF = 1."""
    rng = np.random.default_rng(sampler_seed)
    n, wi = 10**6, np.tile(_view(theta), (10**6, 1))
    m = golden.ndf_walter(rng.random(n), rng.random(n), alpha)
    _mean_within(golden.vndf_pdf(m, alpha, wi) / golden.ndf_pdf(m, alpha), 1.0)


@pytest.mark.parametrize("alpha, theta", CASES)
def test_bounded_pdf_integrates_to_one(alpha, theta, sampler_seed):
    """E over VNDF samples of bounded_pdf / vndf_pdf = integral of the bounded pdf = 1, and
    bounded samples never leave the VNDF's support."""
    rng = np.random.default_rng(sampler_seed)
    n, wi = 10**6, np.tile(_view(theta), (10**6, 1))
    m = golden.vndf_caps(rng.random(n), rng.random(n), alpha, wi)
    _mean_within(golden.vndf_bounded_pdf(m, alpha, wi) / golden.vndf_pdf(m, alpha, wi), 1.0)
    bounded = golden.vndf_bounded(rng.random(n), rng.random(n), alpha, wi)
    assert np.all(golden.vndf_pdf(bounded, alpha, wi) > 0)


def test_stable_vndf_pdf_equals_the_textbook_form(sampler_seed):
    """2 max(0, wi.m) D / (wi_z + |(a wi_x, a wi_y, wi_z)|) = G1(wi) max(0, wi.m) D / wi_z, with
    G1 = 1 / (1 + Lambda) from smith_lambda, wherever wi_z > 0."""
    rng = np.random.default_rng(sampler_seed)
    n = 10**4
    alpha = rng.uniform(0.01, 1.0, n)
    theta = rng.uniform(0.0, np.radians(89.0), n)
    wi = fixed_point.direction(theta)
    m = golden.vndf_caps(rng.random(n), rng.random(n), alpha, wi)
    g1 = 1.0 / (1.0 + golden.smith_lambda(wi, alpha))
    textbook = g1 * np.maximum(0.0, np.sum(wi * m, axis=-1)) * golden.ggx_d(m, alpha) / wi[:, 2]
    np.testing.assert_allclose(golden.vndf_pdf(m, alpha, wi), textbook, rtol=1e-9)
