// The bit-exact model of dut/model.py as one per-request C++ kernel, compiled by g++ on first use
// and called through ctypes by flow/compiled_model.py. dut/model.py stays the reference: this
// file follows it function for function (the same names, the same operations in the same order,
// its comments give the formats and bounds), and tests/test_compiled_model.py holds the two equal
// bit for bit. Where numpy wraps (uint32 hashes, uint64 products) this uses the same unsigned
// types; every signed intermediate fits int64 by the bounds stated in dut/model.py, left shifts
// of signed values go through uint64 so that they are defined for negative operands, and right
// shifts of negative values are arithmetic (g++ defines them so, as numpy's are).
#include <algorithm>
#include <cstdlib>
#include <cstdint>

namespace {

constexpr int64_t kQ31One = (int64_t{1} << 31) - 1;
constexpr uint32_t kLaineKarras[4] = {0x6C50B47Cu, 0xB82F1E52u, 0xC7AFE638u, 0x8D22F6E6u};
constexpr uint32_t kFmix32[2] = {0x85EBCA6Bu, 0xC2B2AE35u};
constexpr uint32_t kSeedOffsetShuffle = 0x9E3779B9u;
constexpr uint32_t kSeedOffsetU0 = 0x3C6EF372u;
constexpr uint32_t kSeedOffsetU1 = 0xDAA66D2Bu;
constexpr uint32_t kButterflyMasks[5] = {0x55555555u, 0x33333333u, 0x0F0F0F0Fu, 0x00FF00FFu,
                                         0x0000FFFFu};
constexpr int kInvSqrtSeedBits = 6;     // roms.INV_SQRT_SEED_BITS
constexpr int kNewtonResidualScale = 5;  // model.NEWTON_RESIDUAL_SCALE
constexpr int kGuardMDrop = 7;      // model.GUARD_M_DROP
constexpr int kGuardViewDrop = 14;  // model.GUARD_VIEW_DROP
constexpr int64_t kGuardBound = 3 * ((int64_t{1} << 24) + (int64_t{1} << 17));  // model.GUARD_BOUND

// The RTL parameters of model.SamplerConfig and the ROM tables of dut/roms.py.
struct Config {
    int lut_bits;
    int interp;
    int nr_iters;
    int mul_wide;
    int mul_narrow;
    int cap_width;
    bool visible_guard;
    const int64_t* sin_table;
    const int64_t* inv_sqrt_seed_table;
};

int64_t shift_left(int64_t value, int amount) {
    return static_cast<int64_t>(static_cast<uint64_t>(value) << amount);
}

int bit_length(uint64_t x) { return x == 0 ? 0 : 64 - __builtin_clzll(x); }

uint32_t rev32(uint32_t x) {
    for (int k = 0; k < 3; ++k) {
        const int shift = 1 << k;
        x = ((x >> shift) & kButterflyMasks[k]) | ((x & kButterflyMasks[k]) << shift);
    }
    return __builtin_bswap32(x);
}

uint32_t pascal_mod2_reversed(uint32_t x) {
    for (int k = 0; k < 5; ++k) x ^= (x & ~kButterflyMasks[k]) >> (1 << k);
    return x;
}

uint32_t laine_karras(uint32_t x, uint32_t seed) {
    x += seed;
    for (uint32_t constant : kLaineKarras) x ^= x * constant;
    return x;
}

uint32_t fmix32(uint32_t x) {
    x ^= x >> 16;
    x *= kFmix32[0];
    x ^= x >> 13;
    x *= kFmix32[1];
    x ^= x >> 16;
    return x;
}

// model.scrambled_sobol on count requests: a loop of 32-bit operations only, which the compiler
// turns into vector instructions.
void scrambled_sobol(const uint32_t* __restrict sample_index, const uint32_t* __restrict pixel_id,
                     uint64_t count, uint32_t* __restrict u0, uint32_t* __restrict u1) {
    for (uint64_t i = 0; i < count; ++i) {
        const uint32_t seed_shuffle = fmix32(pixel_id[i] + kSeedOffsetShuffle);
        const uint32_t seed_u0 = fmix32(pixel_id[i] + kSeedOffsetU0);
        const uint32_t seed_u1 = fmix32(pixel_id[i] + kSeedOffsetU1);
        const uint32_t shuffled = rev32(laine_karras(rev32(sample_index[i]), seed_shuffle));
        u0[i] = rev32(laine_karras(shuffled, seed_u0));
        u1[i] = rev32(laine_karras(pascal_mod2_reversed(shuffled), seed_u1));
    }
}

int64_t round_half_up(int64_t value, int drop) {
    return (value + (int64_t{1} << (drop - 1))) >> drop;
}

int64_t round_to_operand(int64_t value, int drop, int bits) {
    return std::min(round_half_up(value, drop), (int64_t{1} << (bits - 1)) - 1);
}

// Requests per block: each stage below runs over a whole block before the next, so the
// requests' long dependency chains (three inverse square roots in series) overlap in the core
// instead of waiting on one another; the block's intermediates stay in L1.
constexpr int kBlock = 64;

// model._newton_inv_sqrt on count values, the iteration outermost for the same reason.
void newton_inv_sqrt(const int64_t* x_norm, int count, const Config& config, int64_t* y) {
    const int a = config.mul_wide - 1;
    const int b = config.mul_narrow - 1;
    int64_t x_wide[kBlock];
    for (int i = 0; i < count; ++i) {
        x_wide[i] = round_to_operand(x_norm[i], 31 - a, a + 1);
        y[i] = config.inv_sqrt_seed_table[x_norm[i] >> (31 - kInvSqrtSeedBits)];
    }
    for (int step = 0; step < config.nr_iters; ++step) {
        const int q_bits = step == config.nr_iters - 1 ? 2 * b : b;
        const int r_scale = a + q_bits - 3;
        for (int i = 0; i < count; ++i) {
            const int64_t y_narrow = round_to_operand(y[i], 31 - b, b + 1);
            const int64_t y_wide = round_to_operand(y[i], 31 - a, a + 1);
            const int64_t twice_y_less = round_half_up(shift_left(y[i], 1) -
                                                       shift_left(y_narrow, 31 - b), 32 - a);
            const int64_t q = round_half_up(y_narrow * twice_y_less, a + b - q_bits);
            const int64_t residual = round_half_up((int64_t{1} << r_scale) - x_wide[i] * q,
                                                   r_scale - kNewtonResidualScale - b);
            y[i] += round_half_up(y_wide * residual, a + b + 5 - 30);
        }
    }
}

// model._inv_sqrt_top_bits: the mantissas, with the exponents (0 or 1).
void inv_sqrt_top_bits(const int64_t* x_q31, int count, const Config& config, int64_t* mant,
                       int* exponent) {
    int64_t x_norm[kBlock];
    for (int i = 0; i < count; ++i) {
        exponent[i] = x_q31[i] < (int64_t{1} << 29) ? 1 : 0;
        x_norm[i] = shift_left(x_q31[i], 2 * exponent[i]);
    }
    newton_inv_sqrt(x_norm, count, config, mant);
}

// model._norm3 without input saturation (the only way ggx_vndf calls it), in_width 32 or 64,
// on count vectors.
template <bool wide_input>
void norm3(const int64_t (*in)[3], int count, int length_bits, const Config& config,
           int64_t (*out)[3]) {
    const int w = config.mul_wide;
    const int b = length_bits;
    int64_t wide[kBlock][3], sum_sq[kBlock] = {}, mant[kBlock];
    int exponent[kBlock];
    bool zero[kBlock];
    for (int i = 0; i < count; ++i) {
        const uint64_t magnitude_bits = static_cast<uint64_t>(
            std::abs(in[i][0]) | std::abs(in[i][1]) | std::abs(in[i][2]));
        zero[i] = magnitude_bits == 0;
        const int shift = 31 - bit_length(magnitude_bits);
        sum_sq[i] = 0;
        for (int axis = 0; axis < 3; ++axis) {
            const int64_t n = !wide_input || shift >= 0 ? shift_left(in[i][axis], shift)
                                                        : in[i][axis] >> -shift;
            wide[i][axis] = round_to_operand(n, 32 - w, w);
            sum_sq[i] += wide[i][axis] * round_to_operand(n, 32 - b, b);
        }
        sum_sq[i] >>= w + b - 31;
    }
    inv_sqrt_top_bits(sum_sq, count, config, mant, exponent);
    for (int i = 0; i < count; ++i) {
        const int64_t mant_narrow = round_to_operand(mant[i], 32 - b, b);
        const int shift_out = w + b - 33 - exponent[i];
        const int64_t half = (int64_t{1} << (w + b - 34)) >> exponent[i];
        for (int axis = 0; axis < 3; ++axis) {
            out[i][axis] = std::clamp((wide[i][axis] * mant_narrow + half) >> shift_out,
                                      -kQ31One, kQ31One);
        }
        if (zero[i]) {
            out[i][0] = 0;
            out[i][1] = 0;
            out[i][2] = kQ31One;
        }
    }
}

void sincos(uint32_t u, const Config& config, int64_t* cos_phi, int64_t* sin_phi) {
    const uint32_t entries = 1u << config.lut_bits;
    const uint32_t index = u >> (32 - config.lut_bits);
    const uint32_t cos_index = (index + entries / 4) & (entries - 1);
    const int64_t* table = config.sin_table;
    if (!config.interp) {
        *cos_phi = table[cos_index];
        *sin_phi = table[index];
        return;
    }
    const int frac_bits = 32 - config.lut_bits;
    const int64_t frac = u & ((uint32_t{1} << frac_bits) - 1);
    auto interpolate = [&](uint32_t k) {
        const int64_t low = table[k];
        return low + (((table[(k + 1) & (entries - 1)] - low) * frac) >> frac_bits);
    };
    *cos_phi = interpolate(cos_index);
    *sin_phi = interpolate(index);
}

// model._ggx_vndf on count (at most kBlock) requests: the half-vectors and the error flags.
void ggx_vndf(const uint32_t* u0, const uint32_t* u1, const int32_t* alpha,
              const int32_t (*wi)[3], int count, const Config& config, int32_t (*h_out)[3],
              uint8_t* error) {
    const int w = config.mul_wide;
    const int b = config.mul_narrow;
    const int c = config.cap_width;
    int64_t v[kBlock][3], alpha_mant[kBlock];
    int alpha_shift[kBlock];
    // model._stretched_view; a bad request continues as the normal view
    for (int i = 0; i < count; ++i) {
        uint64_t sum_sq = 0;
        for (int axis = 0; axis < 3; ++axis) {
            const uint64_t component = static_cast<uint64_t>(static_cast<int64_t>(wi[i][axis]));
            sum_sq += component * component;
        }
        const bool too_short = sum_sq < (uint64_t{1} << 60);
        const int64_t alpha_positive = std::max<int64_t>(alpha[i], 1);
        alpha_shift[i] = 31 - bit_length(static_cast<uint64_t>(alpha_positive));
        alpha_mant[i] = round_to_operand(shift_left(alpha_positive, alpha_shift[i]), 32 - b, b);
        const int drop = w + b - 33 + alpha_shift[i];
        v[i][0] = round_half_up(alpha_mant[i] * round_to_operand(wi[i][0], 32 - w, w), drop);
        v[i][1] = round_half_up(alpha_mant[i] * round_to_operand(wi[i][1], 32 - w, w), drop);
        v[i][2] = wi[i][2];
        error[i] = alpha[i] <= 0 || too_short || (v[i][0] | v[i][1] | v[i][2]) == 0;
        if (error[i]) {
            v[i][0] = 0;
            v[i][1] = 0;
            v[i][2] = kQ31One;
        }
        v[i][2] = std::max(v[i][2], -kQ31One);
    }
    int64_t ws[kBlock][3];
    norm3<false>(v, count, c, config, ws);

    int64_t x_q31[kBlock] = {}, mant[kBlock];
    int shift_even[kBlock], exponent[kBlock];
    uint64_t h_z[kBlock];
    bool rim[kBlock];
    for (int i = 0; i < count; ++i) {
        const uint64_t one_plus_ws_z = static_cast<uint64_t>((int64_t{1} << 31) + ws[i][2]);
        const uint64_t one_minus_z = uint64_t{u1[i]} * one_plus_ws_z;
        h_z[i] = ((uint64_t{1} << 32) - u1[i]) * one_plus_ws_z;
        const uint64_t one_plus_z = uint64_t{0} - one_minus_z;
        const uint64_t small = std::min(one_minus_z, one_plus_z);
        const uint64_t large = std::max(one_minus_z, one_plus_z);
        rim[i] = small == 0;  // u1 = 0: s = 0 below
        shift_even[i] = (64 - bit_length(small)) & ~1;
        const int64_t small_mant = rim[i] ? 0 : static_cast<int64_t>((small << shift_even[i]) >> 32);
        const int64_t large_mant = static_cast<int64_t>(large >> 32);
        x_q31[i] = (round_to_operand(small_mant, 33 - w, w) *
                    round_to_operand(large_mant, 33 - c, c)) >> (w + c - 33);
    }
    inv_sqrt_top_bits(x_q31, count, config, mant, exponent);

    int64_t g[kBlock][3];
    const int up = 65 - w - b;
    for (int i = 0; i < count; ++i) {
        int64_t s = round_to_operand(x_q31[i], 32 - w, w) * round_to_operand(mant[i], 32 - c, c);
        s = std::min(round_half_up(s, w + c - 35 + (shift_even[i] >> 1) - exponent[i]), kQ31One);
        if (rim[i]) s = 0;
        int64_t cos_phi, sin_phi;
        sincos(u0[i], config, &cos_phi, &sin_phi);
        const int64_t s_wide = round_to_operand(s, 32 - w, w);
        const int64_t h_x = round_half_up(s_wide * round_to_operand(cos_phi, 32 - b, b),
                                          w + b - 32) + (ws[i][0] >> 1);
        const int64_t h_y = round_half_up(s_wide * round_to_operand(sin_phi, 32 - b, b),
                                          w + b - 32) + (ws[i][1] >> 1);
        g[i][0] = round_half_up(shift_left(alpha_mant[i] * round_to_operand(h_x, 32 - w, w), up),
                                alpha_shift[i] + 1);
        g[i][1] = round_half_up(shift_left(alpha_mant[i] * round_to_operand(h_y, 32 - w, w), up),
                                alpha_shift[i] + 1);
        g[i][2] = static_cast<int64_t>(h_z[i] >> 2);
    }
    int64_t m[kBlock][3];
    norm3<true>(g, count, b, config, m);
    for (int i = 0; i < count; ++i) {
        // model.visible_proven: the floors' dot product proves wi . h > 0, or the normal
        int64_t floors_dot = 0;
        for (int axis = 0; axis < 3; ++axis) {
            floors_dot += (m[i][axis] >> kGuardMDrop) * (int64_t{wi[i][axis]} >> kGuardViewDrop);
        }
        const bool normal = error[i] || (config.visible_guard && floors_dot < kGuardBound);
        for (int axis = 0; axis < 3; ++axis) {
            h_out[i][axis] = normal ? (axis == 2 ? static_cast<int32_t>(kQ31One) : 0)
                                    : static_cast<int32_t>(m[i][axis]);
        }
    }
}

Config make_config(const int32_t parameters[7], const int64_t* sin_table,
                   const int64_t* inv_sqrt_seed_table) {
    return {parameters[0], parameters[1], parameters[2], parameters[3], parameters[4],
            parameters[5], parameters[6] != 0, sin_table, inv_sqrt_seed_table};
}

}  // namespace

