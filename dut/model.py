"""Bit-exact numpy model of the sampler RTL in dut/rtl/.

Every public function mirrors one RTL block, integer for integer: the same word widths, the same
floor shifts, the same rounding constants, the same ROM contents (dut/roms.py builds both the ROM
files the RTL reads and the tables used here). Formats are in the names: ``_u32`` is unsigned Q0.32
(u = int / 2^32), ``_q31`` is signed Q1.31 (int / 2^31; 1.0 saturates to 0x7FFFFFFF).

All functions are vectorised over numpy arrays; none loops over samples. Arithmetic that the RTL
does in more than 64 bits is arranged here so that every intermediate provably fits int64/uint64
(the comments give the bound at each step).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sampler_uvm.dut import roms
from sampler_uvm.dut.fixed_point import Q31_ONE

UNIT_Z_Q31 = np.array([0, 0, Q31_ONE], dtype=np.int32)

# Laine-Karras permutation constants (Burley 2020, Listing 3): all even, see laine_karras().
LAINE_KARRAS_CONSTANTS = (0x6C50B47C, 0xB82F1E52, 0xC7AFE638, 0x8D22F6E6)
# murmur3 finaliser multipliers.
FMIX32_CONSTANTS = (0x85EBCA6B, 0xC2B2AE35)
# Offsets added to pixel_id before fmix32, one per seed: multiples of the 32-bit golden ratio, so
# the three seeds are three independent avalanche hashes of the pixel (not Burley's
# hash_combine(s, 0/1), whose two outputs are nearly equal; ALGORITHMS.md section 2).
SEED_OFFSET_SHUFFLE = 0x9E3779B9
SEED_OFFSET_U0 = 0x3C6EF372
SEED_OFFSET_U1 = 0xDAA66D2B

# Verilog header where the RTL keeps the same constants; tests compare the two.
CONSTANTS_HEADER = "sampler_constants.vh"


@dataclass(frozen=True)
class SamplerConfig:
    """The RTL parameters that change numerics (names as in the Verilog)."""

    lut_bits: int = 10  # LUT_BITS: sin/cos ROM has 2^lut_bits entries over one period
    interp: int = 0  # INTERP: 1 = linear interpolation between ROM entries
    nr_iters: int = 3  # NR_ITERS: Newton-Raphson iterations in fixed_inv_sqrt_newton
    # MUL_WIDE x MUL_NARROW: the signed operand widths of the narrowed multiplies (25 x 18 is one
    # DSP48E1); unsigned operands use one bit less
    mul_wide: int = 25
    mul_narrow: int = 18
    # CAP_WIDTH: the operand that sets the lengths where h = c + ws cancels as u1 -> 1 (the
    # view's normalisation, the cap radius s), between mul_narrow (one DSP) and mul_wide (the
    # tail of large errors at u1 -> 1 shrinks about 7x, for 8 more DSP48E1)
    cap_width: int = 18
    # VISIBLE_GUARD: the output checked visible (wi . h > 0, proven on floors of both) and
    # replaced by the normal where that is not proven (visible_proven below)
    visible_guard: bool = False

    def __post_init__(self) -> None:
        if not 4 <= self.lut_bits <= 16:
            raise ValueError(f"lut_bits must be in [4, 16], got {self.lut_bits}")
        if self.interp not in (0, 1):
            raise ValueError(f"interp must be 0 or 1, got {self.interp}")
        if not 0 <= self.nr_iters <= 6:
            raise ValueError(f"nr_iters must be in [0, 6], got {self.nr_iters}")
        # the Newton step's shifts are all right shifts inside these limits
        # and the last one's x q (mul_wide - 1 + 2 (mul_narrow - 1) bits) fits int64
        if not (18 <= self.mul_narrow < self.mul_wide <= 31
                and self.mul_wide + 2 * self.mul_narrow <= 65):
            raise ValueError(f"need 18 <= mul_narrow < mul_wide <= 31 and mul_wide + 2 "
                             f"mul_narrow <= 65, got mul_narrow {self.mul_narrow}, mul_wide "
                             f"{self.mul_wide}")
        if not self.mul_narrow <= self.cap_width <= self.mul_wide:
            raise ValueError(f"need mul_narrow <= cap_width <= mul_wide, got cap_width "
                             f"{self.cap_width}")

    @property
    def parameters(self) -> dict[str, int]:
        """The Verilog parameter overrides for this configuration."""
        return {"LUT_BITS": self.lut_bits, "INTERP": self.interp, "NR_ITERS": self.nr_iters,
                "MUL_WIDE": self.mul_wide, "MUL_NARROW": self.mul_narrow,
                "CAP_WIDTH": self.cap_width,
                # only where set, so the rows measured without the guard keep their keys
                **({"VISIBLE_GUARD": 1} if self.visible_guard else {})}

    @property
    def name(self) -> str:
        widths = ("" if (self.mul_wide, self.mul_narrow) == (25, 18)
                  else f"_mul{self.mul_wide}x{self.mul_narrow}")
        cap = "" if self.cap_width == self.mul_narrow else f"_cap{self.cap_width}"
        guard = "_guard" if self.visible_guard else ""
        return f"lut{self.lut_bits}_interp{self.interp}_nr{self.nr_iters}{widths}{cap}{guard}"


PAPER_CONFIG = SamplerConfig(lut_bits=10, interp=0, nr_iters=3)
# 4096-entry table with interpolation: the LUT error (2 pi / 4096)^2 / 8 = 2.9e-7 rad drops to
# the level of the Q1.31 datapath; more iterations buy nothing once Newton has converged. The
# cap's lengths at the wide width keep that level where h cancels (bias 5e-9 instead of 7e-8).
HIGH_PRECISION_CONFIG = SamplerConfig(lut_bits=12, interp=1, nr_iters=3, cap_width=25)
# The smallest configuration whose bias and chi-square stats/signoff.py accepts in every cell of
# its grid of roughness and views at 10^7 a cell, with no sample behind the view: the table and
# the cap of the high-precision one, one Newton step fewer (the second has converged at this
# table), and the visible guard (without it the same datapath puts 7 samples behind the view).
SIGNED_OFF_CONFIG = SamplerConfig(lut_bits=12, interp=1, nr_iters=2, cap_width=25,
                                  visible_guard=True)
# The advisor's pick for three of the four scenes and the sweep's most accurate under 80
# DSP48E1 that emits no impossible sample (stats/signoff.py front_picks): the paper's table with
# one Newton step fewer, and the visible guard. Enough for the scenes' spp (its N* is past 4096
# in every cell of the grid); stats/signoff.py does not sign it off at 10^7 a cell (its
# nearest-entry table is what the chi-square sees there).
ADVISED_CONFIG = SamplerConfig(lut_bits=10, interp=0, nr_iters=2, visible_guard=True)
CONFIGS = {"paper": PAPER_CONFIG, "high_precision": HIGH_PRECISION_CONFIG,
           "signed_off": SIGNED_OFF_CONFIG, "advised": ADVISED_CONFIG}
# The paper's configuration with a narrower wide operand (22 bits): the RTL tests run it so that
# a width parameter the RTL and the model read differently fails a bit-exact comparison.
NARROW_WIDTHS_CONFIG = SamplerConfig(lut_bits=10, interp=0, nr_iters=3, mul_wide=22)

_MASK32 = np.uint64(0xFFFFFFFF)
# (shift, mask) of the five butterfly stages used by rev32 and the Sobol dimension-1 matrix
_BUTTERFLY = tuple((np.uint32(1 << k), np.uint32(m)) for k, m in
                   enumerate((0x55555555, 0x33333333, 0x0F0F0F0F, 0x00FF00FF, 0x0000FFFF)))


def _u32(x) -> np.ndarray:
    """x as uint32 words, without a copy when it already is one (callers never write into it)."""
    x = np.asarray(x)
    return x if x.dtype == np.uint32 else x.astype(np.uint64).astype(np.uint32)


def rev32(x) -> np.ndarray:
    """Reverse the 32 bits of each word (a wire permutation in the RTL)."""
    x = _u32(x)
    for shift, mask in _BUTTERFLY[:3]:
        x = ((x >> shift) & mask) | ((x & mask) << shift)
    return x.byteswap()


def _bit_length_below_2_53(x) -> np.ndarray:
    """bit_length for values float64 holds exactly: the biased exponent field of the float,
    less 1022 (0 gives 0)."""
    exponent_field = np.asarray(x).astype(np.float64).view(np.int64)
    exponent_field >>= 52
    exponent_field -= 1022
    return np.maximum(exponent_field, 0, out=exponent_field)


def bit_length(x) -> np.ndarray:
    """Position of the leading one plus one (0 for 0), for values below 2^64."""
    x = np.asarray(x, dtype=np.uint64)
    # at 2^53 and above, x without its low 11 bits keeps its leading one and has at most 53
    # significant bits, so float64 holds it exactly; below, float64 holds x itself
    exact = np.where(x >> np.uint64(53) != 0, x & np.uint64(~0x7FF & 0xFFFFFFFFFFFFFFFF), x)
    return _bit_length_below_2_53(exact)


# ---------------------------------------------------------------------------------------------
# Sobol (Joe-Kuo direction numbers, two dimensions)


def _direction_numbers_dim1() -> list[int]:
    v = [0x80000000]
    for _ in range(31):
        v.append(v[-1] ^ (v[-1] >> 1))
    return v


SOBOL_DIRECTIONS = (
    tuple(1 << (31 - k) for k in range(32)),
    tuple(_direction_numbers_dim1()),
)


def pascal_mod2(x: np.ndarray) -> np.ndarray:
    """Multiply the bit vector x by the Pascal matrix mod 2, Kronecker power of [[1, 0], [1, 1]]:
    five butterfly stages. sobol(i, 1) = pascal_mod2(rev(i)) (checked against the direction
    numbers in tests/test_model.py)."""
    for shift, mask in _BUTTERFLY:
        x = x ^ ((x & mask) << shift)
    return x


def _pascal_mod2_reversed(x: np.ndarray) -> np.ndarray:
    """rev(pascal_mod2(rev(x))): the same matrix seen through the bit reversal, so that
    rev(sobol(i, 1)) = _pascal_mod2_reversed(i)."""
    for shift, mask in _BUTTERFLY:
        x = x ^ ((x & ~mask) >> shift)
    return x


def sobol(index, dim: int) -> np.ndarray:
    """Random-access Sobol point (paper Eq. 2): XOR of v_k over the set bits k of index.

    Natural order; dim 0 is the van der Corput sequence rev(index). Computed here through the
    structure of the two generator matrices rather than a loop over bits.
    """
    reversed_index = rev32(index)
    return reversed_index if dim == 0 else pascal_mod2(reversed_index)


def sobol_gray(n) -> np.ndarray:
    """The paper's incremental generator x_n = x_{n-1} ^ v_ctz(n), as (N, 2) u32.

    That recurrence yields Gray-code order, sobol(n ^ (n >> 1)), not sobol(n) (ALGORITHMS.md
    section 1); every power-of-two prefix is the same point set.
    """
    n = _u32(n)
    gray = n ^ (n >> np.uint32(1))
    return np.stack([sobol(gray, 0), sobol(gray, 1)], axis=-1)


# ---------------------------------------------------------------------------------------------
# Hashing and Owen scrambling


def laine_karras(x, seed) -> np.ndarray:
    """Laine-Karras permutation as given by Burley 2020 (JCGT 9(4)), on bit-reversed values.

    Every constant is even, so each ``x ^= x * c`` flips bit k by a function of bits below k only.
    """
    x = _u32(x) + _u32(seed)
    for constant in LAINE_KARRAS_CONSTANTS:
        x ^= x * np.uint32(constant)
    return x


def nested_uniform_scramble(x, seed) -> np.ndarray:
    """Owen scrambling by hashing (Burley 2020): rev(laine_karras(rev(x), seed))."""
    return rev32(laine_karras(rev32(x), seed))


def fmix32(x) -> np.ndarray:
    """murmur3 32-bit finaliser, an avalanche hash (fmix32(0) = 0)."""
    x = _u32(x)
    x = x ^ (x >> np.uint32(16))  # a new array: the caller's is not written
    x *= np.uint32(FMIX32_CONSTANTS[0])
    x ^= x >> np.uint32(13)
    x *= np.uint32(FMIX32_CONSTANTS[1])
    x ^= x >> np.uint32(16)
    return x


def pixel_seeds(pixel_id) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(index-shuffle seed, u0 seed, u1 seed) of each pixel: independent fmix32 hashes."""
    pixel_id = _u32(pixel_id)
    shuffle, seed_u0, seed_u1 = (
        fmix32(pixel_id + np.uint32(offset))
        for offset in (SEED_OFFSET_SHUFFLE, SEED_OFFSET_U0, SEED_OFFSET_U1)
    )
    return shuffle, seed_u0, seed_u1


