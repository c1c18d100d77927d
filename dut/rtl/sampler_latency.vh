// Latencies of the sampler's blocks, in clock-enabled cycles from input to registered output.
// Each block declares its LATENCY localparam by calling its function here and a parent adds
// its parts' functions, so no cycle count is typed twice. Included inside module bodies.

/* verilator lint_off UNUSEDPARAM */
localparam integer MULTIPLY_LATENCY = 5;  // pipelined_multiply: operands, products, their
                                         // fabric registers, row sums, sum
/* verilator lint_on UNUSEDPARAM */

function integer inv_sqrt_latency(input integer nr_iters);
    // the normalising exponent, the shift, seed ROM read, then per Newton-Raphson iteration:
    // round y, 2 y - y_h, q, round q, x q, round e, y e, y + y e / 2
    inv_sqrt_latency = 3 + (5 + 3 * MULTIPLY_LATENCY) * nr_iters;
endfunction

function integer norm3_latency(input integer nr_iters);
    // the inputs, saturate + magnitudes, the shift per byte, from the highest byte, shift by
    // bytes, by bits, round operands, squares, sum, inverse sqrt, round the mantissa, scale,
    // round, saturate
    norm3_latency = 8 + MULTIPLY_LATENCY + inv_sqrt_latency(nr_iters) + 3 + MULTIPLY_LATENCY;
endfunction

function integer sincos_latency(input integer interp);
    // ROM read, its output register, plus when interpolating: low and delta, the product, the sum
    sincos_latency = (interp != 0) ? 4 + MULTIPLY_LATENCY : 2;
endfunction

// Fixed latencies; not every including module uses all of them.
/* verilator lint_off UNUSEDPARAM */
localparam integer CONSTANT_MULTIPLY_LATENCY = 3;  // digit pairs, halves, their sum
// rev(x) + seed, then four constants
localparam integer LAINE_KARRAS_LATENCY = 1 + 4 * CONSTANT_MULTIPLY_LATENCY;
// pixel_id + offset and its xor-shift, then fmix32's two constants
localparam integer PIXEL_SEED_LATENCY = 1 + 2 * CONSTANT_MULTIPLY_LATENCY;
localparam integer SOBOL_LATENCY = 2;         // per-byte partial XORs, then their combination
// the top's scrambled point (u0, u1): seeds, index shuffle, Sobol, per-dimension scramble
localparam integer SCRAMBLED_POINT_LATENCY = PIXEL_SEED_LATENCY + LAINE_KARRAS_LATENCY
                                           + SOBOL_LATENCY + LAINE_KARRAS_LATENCY;
/* verilator lint_on UNUSEDPARAM */

// ggx_vndf's sections between the blocks it waits on (ggx_vndf.v names their stages)
function integer ggx_view_cycles();
    // alpha's shift and wi rounded, alpha shifted, alpha rounded, alpha wi, the rounding's
    // bias, its shift by multiples of 8, by the rest, the error test, the error select
    ggx_view_cycles = 8 + MULTIPLY_LATENCY;
endfunction

function integer ggx_cap_cycles();
    // 1 - z and h_z, 1 + z, the smaller factor, its normalising shift per byte, from the
    // highest byte, the shift, the factors rounded, s^2
    ggx_cap_cycles = 6 + 2 * MULTIPLY_LATENCY;
endfunction

function integer ggx_radius_cycles();
    // s^2 and the mantissa rounded, their product, the rounding's bias, its shift by multiples
    // of 8, by the rest, saturation
    ggx_radius_cycles = 5 + MULTIPLY_LATENCY;
endfunction

function integer ggx_half_vector_cycles();
    // s, cos and sin rounded, s cos and s sin, their rounding, h, h rounded, alpha h, the
    // unstretch's bias, its shift by multiples of 8, by the rest
    ggx_half_vector_cycles = 7 + 2 * MULTIPLY_LATENCY;
endfunction

function integer ggx_vndf_latency(input integer nr_iters, input integer interp);
    // the view's stretch, norm3(ws), the cap, inv sqrt, s, sincos, h and g, norm3(m), the
    // output select
    ggx_vndf_latency = ggx_view_cycles() + norm3_latency(nr_iters) + ggx_cap_cycles()
                     + inv_sqrt_latency(nr_iters) + ggx_radius_cycles() + sincos_latency(interp)
                     + ggx_half_vector_cycles() + norm3_latency(nr_iters) + 1;
endfunction

function integer vndf_sampler_latency(input integer nr_iters, input integer interp);
    // the scrambled point, then the GGX core
    vndf_sampler_latency = SCRAMBLED_POINT_LATENCY + ggx_vndf_latency(nr_iters, interp);
endfunction
