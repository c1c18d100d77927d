// Latencies of the sampler's blocks, in clock-enabled cycles from input to registered output.
// Each block declares its LATENCY localparam by calling its function here and a parent adds
// its parts' functions, so no cycle count is typed twice. Included inside module bodies.

function integer inv_sqrt_latency(input integer nr_iters);
    // normalise, seed ROM read, then per Newton-Raphson iteration eight stages: round y,
    // 2 y - y_h, q, round q, x q, round e, y e, y + y e / 2
    inv_sqrt_latency = 2 + 8 * nr_iters;
endfunction

function integer norm3_latency(input integer nr_iters);
    // saturate + leading bit, shift, round operands, squares, sum, inverse sqrt, round the
    // mantissa, scale, round + saturate
    norm3_latency = 5 + inv_sqrt_latency(nr_iters) + 3;
endfunction

function integer sincos_latency(input integer interp);
    // ROM read, plus one multiply-add stage when interpolating
    sincos_latency = (interp != 0) ? 2 : 1;
endfunction

// Fixed latencies; not every including module uses all of them.
/* verilator lint_off UNUSEDPARAM */
localparam integer CONSTANT_MULTIPLY_LATENCY = 2;  // digit groups, then their sum
localparam integer LAINE_KARRAS_LATENCY = 4 * CONSTANT_MULTIPLY_LATENCY;  // four constants
localparam integer PIXEL_SEED_LATENCY = 2 * CONSTANT_MULTIPLY_LATENCY;    // fmix32: two
localparam integer SOBOL_LATENCY = 2;         // per-byte partial XORs, then their combination
// the top's scrambled point (u0, u1): seeds, index shuffle, Sobol, per-dimension scramble
localparam integer SCRAMBLED_POINT_LATENCY = PIXEL_SEED_LATENCY + LAINE_KARRAS_LATENCY
                                           + SOBOL_LATENCY + LAINE_KARRAS_LATENCY;
/* verilator lint_on UNUSEDPARAM */

function integer ggx_vndf_latency(input integer nr_iters, input integer interp);
    // normalise alpha and round wi, round alpha, alpha wi, v; norm3(ws); cap products, factor
    // normalise, round the factors, s^2; inv sqrt; round s^2 and the mantissa, their product,
    // s; sincos; round s and (cos, sin), their products, h; round h, alpha h, g; norm3(m);
    // output select
    ggx_vndf_latency = 4 + norm3_latency(nr_iters) + 4 + inv_sqrt_latency(nr_iters) + 3
                     + sincos_latency(interp) + 3 + 3 + norm3_latency(nr_iters) + 1;
endfunction

function integer vndf_sampler_latency(input integer nr_iters, input integer interp);
    // the scrambled point, then the GGX core
    vndf_sampler_latency = SCRAMBLED_POINT_LATENCY + ggx_vndf_latency(nr_iters, interp);
endfunction
