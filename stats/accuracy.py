"""Error bounds of the fixed-point datapath, derived from its word lengths, table size and
iteration count, and the measurements they are checked against.

Each bound is written next to its derivation. The tests (tests/test_accuracy.py) and the
scoreboards compare measured errors with these functions; nothing here is fitted to data.
"""

from __future__ import annotations

import numpy as np

from sampler_uvm.dut import fixed_point, model, roms
from sampler_uvm.stats import golden

ULP30 = 2.0**-30
# The visible guard's proof: floors of m (dropping GUARD_M_DROP bits) and wi (GUARD_VIEW_DROP)
# move each 2^(d+e) a b from m wi (2^62 units) by less than 2^(31+e) + 2^(31+d) + 2^(d+e), so a
# datapath answer with wi . m at least this (in units of 1) is proven visible and kept
_DROP_M, _DROP_VIEW = model.GUARD_M_DROP, model.GUARD_VIEW_DROP
GUARD_PROVES = ((model.GUARD_BOUND << (_DROP_M + _DROP_VIEW))
                + 3 * ((1 << (31 + _DROP_VIEW)) + (1 << (31 + _DROP_M))
                       + (1 << (_DROP_M + _DROP_VIEW)))) / 2.0**62
GUARD_ANGLE_SLACK = 2.0**-30  # the float64 angle to the normal, computed apart from the golden's


def inv_sqrt_seed_error() -> float:
    """Worst relative error of the ROM seed: over each interval [a, b) the seed 2 / (sqrt a +
    sqrt b) (truncated to Q2.30) is off by at most (sqrt b - sqrt a) / (sqrt a + sqrt b)."""
    bits = roms.INV_SQRT_SEED_BITS
    index = np.arange(1 << (bits - 2), 1 << bits)
    low, high = index / (1 << bits), (index + 1) / (1 << bits)
    seed = roms.INV_SQRT_SEED_TABLE[index] / 2.0**30
    return float(np.max(np.maximum(np.abs(seed * np.sqrt(low) - 1),
                                   np.abs(seed * np.sqrt(high) - 1))))


def _newton_rounding(config: model.SamplerConfig, last: bool) -> tuple[float, float]:
    """(|d e|, the relative error one Newton step adds to y) from the operand roundings of
    model._newton_inv_sqrt, a = mul_wide - 1 and b = mul_narrow - 1 unsigned bits:
      q = y_h (2 y - y_h) = y^2 - (y - y_h)^2: y_h off by at most 2^-(b-1) (half an LSB, or the
        saturation at y = 2), so 2^-2(b-1); 2 y - y_h rounded at 2^-(a-2) (half: 2^-(a-1)),
        times y_h <= 2; q rounded to q_bits at 2^-(q_bits-3): 2^-(q_bits-2)
      r = x q: x rounded at 2^-a (saturating below 1: 2^-a), times q <= 4 (q ~ 1 / x)
      e rounded at 2^-(5+b): 2^-(6+b)
    and y' = y (1 + (e + d e) / 2): relative (1 + e_max) d e / 2, plus y rounded to a bits in y e
    (2^-a |e| / 2 <= 2^-(a+6)) and y' rounded at 2^-30 (2^-31 of a value >= 1).
    """
    a, b = config.mul_wide - 1, config.mul_narrow - 1
    q_bits = 2 * b if last else b
    d_q = 2.0 ** (-2 * (b - 1)) + 2.0 ** -(a - 2) + 2.0 ** -(q_bits - 2)
    d_e = d_q + 4.0 * 2.0**-a + 2.0 ** -(6 + b)
    e_max = 2.0**-model.NEWTON_RESIDUAL_SCALE
    return d_e, (1.0 + e_max) * d_e / 2.0 + 2.0 ** -(a + 6) + 2.0**-31


def newton_residual_bound(config: model.SamplerConfig) -> float:
    """Largest |e| = |1 - x y^2| any Newton step of fixed_inv_sqrt_newton can see: with y = (1 +
    eps) / sqrt x, e = -2 eps - eps^2, plus the step's rounding |d e|. The RTL holds e in
    NEWTON_RESIDUAL_SCALE's range, so this must stay below 2^-NEWTON_RESIDUAL_SCALE."""
    error, worst = inv_sqrt_seed_error(), 0.0
    for step in range(config.nr_iters):
        d_e, added = _newton_rounding(config, step == config.nr_iters - 1)
        worst = max(worst, 2.0 * error + error**2 + d_e)
        error = 1.5 * error**2 + 0.5 * error**3 + added
    return worst