def scrambled_sobol(sample_index, pixel_id) -> tuple[np.ndarray, np.ndarray]:
    """Burley's shuffled, scrambled 2-D Sobol point (u0_u32, u1_u32) of each request:
    i' = nus(i, s), u0 = nus(sobol(i', 0), s0), u1 = nus(sobol(i', 1), s1).

    Evaluated without the reversals that cancel: with i' = rev(LK(rev(i), s)),
    rev(sobol(i', 0)) = i' and rev(sobol(i', 1)) = _pascal_mod2_reversed(i'), so each
    dimension is rev(LK(., s_d)) of those. tests/test_model.py checks this against the
    composition as written.
    """
    seed_shuffle, seed_u0, seed_u1 = pixel_seeds(pixel_id)
    shuffled = rev32(laine_karras(rev32(sample_index), seed_shuffle))
    u0 = rev32(laine_karras(shuffled, seed_u0))
    u1 = rev32(laine_karras(_pascal_mod2_reversed(shuffled), seed_u1))
    return u0, u1


# ---------------------------------------------------------------------------------------------
# Arithmetic kernels


def inv_sqrt(x_q31, config: SamplerConfig = PAPER_CONFIG) -> tuple[np.ndarray, np.ndarray]:
    """fixed_inv_sqrt_newton: 1/sqrt(x) for x in Q1.31, x > 0 (x = 0 is read as 2^-31).

    Returns (mant_q2_30, exponent) with 1/sqrt(x) = mant_q2_30 / 2^30 * 2^exponent, mant in
    (1, 2]. The input is first shifted left by an even 2 * exponent bits into [0.25, 1), so the
    result is accurate over the whole positive range (the paper's fixed 0.25 x^-0.5 scaling
    overflows below 1/16).
    """
    x = np.maximum(np.asarray(x_q31, dtype=np.int64), 1)
    exponent = _bit_length_below_2_53(x)
    np.subtract(31, exponent, out=exponent)
    exponent >>= 1
    return _newton_inv_sqrt(x << (exponent << 1), config), exponent