extern "C" {

// parameters: LUT_BITS, INTERP, NR_ITERS, MUL_WIDE, MUL_NARROW, CAP_WIDTH, VISIBLE_GUARD
// (model.SamplerConfig).
void compiled_ggx_vndf(const uint32_t* u0, const uint32_t* u1, const int32_t* alpha_q31,
                       const int32_t* wi_q31, uint64_t count, const int32_t* parameters,
                       const int64_t* sin_table, const int64_t* inv_sqrt_seed_table,
                       int32_t* h_q31, uint8_t* error) {
    const Config config = make_config(parameters, sin_table, inv_sqrt_seed_table);
    for (uint64_t start = 0; start < count; start += kBlock) {
        const int block = static_cast<int>(std::min<uint64_t>(kBlock, count - start));
        ggx_vndf(u0 + start, u1 + start, alpha_q31 + start,
                 reinterpret_cast<const int32_t(*)[3]>(wi_q31 + 3 * start), block, config,
                 reinterpret_cast<int32_t(*)[3]>(h_q31 + 3 * start), error + start);
    }
}

void compiled_sample(const uint32_t* sample_index, const uint32_t* pixel_id,
                     const int32_t* alpha_q31, const int32_t* wi_q31, uint64_t count,
                     const int32_t* parameters, const int64_t* sin_table,
                     const int64_t* inv_sqrt_seed_table, int32_t* h_q31, uint8_t* error) {
    const Config config = make_config(parameters, sin_table, inv_sqrt_seed_table);
    uint32_t u0[kBlock], u1[kBlock];
    for (uint64_t start = 0; start < count; start += kBlock) {
        const int block = static_cast<int>(std::min<uint64_t>(kBlock, count - start));
        scrambled_sobol(sample_index + start, pixel_id + start, block, u0, u1);
        ggx_vndf(u0, u1, alpha_q31 + start,
                 reinterpret_cast<const int32_t(*)[3]>(wi_q31 + 3 * start), block, config,
                 reinterpret_cast<int32_t(*)[3]>(h_q31 + 3 * start), error + start);
    }
}

void compiled_scrambled_sobol(const uint32_t* sample_index, const uint32_t* pixel_id,
                              uint64_t count, uint32_t* u0, uint32_t* u1) {
    scrambled_sobol(sample_index, pixel_id, count, u0, u1);
}

}  // extern "C"