def inv_sqrt_relative_bound(config: model.SamplerConfig) -> float:
    """Bound on |y sqrt(x) - 1| of fixed_inv_sqrt_newton.

    Newton on 1/sqrt maps a relative error eps to 1.5 eps^2 + 0.5 eps^3 (y' sqrt x = (1 + eps)
    (1 - eps - eps^2 / 2)), and each step adds its roundings (_newton_rounding); the next step
    squares what it inherits, so the last step's roundings dominate. With no step, the seed's
    error.
    """
    error = inv_sqrt_seed_error()
    for step in range(config.nr_iters):
        error = (1.5 * error**2 + 0.5 * error**3
                 + _newton_rounding(config, step == config.nr_iters - 1)[1])
    return error


def _norm3_length_bound(config: model.SamplerConfig, length_bits: int | None = None) -> float:
    """Bound on the relative error of the common factor fixed_norm3 scales its wide components
    by (|out| / |v| - 1 apart from the components' own rounding), w = mul_wide, b = mul_narrow:
      each aligned component X (largest >= 1/2) rounded to w and b signed bits, off by at most
      one LSB (half, or the saturation of 2^31 - 1): |a| <= 2^(1-w), |b| <= 2^(1-b); so
      |sum X_w X_n - sum X^2| <= sqrt(3 S) (|a| + |b|) + 3 |a| |b| with S = sum X^2 >= 1/4,
      relative 2 sqrt 3 (|a| + |b|) + 12 |a| |b|; the sum's top 31 bits (>= 2^27) drop 2^-27;
      the inverse square root halves that (a relative d on S is (1 + d)^-1/2 - 1, at most
      d / 2 / (1 - d)) and adds its own bound; its mantissa (in (1, 2]) rounded to b - 1 bits
      at 2^-(b-2) is off by 2^-(b-1) relative (the saturation of 2 too). b is the length
      operand's width: length_bits, or mul_narrow by default.
    """
    w = config.mul_wide
    b = config.mul_narrow if length_bits is None else length_bits
    rounding_a, rounding_b = 2.0 ** (1 - w), 2.0 ** (1 - b)
    sum_relative = (2.0 * np.sqrt(3.0) * (rounding_a + rounding_b) + 12.0 * rounding_a * rounding_b
                    + 2.0**-27)
    inverse = sum_relative / 2.0 / (1.0 - sum_relative)
    factors = (1.0 + inverse) * (1.0 + inv_sqrt_relative_bound(config)) * (1.0 + 2.0 ** (1 - b))
    return factors - 1.0


def norm3_direction_bound(config: model.SamplerConfig, length_bits: int | None = None) -> float:
    """Bound (radians) on the angle between fixed_norm3's out and v. The common factor turns
    nothing; what does: the wide operands' rounding and a 64-bit input's truncation to 32 bits,
    each component off by at most 2^(1-w) + 2^-31 on a vector of length >= 1/2; the output's
    rounding (sqrt 3 2^-32 on |out| >= 1 - L, L the length bound); and the saturation at
    1 - 2^-31 of a component the length error pushed past it by d <= L + 2^-31, which only a
    component within d of 1 can reach, so the others are at most sqrt(2 d) and the clip turns
    the vector by at most sqrt(2 d) d / (1 - d)^2.
    """
    length = _norm3_length_bound(config, length_bits)
    turned_in = np.arcsin(2.0 * np.sqrt(3.0) * (2.0 ** (1 - config.mul_wide) + 2.0**-31))
    rounded_out = np.arcsin(np.sqrt(3.0) * 2.0**-32 / (1.0 - length))
    clip = length + 2.0**-31
    return float(turned_in + rounded_out + np.sqrt(2.0 * clip) * clip / (1.0 - clip) ** 2)


def norm3_component_bound(config: model.SamplerConfig, length_bits: int | None = None) -> float:
    """Bound on each |out_i - v_i / |v|| of fixed_norm3 (in units of 1.0): the common factor's
    relative error (_norm3_length_bound) on a component of at most 1, plus the wide operand's
    rounding (one LSB of 2^(1-w) on a largest component >= 1/2, so 2^(2-w) on the unit vector,
    scaled by the factor), a wide input's truncation to 32 bits (one LSB of a value >= 2^30,
    2^-30, times sqrt 3 for the direction) and the output rounding, half an LSB of Q1.31.
    """
    length = _norm3_length_bound(config, length_bits)
    return (length + 2.0 ** (2 - config.mul_wide) * (1.0 + length) + np.sqrt(3) * ULP30
            + 2.0**-32)