def _inv_sqrt_top_bits(x_q31: np.ndarray, config: SamplerConfig):
    """inv_sqrt for inputs known to lie in [2^27, 2^31), where the leading one is at bit 27..30
    and the even shift is 2 exactly when x < 2^29: the same result as inv_sqrt, without its
    general leading-zero count. (Callers mask the rows where their input may fall outside.)"""
    exponent = (x_q31 < (1 << 29)).astype(np.int64)
    return _newton_inv_sqrt(x_q31 << (exponent << 1), config), exponent


def round_half_up(value, drop: int):
    """value / 2^drop rounded half up (floor(value / 2^drop + 1/2)), for int64 arrays, drop >= 1.
    Truncation would bias every narrowed operand by half an LSB, and bias does not average out
    under Monte Carlo; rounding's error is zero-mean."""
    return (value + (1 << (drop - 1))) >> drop


def round_to_operand(value, drop: int, bits: int):
    """round_half_up into a signed bits-wide operand (a multiplier port; unsigned values get
    bits - 1): the value that rounds up past the largest saturates there. The callers' values
    never fall below the smallest."""
    return np.minimum(round_half_up(value, drop), (1 << (bits - 1)) - 1)


# |1 - x y^2| stays below 2^-NEWTON_RESIDUAL_SCALE in every iteration (from the ROM seed's 1.5%:
# 2 * 0.0152 + 0.0152^2 < 2^-5; stats/accuracy.py derives it and tests/test_accuracy.py checks)
NEWTON_RESIDUAL_SCALE = 5


