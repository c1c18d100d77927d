"""The sampling methods behind one interface (stats/methods.py): the compiled double is the numpy
golden, the compiled float is float32 arithmetic, the 50-digit reference is what float64 gives
where float64 is well conditioned, and it says NaN where a mapping has no answer."""

from __future__ import annotations

import numpy as np
import pytest

from sampler_uvm.dut import fixed_point, model
from sampler_uvm.stats import golden, methods

COUNT = 4000
REFERENCE_COUNT = 300  # mpmath evaluates one point at a time (about 0.1 ms each)


def _requests(seed: int, n: int, u_margin: float = 0.0):
    """Random requests over the range renderers use: alpha 0.01-1 (log-uniform), views 0-89
    degrees at any azimuth, u in [u_margin, 1 - u_margin)."""
    rng = np.random.default_rng(seed)
    u0, u1 = (u_margin + (1 - 2 * u_margin) * rng.random(n) for _ in range(2))
    alpha = 10 ** rng.uniform(-2, 0, n)
    wi = fixed_point.direction(np.radians(rng.uniform(0, 89, n)), rng.uniform(0, 2 * np.pi, n))
    return u0, u1, alpha, wi


@pytest.fixture(scope="module")
def every_method():
    return methods.all_methods()


@pytest.mark.parametrize("mapping", list(methods.REFERENCE_PDFS))
def test_compiled_double_is_the_numpy_golden(mapping, every_method, sampler_seed):
    request = _requests(sampler_seed, COUNT)
    m, pdf = every_method[f"{mapping}_f64"].sample(*request)
    m_golden, pdf_golden = every_method[f"{mapping}_golden"].sample(*request)
    angle = golden.angle_between(m, m_golden)
    relative = np.abs(pdf / pdf_golden - 1)
    worst = int(np.argmax(angle))
    assert angle.max() <= 1e-13 and relative.max() <= 1e-12, (
        f"{mapping}: compiled float64 against numpy float64, expected angles <= 1e-13 rad and "
        f"pdf within 1e-12, got {angle.max():.3g} rad (at u0 {request[0][worst]!r}, u1 "
        f"{request[1][worst]!r}, alpha {request[2][worst]!r}) and {relative.max():.3g} "
        f"(seed {sampler_seed}); reproduce: python -m pytest tests/test_methods.py "
        f"--sampler-seed {sampler_seed}")


@pytest.mark.parametrize("mapping", list(methods.REFERENCE_PDFS))
def test_compiled_float_is_float32_arithmetic(mapping, every_method, sampler_seed):
    """A few float32 roundings per step put the median direction error near 2^-24 (6e-8), far
    above float64's 1e-16 and below 2^-20: between 2^-30 and 2^-20, or the float build is not
    float32 (upcast, or broken)."""
    request = _requests(sampler_seed, COUNT)
    m32, _ = every_method[f"{mapping}_f32"].sample(*request)
    m64, _ = every_method[f"{mapping}_f64"].sample(*request)
    median = float(np.median(golden.angle_between(m32, m64)))
    assert 2.0**-30 <= median <= 2.0**-20, (
        f"{mapping}: median angle of float32 against float64 expected in [2^-30, 2^-20] rad, got "
        f"{median:.3g} (seed {sampler_seed}); reproduce: python -m pytest tests/test_methods.py "
        f"--sampler-seed {sampler_seed}")


@pytest.mark.parametrize("mapping", list(methods.REFERENCE_PDFS))
def test_reference_is_float64_where_float64_is_well_conditioned(mapping, every_method,
                                                                 sampler_seed):
    """Away from the edges of u (within 0.001 of them 1 / (1 - u) amplifies rounding 1000
    times) float64 is good to a few hundred ulps: the 50-digit reference must agree to 1e-12
    rad, or one of the two computes another mapping."""
    request = _requests(sampler_seed, REFERENCE_COUNT, u_margin=1e-3)
    reference = methods.reference_sample(mapping, *request)
    m, _ = every_method[f"{mapping}_golden"].sample(*request)
    angle = golden.angle_between(m, reference)
    assert angle.max() <= 1e-12, (
        f"{mapping}: float64 against the {methods.REFERENCE_DIGITS}-digit reference, expected "
        f"<= 1e-12 rad, got {angle.max():.3g} (seed {sampler_seed}); reproduce: python -m "
        f"pytest tests/test_methods.py --sampler-seed {sampler_seed}")


def test_reference_has_no_answer_where_the_mapping_has_none():
    """walter2007 at u1 = 1 divides by zero; the caps with a view along -z cancel h to zero."""
    walter = methods.reference_sample("walter2007", [0.25], [1.0], [0.5], [[0.0, 0.0, 1.0]])
    caps = methods.reference_sample("dupuy_benyoub2023", [0.25], [0.5], [0.5], [[0.0, 0.0, -1.0]])
    assert np.isnan(walter).all() and np.isnan(caps).all(), (walter, caps)


def test_rtl_methods_are_the_bit_exact_model(every_method, sampler_seed):
    u0, u1, alpha, wi = _requests(sampler_seed, COUNT)
    m, _ = every_method["rtl_high_precision"].sample(u0, u1, alpha, wi)
    expected = fixed_point.from_q31(model.ggx_vndf(*methods.rtl_inputs(u0, u1, alpha, wi),
                                                   model.HIGH_PRECISION_CONFIG))
    np.testing.assert_array_equal(m, expected)
    # the top of [0, 1) is held by the largest Q0.32 value, not wrapped to 0
    assert methods.rtl_inputs([1.0], [1 - 2.0**-40], [0.5], [[0.0, 0.0, 1.0]])[0][0] == 2**32 - 1


def test_an_unknown_compiled_method_is_an_error():
    with pytest.raises(RuntimeError, match="no method 99"):
        methods._compiled(99, True)([0.5], [0.5], [0.5], [[0.0, 0.0, 1.0]])
