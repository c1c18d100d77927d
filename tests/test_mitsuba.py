"""Mitsuba 3's GGX visible-normal mapping in float64 (stats/mitsuba.py): a sampler of the VNDF
(its moments agree with the caps method's), and the mapping Mitsuba itself computes (its float32
samples agree with it to float32 rounding, where the wheel is installed)."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest

from sampler_uvm.dut import fixed_point
from sampler_uvm.stats import golden, mitsuba

SAMPLES = 1 << 18
CASES = [(0.05, 30.0), (0.3, 60.0), (0.8, 85.0), (0.02, 0.0)]


@pytest.mark.parametrize(("alpha", "view_deg"), CASES)
def test_the_mapping_samples_the_vndf(alpha, view_deg, sampler_seed):
    """E[m] and E[m_z^2] of Mitsuba's mapping equal the caps method's, within 5 standard errors
    of their difference (two independent sample sets of the same density)."""
    rng = np.random.default_rng(sampler_seed)
    wi = np.tile(fixed_point.direction(np.radians(view_deg), 0.7), (SAMPLES, 1))
    ours = mitsuba.vndf_mitsuba3(rng.random(SAMPLES), rng.random(SAMPLES), alpha, wi)
    caps = golden.vndf_caps(rng.random(SAMPLES), rng.random(SAMPLES), alpha, wi)
    for name, measure in (("m", lambda m: m), ("m_z^2", lambda m: m[:, 2:] ** 2)):
        a, b = measure(ours), measure(caps)
        difference = a.mean(axis=0) - b.mean(axis=0)
        standard_error = np.sqrt(a.var(axis=0) / SAMPLES + b.var(axis=0) / SAMPLES)
        assert np.all(np.abs(difference) <= 5 * standard_error + 1e-12), (
            f"alpha {alpha}, view {view_deg} deg: E[{name}] of Mitsuba's mapping differs from the "
            f"caps' by {difference}, 5 standard errors {5 * standard_error}; reproduce: python -m "
            f"pytest tests/test_mitsuba.py --sampler-seed {sampler_seed}")


def test_the_mapping_is_what_mitsuba_computes():
    if importlib.util.find_spec("mitsuba") is None:
        pytest.skip("the mitsuba wheel is not installed (pip install '.[software]'): only the "
                    "float64 mapping's own tests ran")
    peer, variant = mitsuba.sampler()
    assert peer is not None, variant
    rng = np.random.default_rng(3)
    n = 512
    u0, u1 = rng.random(n), rng.random(n)
    alpha = 10 ** rng.uniform(-1.5, 0, n)
    wi = fixed_point.direction(np.radians(rng.uniform(0, 80, n)), rng.uniform(0, 2 * np.pi, n))
    m, _ = peer.result(peer.prepare(u0, u1, alpha, wi)())
    as_float32 = [np.asarray(a, dtype=np.float32).astype(np.float64) for a in (u0, u1, alpha, wi)]
    angle = golden.angle_between(m, mitsuba.vndf_mitsuba3(*as_float32))
    # float32 rounding of a dozen operations: a few ulp of 2^-24 each, in radians
    assert np.median(angle) < 1e-6 and angle.max() < 1e-4, (
        f"Mitsuba 3 {variant} against stats/mitsuba.vndf_mitsuba3 on its own float32 inputs: "
        f"median angle {np.median(angle):.2e}, max {angle.max():.2e} rad (request "
        f"{int(np.argmax(angle))}); reproduce: python -m pytest tests/test_mitsuba.py")


def test_drjit_libllvm_path_is_used_first(monkeypatch):
    monkeypatch.setenv("DRJIT_LIBLLVM_PATH", "/opt/llvm/libLLVM.so.19.1")
    assert mitsuba.libllvm() == "/opt/llvm/libLLVM.so.19.1"