def _newton_inv_sqrt(x_norm: np.ndarray, config: SamplerConfig) -> np.ndarray:
    """Seed ROM and Newton-Raphson on x_norm in [2^29, 2^31): 1/sqrt(x_norm / 2^31), Q2.30.

    Each step y' = y + y e / 2 with e = 1 - x y^2, every multiply on operands rounded to at most
    wide (A = mul_wide - 1) x narrow (B = mul_narrow - 1) unsigned bits, so each is one DSP:
      q = y_h (2 y - y_h)   y^2 less (y - y_h)^2 <= 2^-2B: y_h has B bits, 2 y - y_h A bits
      r = x q               x at A bits; q at B bits, or 2B bits in the last step (two DSPs),
                            q at 2^-(bits - 3) so that it may exceed 4
                            whose residual e = 1 - r is the only one not squared away after it
      y' = y + y e / 2      y at A bits, e at B bits below 2^-5 (NEWTON_RESIDUAL_SCALE)
    y itself stays a full Q2.30 register. Scales are noted as 2^-k.
    """
    a, b = config.mul_wide - 1, config.mul_narrow - 1
    x_wide = round_to_operand(x_norm, 31 - a, a + 1)  # 2^-a
    y = roms.INV_SQRT_SEED_TABLE[x_norm >> (31 - roms.INV_SQRT_SEED_BITS)]
    for step in range(config.nr_iters):
        q_bits = 2 * b if step == config.nr_iters - 1 else b
        y_narrow = round_to_operand(y, 31 - b, b + 1)  # 2^-(b - 1)
        y_wide = round_to_operand(y, 31 - a, a + 1)  # 2^-(a - 1)
        twice_y_less = round_half_up((y << 1) - (y_narrow << (31 - b)), 32 - a)  # 2^-(a - 2)
        q = y_narrow * twice_y_less  # 2^-(a + b - 3), below 4: a + b - 1 bits
        # 2^-(q_bits - 3): room up to 8, for a y that overshoots 2 (x near 1/4) must still see
        # its own r > 1; a q saturated at 4 would hide it
        q = round_half_up(q, a + b - q_bits)
        r_scale = a + q_bits - 3
        residual = (1 << r_scale) - x_wide * q  # e at 2^-r_scale, |e| < 2^-5
        residual = round_half_up(residual, r_scale - NEWTON_RESIDUAL_SCALE - b)  # 2^-(5 + b)
        correction = y_wide * residual  # y e at 2^-(a + b + 4)
        y = y + round_half_up(correction, a + b + 5 - 30)  # y e / 2 at 2^-30
    return y