def sincos_bound(config: model.SamplerConfig) -> float:
    """Bound on |cos_rtl - cos(2 pi u)| and |sin_rtl - sin(2 pi u)|.

    INTERP = 0: the nearest bin centre is at most pi / 2^LUT_BITS away in phase, and sin is
    1-Lipschitz; INTERP = 1: linear interpolation of sin is off by at most (2 pi / 2^LUT_BITS)^2
    / 8. Plus the table's rounding (2^-32), the interpolation's floor (2^-31) and the
    interpolated difference's rounding (2^-31).
    """
    step = 2.0 * np.pi / (1 << config.lut_bits)
    if config.interp:
        return step**2 / 8.0 + 2.0**-32 + 2.0 * 2.0**-31
    return step / 2.0 + 2.0**-32


def ggx_angle_bound(u0_u32, u1_u32, alpha_q31, wi_q31, config: model.SamplerConfig):
    """Per-sample bound (radians) on the angle between ggx_vndf and the float64 caps method on
    the same integer inputs.

    With h = c + ws the caps vector and A = diag(alpha, alpha, 1), m = A h / |A h|. The RTL's
    h differs from the exact one by
      e_lut  = sqrt 2 * sincos_bound * s     (the azimuth table, times the cap radius s)
      e_fix  = |d ws| + |d s| + |d h|         (norm3 of the view: sqrt 3 * norm3 bound; s from
               its relative error, 2^-30 + 2^-31 + 2^-28 on s^2 halved plus the inverse sqrt,
               plus one LSB; s and cos, sin rounded to their multiplier operands; h_xy
               rounded at 2^-30, twice for the two terms)
    so |d(A h)| <= alpha (e_lut + e_fix) + e_fix, and the angle is at most
    asin(|d(A h)| / |A h|) (pi when the perturbation can reach the origin), plus the final
    normalisation's direction bound (its length error turns nothing). Where h cancels (u1 -> 1)
    |A h| is small and the bound grows with it: that region is reported on its own, not hidden
    in a global tolerance. With the visible guard, wherever the datapath's answer could be one
    the guard does not prove visible, the bound is at least the reference's angle to the normal
    the guard answers instead.
    """
    u0 = fixed_point.from_u32(u0_u32)
    u1 = fixed_point.from_u32(u1_u32)
    alpha = fixed_point.from_q31(alpha_q31)
    wi = fixed_point.from_q31(wi_q31)
    stretch = np.stack([alpha, alpha, np.ones_like(alpha)], -1)  # A as a row per sample
    v = wi * stretch
    v_length = np.linalg.norm(v, axis=-1)
    ws = v / v_length[:, None]
    z = (1.0 - u1) * (1.0 + ws[:, 2]) - ws[:, 2]
    s = np.sqrt(np.clip(1.0 - z * z, 0.0, 1.0))
    phi = 2.0 * np.pi * u0
    h = np.stack([s * np.cos(phi), s * np.sin(phi), z], -1) + ws
    stretched_h = np.linalg.norm(h * stretch, axis=-1)

    w, b = config.mul_wide, config.mul_narrow
    # alpha wi: alpha's mantissa rounded to b - 1 bits (relative 2^(1-b), the same for both
    # components), wi to w bits (2^(1-w) each), the product rounded half up to Q1.31 (2^-32):
    # |d v| on |v| = |(alpha wi_xy, wi_z)|, which turns the normalised view by at most 2 |d v|/|v|
    alpha_relative = 2.0 ** (1 - b)
    wi_xy = np.linalg.norm(wi[:, :2], axis=-1)
    d_v = (alpha * wi_xy * alpha_relative
           + np.sqrt(2.0) * (alpha * 2.0 ** (1 - w) * (1.0 + alpha_relative) + 2.0**-32))
    # each component of the view's error: norm3's, plus the stretch's turn
    norm3 = (norm3_component_bound(config, length_bits=config.cap_width)
             + 2.0 * d_v / np.maximum(v_length, 1e-300))
    # s^2 from the factors' mantissas rounded to w - 1 and c - 1 bits (c = cap_width; leading
    # one at bit 30 or 31 of 32 and at bit 31: 2^(2-w) and 2^(1-c) relative), halved by the
    # square root; then s = s^2 (>= 2^28 at 2^-31, rounded to w - 1 bits: 2^(3-w)) times the
    # mantissa (c - 1 bits of a value in (1, 2]: 2^(1-c))
    c = config.cap_width
    s_relative = ((ULP30 + 2.0**-31 + 2.0**-28 + 2.0 ** (2 - w) + 2.0 ** (1 - c)) / 2.0
                  + inv_sqrt_relative_bound(config) + 2.0 ** (3 - w) + 2.0 ** (1 - c))
    e_lut = np.sqrt(2.0) * sincos_bound(config) * s
    # s^2 = u1 (1 + ws_z)(1 + z) inherits the relative error of 1 + ws_z, which norm3 knows only
    # to norm3 absolute: as the stretched view turns to -z, 1 + ws_z -> 0 and s loses precision
    # s * norm3 / (2 (1 + ws_z)) (found by the coverage-driven sequence: alpha 0.0155, wi_z
    # -0.99998 measured 1.14 x the bound without this term)
    e_view = s * norm3 / (2.0 * np.maximum(1.0 + ws[:, 2], 1e-300))
    # and through 1 + z = 1 - ws_z + (1 - u1)(1 + ws_z), whose change is -u1 d ws_z: as the view
    # turns to +z and u1 -> 1, z -> -1 and s inherits d ws_z / (2 (1 + z)) relative (found when
    # the narrowed norm3's length error grew d ws_z: alpha 0.63, wi 5 deg from +z, u1 = 0.9999
    # measured 1.41 x the bound without this term)
    e_pole = s * norm3 / (2.0 * np.maximum(1.0 + z, 1e-300))
    # s and (cos, sin) rounded to mul_wide and mul_narrow operands for their products: one LSB
    # each at most (half, or a saturation), 2^(1-w) and 2^(1-b) s per component
    e_trig = np.sqrt(2.0) * (2.0 ** (1 - w) + 2.0 ** (1 - b) * s)
    e_fix = (np.sqrt(3.0) * norm3 + s_relative * s + e_view + e_pole + e_trig + 2.0**-31
             + 2.0 * np.sqrt(2.0) * ULP30)
    # alpha h: alpha's mantissa (relative 2^(1-b)) times h_xy rounded to w bits at 2^-(w-2)
    # (2^(2-w) each at most), g rounded at 2^-61
    e_unstretch = (alpha * (np.linalg.norm(h[:, :2], axis=-1) * alpha_relative
                            + np.sqrt(2.0) * 2.0 ** (2 - w) * (1.0 + alpha_relative))
                   + np.sqrt(2.0) * 2.0**-62)
    perturbation = alpha * (e_lut + e_fix) + e_fix + e_unstretch
    ratio = perturbation / np.maximum(stretched_h, 1e-300)
    with np.errstate(invalid="ignore"):
        angle = np.where(ratio < 1.0, np.arcsin(np.minimum(ratio, 1.0)), np.pi)
    bound = np.minimum(angle + norm3_direction_bound(config), np.pi)
    if not config.visible_guard:
        return bound
    # The guard answers the normal z where its floors do not prove wi . m > 0, and there the
    # error is the reference's angle to z. The datapath's m is within 2 sin(bound / 2) <= bound
    # of the reference in direction and its length within the last normalisation's bound of 1
    # (plus its output rounding), so the guard can answer only where the reference has
    # wi . m_ref < GUARD_PROVES + |wi| (bound + that length error).
    length_error = _norm3_length_bound(config, None) + np.sqrt(3.0) * 2.0**-32
    m_ref = h * stretch / np.maximum(stretched_h, 1e-300)[:, None]
    may_answer_normal = ((wi * m_ref).sum(axis=1) < GUARD_PROVES + np.linalg.norm(wi, axis=-1)
                         * (bound + length_error))
    to_normal = np.arccos(np.clip(m_ref[:, 2], -1.0, 1.0)) + GUARD_ANGLE_SLACK
    return np.where(may_answer_normal, np.maximum(bound, to_normal), bound)


def reference_undefined(wi_q31) -> np.ndarray:
    """Where the float64 caps method has no answer: a view exactly along -z stretches to -z,
    the cap shrinks to its pole and h = c + ws = 0 (a NaN direction). ggx_angle_error is NaN
    exactly there; everything that judges it must count these apart, not compare NaN."""
    wi = np.asarray(wi_q31)
    return (wi[:, 0] == 0) & (wi[:, 1] == 0) & (wi[:, 2] < 0)


def ggx_angle_error(u0_u32, u1_u32, alpha_q31, wi_q31, m_q31) -> np.ndarray:
    """Measured angle (radians) between DUT or model output and the float64 caps method (NaN
    where reference_undefined)."""
    reference = golden.vndf_caps(fixed_point.from_u32(u0_u32), fixed_point.from_u32(u1_u32),
                                 fixed_point.from_q31(alpha_q31), fixed_point.from_q31(wi_q31))
    return golden.angle_between(fixed_point.from_q31(m_q31), reference)