def norm3(v, config: SamplerConfig = PAPER_CONFIG, in_width: int = 32) -> np.ndarray:
    """fixed_norm3: v / |v| in Q1.31 for signed in_width-bit integer vectors, shape (N, 3).

    Scale-invariant: the three components are first shifted together so that the largest has its
    leading one at bit 30, which keeps short vectors (|v| down to one LSB) as accurate as long
    ones. The squares are x_wide x_narrow and the output x_wide times the inverse square root's
    mantissa at mul_narrow - 1 bits, one DSP each: the wide operand sets the direction, the
    narrow one only the length. The most negative input is saturated to its negation; v = 0
    gives (0, 0, 1).
    """
    v = np.asarray(v, dtype=np.int64)
    return np.stack(_norm3(v[:, 0], v[:, 1], v[:, 2], config, in_width), axis=-1)


def _norm3(x, y, z, config: SamplerConfig, in_width: int, saturate: bool = True,
           length_bits: int | None = None):
    """norm3 on separate component arrays (int64), returning int64 components; length_bits is
    the length-setting operand's width (LENGTH_WIDTH, default mul_narrow)."""
    limit = (1 << (in_width - 1)) - 1
    components = [np.maximum(c, -limit) for c in (x, y, z)] if saturate else [x, y, z]
    magnitude_bits = np.abs(components[0]) | np.abs(components[1]) | np.abs(components[2])
    if in_width <= 32:
        shift = _bit_length_below_2_53(magnitude_bits)
        np.subtract(31, shift, out=shift)  # never negative
        n = [c << shift for c in components]
    else:
        shift = 31 - bit_length(magnitude_bits)
        left = np.maximum(shift, 0)
        right = np.maximum(-shift, 0)
        n = [c << left for c in components]
        for c in n:
            c >>= right
    # each component rounded half up to a wide and a narrow signed operand (only 2^31 - 1
    # rounds past the range and saturates); x_wide x_narrow >= 0, so the sum is below 2^(W+N)
    w = config.mul_wide
    b = config.mul_narrow if length_bits is None else length_bits
    wide = [round_to_operand(c, 32 - w, w) for c in n]
    sum_sq = wide[0] * round_to_operand(n[0], 32 - b, b)
    sum_sq += wide[1] * round_to_operand(n[1], 32 - b, b)
    sum_sq += wide[2] * round_to_operand(n[2], 32 - b, b)
    sum_sq >>= w + b - 31  # the top 31 bits: x in [2^27, 3 * 2^29] unless v = 0
    mant, exponent = _inv_sqrt_top_bits(sum_sq, config)
    # the mantissa (Q2.30, in (1, 2]) rounded to b - 1 unsigned bits at 2^-(b - 2)
    mant = round_to_operand(mant, 32 - b, b)
    # n mant >> (31 - exponent) at full width; n mant = wide mant 2^(64 - w - b) here
    shift_out = w + b - 33 - exponent
    half = np.int64(1 << (w + b - 34)) >> exponent  # 2^(shift_out - 1)
    out = []
    for c in wide:
        c *= mant
        c += half
        c >>= shift_out
        out.append(np.clip(c, -Q31_ONE, Q31_ONE, out=c))
    zero = magnitude_bits == 0
    if zero.any():
        out[0][zero] = 0
        out[1][zero] = 0
        out[2][zero] = Q31_ONE
    return out


def sincos(u_u32, config: SamplerConfig = PAPER_CONFIG) -> tuple[np.ndarray, np.ndarray]:
    """sincos_lut: (cos 2 pi u, sin 2 pi u) in Q1.31 from the top lut_bits bits of u.

    INTERP = 0 reads a table sampled at bin centres (phase error at most pi / 2^lut_bits);
    INTERP = 1 interpolates linearly between entries with the remaining 32 - lut_bits bits.
    """
    u = _u32(u_u32)
    entries = 1 << config.lut_bits
    index = (u >> np.uint32(32 - config.lut_bits)).astype(np.intp)
    quarter = entries // 4
    table = roms.sin_table(config.lut_bits, config.interp)
    cos_index = index + quarter
    cos_index &= entries - 1
    if not config.interp:
        return table[cos_index], table[index]
    frac_bits = 32 - config.lut_bits
    frac = (u & np.uint32((1 << frac_bits) - 1)).astype(np.int64)

    def interpolate(k):
        low = table[k]
        return low + (((table[(k + 1) & (entries - 1)] - low) * frac) >> frac_bits)

    return interpolate(cos_index), interpolate(index)


# ---------------------------------------------------------------------------------------------
# GGX visible-normal sampling


def _alpha_operand(alpha_q31, config: SamplerConfig):
    """alpha = mant 2^-(mul_narrow - 1) 2^-shift with mant rounded to an unsigned mul_narrow - 1
    bits after normalising (leading one at bit 30): the stretch needs alpha's relative precision,
    which a fixed-point alpha loses as it gets small. alpha <= 0 (an error) is read as 1."""
    alpha = np.maximum(np.asarray(alpha_q31, dtype=np.int64), 1)
    shift = 31 - _bit_length_below_2_53(alpha)
    b = config.mul_narrow
    return round_to_operand(alpha << shift, 32 - b, b), shift


def _stretched_view(alpha_q31, wi_q31, config: SamplerConfig):
    """Stages 1-4 of ggx_vndf: v = (alpha wi_x, alpha wi_y, wi_z) as components, the error, and
    alpha as (mant, shift). alpha wi is one DSP: alpha's mantissa (narrow) times wi rounded to
    the wide operand, rounded half up into Q1.31."""
    alpha = np.asarray(alpha_q31, dtype=np.int64)
    wi_x, wi_y, wi_z = np.ascontiguousarray(np.asarray(wi_q31, dtype=np.int64).T)
    # Each square < 2^62, the sum < 3 * 2^62: unsigned 64-bit (squares of the two's complement
    # bit patterns, exact mod 2^64). |wi|^2 < 1/4 is 2^60 in Q2.62.
    sq = [c.view(np.uint64) for c in (wi_x, wi_y, wi_z)]
    sum_sq = sq[0] * sq[0]
    sum_sq += sq[1] * sq[1]
    sum_sq += sq[2] * sq[2]
    too_short = sum_sq < np.uint64(1 << 60)
    mant, shift = _alpha_operand(alpha, config)
    w, b = config.mul_wide, config.mul_narrow
    # mant 2^-(b - 1) 2^-shift times wi 2^-(w - 1), into Q1.31
    drop = w + b - 33 + shift
    v_x = round_half_up(mant * round_to_operand(wi_x, 32 - w, w), drop)
    v_y = round_half_up(mant * round_to_operand(wi_y, 32 - w, w), drop)
    error = (alpha <= 0) | too_short | ((v_x | v_y | wi_z) == 0)
    if error.any():  # a bad request continues as the normal view, keeping the datapath defined
        v_x[error] = 0
        v_y[error] = 0
        wi_z = np.where(error, Q31_ONE, wi_z)
    return (v_x, v_y, wi_z), error, (mant, shift)


def ggx_vndf_error(alpha_q31, wi_q31, config: SamplerConfig = PAPER_CONFIG) -> np.ndarray:
    """The error flag axis_ggx_vndf raises: alpha <= 0, |wi| < 0.5, or alpha * wi_xy (rounded
    to Q1.31 by the datapath's widths) and wi_z all zero (alpha too small for a grazing view to
    stretch into a direction)."""
    return _stretched_view(alpha_q31, wi_q31, config)[1]


def ggx_vndf(u0_u32, u1_u32, alpha_q31, wi_q31, config: SamplerConfig = PAPER_CONFIG):
    """axis_ggx_vndf: GGX visible normal by spherical caps (Dupuy & Benyoub, HPG 2023).

    Returns int32 (N, 3) Q1.31 unit half-vectors; error requests give (0, 0, 1). u0 drives the
    azimuth, u1 the cap height. Scales are noted as 2^-k: value = int * 2^-k.
    """
    m, _ = _ggx_vndf(u0_u32, u1_u32, alpha_q31, wi_q31, config)
    return m


def _ggx_vndf(u0_u32, u1_u32, alpha_q31, wi_q31, config: SamplerConfig,
              out: np.ndarray | None = None):
    """ggx_vndf and its error flags; the half-vectors go into out (int32, N x 3) if given."""
    u0 = _u32(u0_u32)
    u1 = np.asarray(u1_u32).astype(np.uint64)
    alpha = np.asarray(alpha_q31, dtype=np.int64)
    v, error, (alpha_mant, alpha_shift) = _stretched_view(alpha, wi_q31, config)
    # alpha < 1 keeps alpha wi_xy above -2^31, so only wi_z can need norm3's saturation
    v_x, v_y, v_z = v
    # the view's length at cap_width: h = c + ws cancels as u1 -> 1, where the cap's radius
    # (from ws_z) must match |ws_xy|
    ws_x, ws_y, ws_z = _norm3(v_x, v_y, np.maximum(v_z, -Q31_ONE), config, 32, saturate=False,
                              length_bits=config.cap_width)

    # 1 - z = u1 (1 + ws_z) and h_z = z + ws_z = (1 - u1)(1 + ws_z), both exact at 2^-63:
    # computing h_z directly avoids the cancellation of z + ws_z as u1 -> 1.
    one_plus_ws_z = (np.int64(1 << 31) + ws_z).view(np.uint64)  # [1, 2^32)
    one_minus_z = u1 * one_plus_ws_z
    h_z = (np.uint64(1 << 32) - u1) * one_plus_ws_z

    # s^2 = (1 - z)(1 + z) with 1 + z = 2 - (1 - z): the smaller factor f is exact and is
    # normalised by an even shift so its sqrt keeps relative precision near the cap's rim.
    one_plus_z = np.uint64(0) - one_minus_z  # 2^64 - (1 - z), wraps only when 1 - z = 0
    small = np.minimum(one_minus_z, one_plus_z)
    large = np.maximum(one_minus_z, one_plus_z)
    shift_even = (64 - bit_length(small)) & ~1
    small_mant = ((small << shift_even.view(np.uint64)) >> np.uint64(32)).view(np.int64)
    large_mant = (large >> np.uint64(32)).view(np.int64)
    # both mantissas (leading one at bit 31 or 30) rounded to unsigned w - 1 and c - 1 bits (c
    # = cap_width: where h cancels s must match |ws_xy|); x, their product's top 31 bits, in
    # [2^28, 2^31) except on the rim (small = 0), where s is set to 0 below
    w, b, c = config.mul_wide, config.mul_narrow, config.cap_width
    x_q31 = round_to_operand(small_mant, 33 - w, w) * round_to_operand(large_mant, 33 - c, c)
    x_q31 >>= w + c - 33
    mant, exponent = _inv_sqrt_top_bits(x_q31, config)
    # s = x / sqrt(x): x at 2^-(w - 1) times the mantissa at 2^-(c - 2), then half the factor's
    # even shift taken back and the exponent applied, rounded into Q1.31
    s = round_to_operand(x_q31, 32 - w, w) * round_to_operand(mant, 32 - c, c)
    s = np.minimum(round_half_up(s, w + c - 35 + (shift_even >> 1) - exponent), Q31_ONE)
    s[small == 0] = 0  # u1 = 0: the rim, s = 0

    cos_phi, sin_phi = sincos(u0, config)
    # s (2^-(w-1)) times cos and sin (2^-(b-1)), one DSP each, rounded to h at 2^-30: the cap
    # radius takes the wide operand, since a narrowed cos errs only in proportion to s
    s_wide = round_to_operand(s, 32 - w, w)
    h_x = round_half_up(s_wide * round_to_operand(cos_phi, 32 - b, b), w + b - 32) + (ws_x >> 1)
    h_y = round_half_up(s_wide * round_to_operand(sin_phi, 32 - b, b), w + b - 32) + (ws_y >> 1)
    # g = (alpha h_x, alpha h_y, h_z) at 2^-61: alpha's mantissa times h rounded to the wide
    # operand (2^-(w - 2)) is at 2^-(w + b - 3) 2^-shift; |g| < 2^62, so norm3's input
    # saturation cannot act here and is skipped
    up = 65 - w - b  # one more than the scale needs, for rounding by shift + 1
    g_x = round_half_up((alpha_mant * round_to_operand(h_x, 32 - w, w)) << up, alpha_shift + 1)
    g_y = round_half_up((alpha_mant * round_to_operand(h_y, 32 - w, w)) << up, alpha_shift + 1)
    m = _norm3(g_x, g_y, (h_z >> np.uint64(2)).view(np.int64), config, 64, saturate=False)
    out = np.empty((len(u0), 3), dtype=np.int32) if out is None else out
    for axis in range(3):
        out[:, axis] = m[axis]
    if config.visible_guard:
        out[~visible_proven(out, wi_q31)] = UNIT_Z_Q31
    out[error] = UNIT_Z_Q31
    return out, error


# The guard's floors: m's top 25 bits and the view's top 18 (one 25 x 18 multiply, one DSP48E1,
# per component). With a = m >> 7, b = wi >> 14 and the remainders r in [0, 2^7), t in
# [0, 2^14): m wi - a b 2^21 = 2^7 a t + 2^14 b r + r t > -(2^45 + 2^38) per component
# (|a| <= 2^24, |b| <= 2^17), so sum a b >= 3 (2^24 + 2^17) proves wi . m > 0 exactly
GUARD_M_DROP, GUARD_VIEW_DROP = 7, 14
GUARD_BOUND = 3 * ((1 << 24) + (1 << 17))


def visible_proven(h_q31, wi_q31) -> np.ndarray:
    """Where the guard proves the half-vector visible from the view (wi . h > 0) by its floors'
    dot product; elsewhere the datapath answers the normal, visible from every view above the
    horizon, so no sample behind the view's terminator leaves it (ALGORITHMS.md 4: where
    h = c + wi_std cancels as u1 -> 1 its direction is the rounding's)."""
    h = np.asarray(h_q31, dtype=np.int64) >> GUARD_M_DROP
    wi = np.broadcast_to(np.asarray(wi_q31, dtype=np.int64), h.shape) >> GUARD_VIEW_DROP
    return (h * wi).sum(axis=1) >= GUARD_BOUND


# Requests per numpy pass in sample(): large enough to amortise Python overhead, small enough
# that the intermediates stay in cache (measured best on this machine's 2 cores).
SAMPLE_CHUNK = 3 << 14


def sample(sample_index, pixel_id, alpha_q31, wi_q31, config: SamplerConfig = PAPER_CONFIG):
    """axis_vndf_sampler: (h_q31 (N, 3) int32, error (N,) bool) for each request."""
    sample_index = _u32(sample_index)
    pixel_id = _u32(pixel_id)
    alpha = np.asarray(alpha_q31, dtype=np.int64)
    wi = np.asarray(wi_q31, dtype=np.int64)
    h = np.empty((len(sample_index), 3), dtype=np.int32)
    error = np.empty(len(sample_index), dtype=bool)
    for start in range(0, len(sample_index), SAMPLE_CHUNK):
        part = slice(start, start + SAMPLE_CHUNK)
        u0, u1 = scrambled_sobol(sample_index[part], pixel_id[part])
        _, error[part] = _ggx_vndf(u0, u1, alpha[part], wi[part], config, out=h[part])
    return h, error
