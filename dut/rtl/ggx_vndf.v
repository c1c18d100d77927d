// ggx_vndf: GGX visible normal by spherical caps (Dupuy and Benyoub, HPG 2023), datapath with
// clock enable. In: u0, u1 unsigned Q0.32 (u0 azimuth, u1 cap height), alpha and wi Q1.31.
// Out: unit half-vector m in Q1.31 and an error flag. Operands are rounded half up to
// MUL_WIDE x MUL_NARROW signed bits (one DSP) where an error only scales what it multiplies
// (cos, sin, alpha as a normalised mantissa, the half-vector's length), to MUL_WIDE x CAP_WIDTH
// where h = c + ws cancels as u1 -> 1 and a length must hold closely (the view's normalisation,
// the cap radius s), exact for the cap height and |wi|^2 of the error predicate. Each multiply
// is a pipelined_multiply of its own, and no stage chains two carry chains or a barrel shift
// with an add (a variable rounding shift takes two stages: the bias, then the shift). The steps,
// scales 2^-k:
//   ws = norm3(alpha wi_x, alpha wi_y, wi_z)                v rounded into Q1.31
//   1 - z = u1 (1 + ws_z), h_z = (1 - u1)(1 + ws_z)       exact at 2^-63: h_z = z + ws_z
//                                                          never cancels as u1 -> 1
//   s = sqrt((1 - z)(1 + z)), 1 + z = 2 - (1 - z)           the smaller factor is exact and
//                                                          normalised by an even shift
//   h = (s cos 2 pi u0 + ws_x, s sin 2 pi u0 + ws_y, h_z)   2^-30 (|h| < 2); s at MUL_WIDE,
//                                                          cos and sin at MUL_NARROW bits
//   m = norm3(alpha h_x, alpha h_y, h_z)                    2^-61, 64-bit components
// Error (m = (0, 0, 1)): alpha <= 0, |wi| < 0.5, or (alpha wi_x, alpha wi_y) rounded to zero
// with wi_z = 0. wi_z <= 0 is valid input. With VISIBLE_GUARD, m is (0, 0, 1) too where the
// dot product of floors of m and wi (25 and 18 bits) does not prove wi . m > 0: where h = c + ws
// cancels, m's direction is the rounding's and can fall behind the view's terminator, an answer
// the VNDF gives no density; the normal is visible from every view above the horizon.
// dut/model.py ggx_vndf() is the bit-exact reference.
// Latency ggx_vndf_latency(NR_ITERS, INTERP) + ggx_visible_guard_cycles(VISIBLE_GUARD) cycles
// of ce; in_aux rides alongside.
`resetall
`timescale 1ns / 1ps
`default_nettype none

module ggx_vndf #(
    parameter integer LUT_BITS = 10,  // sin/cos ROM address bits
    parameter integer INTERP = 0,     // 1: interpolate sin/cos between ROM entries
    parameter integer NR_ITERS = 3,   // Newton-Raphson iterations of each inverse square root
    parameter integer MUL_WIDE = 25,  // signed width of a multiply's wide operand
    parameter integer MUL_NARROW = 18, // signed width of a multiply's narrow operand
    parameter integer CAP_WIDTH = 18, // signed width of the operands setting |ws| and s
    parameter integer VISIBLE_GUARD = 0, // 1: m proven visible from wi, or (0, 0, 1)
    parameter integer MUL_SPLIT = 1,  // pipelined_multiply SPLIT: 0 DSP48E1, 1 18x18 digits, 2 MULT18X18D
    parameter integer AUX_WIDTH = 1   // sideband bits delayed with the data
) (
    input  wire                 clk,
    input  wire                 ce,
    input  wire [31:0]          in_u0,
    input  wire [31:0]          in_u1,
    input  wire signed [31:0]   in_alpha,
    input  wire signed [31:0]   in_wi_x,
    input  wire signed [31:0]   in_wi_y,
    input  wire signed [31:0]   in_wi_z,
    input  wire [AUX_WIDTH-1:0] in_aux,
    output reg  signed [31:0]   out_m_x,
    output reg  signed [31:0]   out_m_y,
    output reg  signed [31:0]   out_m_z,
    output reg                  out_error,
    output reg  [AUX_WIDTH-1:0] out_aux
);

`include "sampler_latency.vh"
`include "ggx_visible_guard.vh"
`include "sampler_constants.vh"
`include "fixed_point.vh"

localparam integer LATENCY = ggx_vndf_latency(NR_ITERS, INTERP)
                           + ggx_visible_guard_cycles(VISIBLE_GUARD);
localparam signed [31:0] ONE = `Q31_ONE;

// Stage names give the cycle: _qN is cycle N; each block the datapath waits on ends a section,
// and the stages after it count from there: _cN (the cap) is cycle WS_CYCLE + N, _sN (s) is
// INV_SQRT_CYCLE + N, _hN (the half-vector) is AZIMUTH_CYCLE + N; the output register is cycle
// LATENCY. Values out of a block carry its section's suffix (_ws, _is, _az).
localparam integer WS_CYCLE = ggx_view_cycles() + norm3_latency(NR_ITERS);
localparam integer INV_SQRT_CYCLE = WS_CYCLE + ggx_cap_cycles() + inv_sqrt_latency(NR_ITERS);
localparam integer S_CYCLE = INV_SQRT_CYCLE + ggx_radius_cycles();
localparam integer AZIMUTH_CYCLE = S_CYCLE + sincos_latency(INTERP);
localparam integer VIEW_CYCLES = ggx_view_cycles();  // the stretched view enters norm3

// ---- stages 1 and 2: alpha normalised (alpha = mant 2^-shift, mant in [1/2, 1)): its shift,
// then the shifted alpha; stage 1 also rounds the view to wide operands -------------------------
// (alpha's relative precision is what the stretch needs; a fixed-point alpha of 1e-3 would keep
// ten bits fewer. The leading-bit search runs on in_alpha beside the test alpha > 0, and the
// shift waits for the next stage: the three chained bound the block)
localparam integer ALPHA_WIDTH = 5 + MUL_NARROW - 1;  // {shift, mant}
wire alpha_valid = !in_alpha[31] && (in_alpha != 32'd0);
wire [4:0] alpha_shift = alpha_valid ? 5'(7'd31 - bit_length64({32'd0, in_alpha})) : 5'd30;

reg [31:0] alpha_positive_q1;
reg [4:0] alpha_shift_q1;
reg alpha_invalid_q1;
reg signed [MUL_WIDE-1:0] wi_x_wide_q1, wi_y_wide_q1;
reg [31:0] alpha_norm_q2;

always @(posedge clk) begin
    if (ce) begin
        alpha_positive_q1 <= alpha_valid ? in_alpha : 32'd1;
        alpha_shift_q1 <= alpha_shift;
        alpha_invalid_q1 <= !alpha_valid;
        wi_x_wide_q1 <= MUL_WIDE'(round_to_operand(64'(in_wi_x), 32 - MUL_WIDE, MUL_WIDE));
        wi_y_wide_q1 <= MUL_WIDE'(round_to_operand(64'(in_wi_y), 32 - MUL_WIDE, MUL_WIDE));
        alpha_norm_q2 <= alpha_positive_q1 << alpha_shift_q1;
    end
end

// ---- stages 1 to 3: the squares of wi for the error predicate, exact, at Q2.62 ---------------
wire [63:0] wi_x_sq_q3, wi_y_sq_q3, wi_z_sq_q3;

pipelined_multiply #(.A_WIDTH(32), .B_WIDTH(32), .SPLIT(MUL_SPLIT)) wi_x_square (
    .clk(clk), .ce(ce), .in_a(in_wi_x), .in_b(in_wi_x), .out_product(wi_x_sq_q3)
);
pipelined_multiply #(.A_WIDTH(32), .B_WIDTH(32), .SPLIT(MUL_SPLIT)) wi_y_square (
    .clk(clk), .ce(ce), .in_a(in_wi_y), .in_b(in_wi_y), .out_product(wi_y_sq_q3)
);
pipelined_multiply #(.A_WIDTH(32), .B_WIDTH(32), .SPLIT(MUL_SPLIT)) wi_z_square (
    .clk(clk), .ce(ce), .in_a(in_wi_z), .in_b(in_wi_z), .out_product(wi_z_sq_q3)
);

// ---- stage 3: alpha's mantissa rounded to a narrow operand -----------------------------------
reg [MUL_NARROW-2:0] alpha_mant_q3;

always @(posedge clk) begin
    if (ce)
        alpha_mant_q3 <= (MUL_NARROW - 1)'(round_to_operand(64'(alpha_norm_q2), 32 - MUL_NARROW,
                                                            MUL_NARROW));
end

// ---- stages 4 and 5: |wi|^2 (each square < 2^62 so the sum fits 64 bits), its two adds in two
// stages; stage 5: alpha <= 0 or |wi|^2 < 1/4 (below 2^60 at Q2.62: its top four bits zero) --
localparam integer SQUARES_CYCLE = MULTIPLY_LATENCY;
reg [63:0] wi_xy_sq_q4, wi_z_sq_q4;
wire [3:0] wi_sq_top = 4'((wi_xy_sq_q4 + wi_z_sq_q4) >> 60);
reg invalid_q5;
wire alpha_invalid_q4;

always @(posedge clk) begin
    if (ce) begin
        wi_xy_sq_q4 <= wi_x_sq_q3 + wi_y_sq_q3;
        wi_z_sq_q4 <= wi_z_sq_q3;
        invalid_q5 <= alpha_invalid_q4 || (wi_sq_top == 4'd0);
    end
end

// ---- stages 4 to 6: alpha wi_x and alpha wi_y at 2^-(W+N-2) 2^-shift, one DSP each -----------
localparam integer STRETCH_WIDTH = MUL_WIDE + MUL_NARROW - 1;
wire signed [MUL_WIDE-1:0] wi_x_wide_q3, wi_y_wide_q3;
wire signed [STRETCH_WIDTH-1:0] alpha_wi_x_q6, alpha_wi_y_q6;

pipelined_multiply #(
    .A_WIDTH(MUL_NARROW - 1), .B_WIDTH(MUL_WIDE), .A_SIGNED(0), .B_SIGNED(1), .SPLIT(MUL_SPLIT)
) alpha_wi_x (
    .clk(clk), .ce(ce), .in_a(alpha_mant_q3), .in_b(wi_x_wide_q3), .out_product(alpha_wi_x_q6)
);
pipelined_multiply #(
    .A_WIDTH(MUL_NARROW - 1), .B_WIDTH(MUL_WIDE), .A_SIGNED(0), .B_SIGNED(1), .SPLIT(MUL_SPLIT)
) alpha_wi_y (
    .clk(clk), .ce(ce), .in_a(alpha_mant_q3), .in_b(wi_y_wide_q3), .out_product(alpha_wi_y_q6)
);

// ---- stages 7 to 9: the stretched view v in Q1.31, rounded half up: the bias, then the shift
// by its multiple of 8, by the rest (fixed_point.vh; rule 2 of docs/design.md) ---------------
localparam integer STRETCH_CYCLE = 3 + MULTIPLY_LATENCY;  // the products
wire [6:0] stretch_shift_q6;  // from stretch_delay
reg signed [63:0] v_x_biased_q7, v_y_biased_q7;
reg [6:0] stretch_shift_q7;
reg signed [63:0] v_x_coarse_q8, v_y_coarse_q8;
reg [2:0] stretch_fine_q8;
reg signed [31:0] v_x_q9, v_y_q9;

always @(posedge clk) begin
    if (ce) begin
        v_x_biased_q7 <= 64'(alpha_wi_x_q6) + half_up_bias({25'd0, stretch_shift_q6});
        v_y_biased_q7 <= 64'(alpha_wi_y_q6) + half_up_bias({25'd0, stretch_shift_q6});
        stretch_shift_q7 <= stretch_shift_q6;
        v_x_coarse_q8 <= shift_by_bytes(v_x_biased_q7, 1'b0, stretch_shift_q7[6:3]);
        v_y_coarse_q8 <= shift_by_bytes(v_y_biased_q7, 1'b0, stretch_shift_q7[6:3]);
        stretch_fine_q8 <= stretch_shift_q7[2:0];
        v_x_q9 <= 32'(shift_by_rest(v_x_coarse_q8, 1'b0, stretch_fine_q8));
        v_y_q9 <= 32'(shift_by_rest(v_y_coarse_q8, 1'b0, stretch_fine_q8));
    end
end

// ---- stages 10 and 11: a bad request continues as the normal view so the datapath stays
// defined: the tests (stage 10), then the select (stage 11), so the tests' LUT trees do not
// chain into the selects' 97 register resets. The zero view's test is split by component, each
// tree its own register, joined by one LUT before the selects: one 96-input tree spanned the
// placement of all three components
wire signed [31:0] wi_z_q9;
wire invalid_q9;

reg signed [31:0] v_x_q10, v_y_q10, wi_z_q10;
reg invalid_q10, v_x_zero_q10, v_y_zero_q10, wi_z_zero_q10;
reg signed [31:0] v_x_q11, v_y_q11, v_z_q11;
reg error_q11;
wire error_q10 = invalid_q10 || (v_x_zero_q10 && v_y_zero_q10 && wi_z_zero_q10);

always @(posedge clk) begin
    if (ce) begin
        v_x_q10 <= v_x_q9;
        v_y_q10 <= v_y_q9;
        wi_z_q10 <= wi_z_q9;
        invalid_q10 <= invalid_q9;
        v_x_zero_q10 <= v_x_q9 == 32'sd0;
        v_y_zero_q10 <= v_y_q9 == 32'sd0;
        wi_z_zero_q10 <= wi_z_q9 == 32'sd0;
        v_x_q11 <= error_q10 ? 32'sd0 : v_x_q10;
        v_y_q11 <= error_q10 ? 32'sd0 : v_y_q10;
        v_z_q11 <= error_q10 ? ONE : wi_z_q10;
        error_q11 <= error_q10;
    end
end

// what waits beside stages 1-11: the rounded view for alpha's mantissa; alpha's flag for the
// sum of squares, the predicate for the stretched view; alpha's shift for its mantissa, for the
// stretch and for the norm3's aux; wi_z for the stretched view; u0, u1, 1 - u1 and aux for the
// cap
wire [ALPHA_WIDTH-1:0] alpha_q11;
wire [4:0] alpha_shift_q3;
wire [31:0] u0_q11, u1_q11;
wire [32:0] one_minus_u1_q11;
wire [AUX_WIDTH-1:0] aux_q11;

// stage 1: 1 - u1 for the cap height (in (0, 2^32] at 2^-32), subtracted here and carried beside
// u1, rather than after norm3, where the subtract would feed the cap multiply's DSP input
// registers across a long route. The request is registered with it, so the carry chain ends in
// a register and not at the delay line's RAM write port (rule 4 of docs/design.md)
reg [31:0] u0_q1, u1_q1;
reg [32:0] one_minus_u1_q1;
reg [AUX_WIDTH-1:0] aux_q1;

always @(posedge clk) begin
    if (ce) begin
        u0_q1 <= in_u0;
        u1_q1 <= in_u1;
        // u1 is Q0.32: zero-extended (read as Q1.31, the paper's u > 0.51 failure)
        one_minus_u1_q1 <= 33'h1_0000_0000 - {1'b0, in_u1};
        aux_q1 <= in_aux;
    end
end

delay_line #(.WIDTH(2 * MUL_WIDE), .DEPTH(2)) view_operand_delay (
    .clk(clk),
    .ce(ce),
    .in_data({wi_y_wide_q1, wi_x_wide_q1}),
    .out_data({wi_y_wide_q3, wi_x_wide_q3})
);

delay_line #(.WIDTH(1), .DEPTH(SQUARES_CYCLE + 1 - 1)) alpha_flag_delay (
    .clk(clk),
    .ce(ce),
    .in_data(alpha_invalid_q1),
    .out_data(alpha_invalid_q4)
);

delay_line #(.WIDTH(1), .DEPTH(VIEW_CYCLES - 2 - (SQUARES_CYCLE + 2))) predicate_delay (
    .clk(clk),
    .ce(ce),
    .in_data(invalid_q5),
    .out_data(invalid_q9)
);

delay_line #(.WIDTH(5), .DEPTH(2)) shift_delay (
    .clk(clk),
    .ce(ce),
    .in_data(alpha_shift_q1),
    .out_data(alpha_shift_q3)
);

// the stretch's shift, added to its constant where it enters its delay line (stage 3): the
// stage of the bias then holds the decoder and one add
wire [6:0] stretch_shift_q3 = 7'(MUL_WIDE + MUL_NARROW - 33) + {2'd0, alpha_shift_q3};

delay_line #(.WIDTH(7), .DEPTH(STRETCH_CYCLE - 3)) stretch_delay (
    .clk(clk),
    .ce(ce),
    .in_data(stretch_shift_q3),
    .out_data(stretch_shift_q6)
);

delay_line #(.WIDTH(32), .DEPTH(VIEW_CYCLES - 2)) wi_z_delay (
    .clk(clk),
    .ce(ce),
    .in_data(in_wi_z),
    .out_data(wi_z_q9)
);

delay_line #(.WIDTH(ALPHA_WIDTH), .DEPTH(VIEW_CYCLES - 3)) alpha_delay (
    .clk(clk),
    .ce(ce),
    .in_data({alpha_shift_q3, alpha_mant_q3}),
    .out_data(alpha_q11)
);

delay_line #(.WIDTH(AUX_WIDTH + 97), .DEPTH(VIEW_CYCLES - 1)) request_delay (
    .clk(clk),
    .ce(ce),
    .in_data({aux_q1, one_minus_u1_q1, u1_q1, u0_q1}),
    .out_data({aux_q11, one_minus_u1_q11, u1_q11, u0_q11})
);

// ---- ws = normalize(v), at WS_CYCLE --------------------------------------------------------
wire signed [31:0] ws_x, ws_y, ws_z;
wire [31:0] u0_ws, u1_ws;
wire [32:0] one_minus_u1_ws;
wire [ALPHA_WIDTH-1:0] alpha_ws;
wire error_ws;
wire [AUX_WIDTH-1:0] aux_ws;

fixed_norm3 #(
    .IN_WIDTH(32),
    .NR_ITERS(NR_ITERS),
    .MUL_WIDE(MUL_WIDE),
    .MUL_NARROW(MUL_NARROW),
    .LENGTH_WIDTH(CAP_WIDTH),  // h = c + ws cancels as u1 -> 1, where |ws| = 1 must hold
    .MUL_SPLIT(MUL_SPLIT),
    .AUX_WIDTH(AUX_WIDTH + 1 + ALPHA_WIDTH + 97)
) stretched_view (
    .clk(clk),
    .ce(ce),
    .in_x(v_x_q11),
    .in_y(v_y_q11),
    .in_z(v_z_q11),
    .in_aux({aux_q11, error_q11, alpha_q11, one_minus_u1_q11, u1_q11, u0_q11}),
    .out_x(ws_x),
    .out_y(ws_y),
    .out_z(ws_z),
    .out_aux({aux_ws, error_ws, alpha_ws, one_minus_u1_ws, u1_ws, u0_ws})
);

// ---- stages c1 to c3: the cap height, as 1 - z and h_z at 2^-63 ----------------------------
// 1 + ws_z at 2^-31, in [1, 2^32): 2^31 + ws_z modulo 2^32 is ws_z with its top bit inverted,
// written so, as no carry chain may sit before the multiplies' DSP input registers
wire [31:0] one_plus_ws_z = {~ws_z[31], ws_z[30:0]};
wire [63:0] one_minus_z_c3;
wire [64:0] h_z_product_c3;

pipelined_multiply #(
    .A_WIDTH(32), .B_WIDTH(32), .A_SIGNED(0), .B_SIGNED(0), .SPLIT(MUL_SPLIT)
) cap_height (
    .clk(clk), .ce(ce), .in_a(u1_ws), .in_b(one_plus_ws_z), .out_product(one_minus_z_c3)
);
pipelined_multiply #(
    .A_WIDTH(33), .B_WIDTH(32), .A_SIGNED(0), .B_SIGNED(0), .SPLIT(MUL_SPLIT)
) cap_h_z (
    .clk(clk), .ce(ce), .in_a(one_minus_u1_ws), .in_b(one_plus_ws_z), .out_product(h_z_product_c3)
);
wire [63:0] h_z_c3 = h_z_product_c3[63:0];

// ---- stages c4 and c5: the smaller of 1 - z and 1 + z = 2 - (1 - z): the subtract, then the
// select (a subtract is registered before its select: rule 2 of docs/design.md); 1 - z is the
// smaller exactly when it is at most 1 (2^63), a bit test, not a 65-bit compare --------------
localparam integer HEIGHT_CYCLE = MULTIPLY_LATENCY;  // c3
wire [64:0] one_plus_z = 65'h1_0000_0000_0000_0000 - {1'b0, one_minus_z_c3};

reg [63:0] one_minus_z_c4, one_plus_z_c4;
reg small_is_one_minus_z_c4;
reg [63:0] small_factor_c5;
reg [31:0] large_mant_c5;

always @(posedge clk) begin
    if (ce) begin
        one_minus_z_c4 <= one_minus_z_c3;
        // the large factor < 2^64 unless the small one is 0 (the rim, s = 0)
        one_plus_z_c4 <= one_plus_z[63:0];
        small_is_one_minus_z_c4 <= !one_minus_z_c3[63] || (one_minus_z_c3[62:0] == 63'd0);
        small_factor_c5 <= small_is_one_minus_z_c4 ? one_minus_z_c4 : one_plus_z_c4;
        large_mant_c5 <= small_is_one_minus_z_c4 ? one_plus_z_c4[63:32] : one_minus_z_c4[63:32];
    end
end

// ---- stages c6 and c7: the small factor's even normalising shift, per byte and then from its
// highest byte holding a one (64 - bit length, rounded down to even: a constant per leading-one
// position, so the search gives the shift itself, with no subtract after it; 64 for a zero
// factor, the rim). No 64-bit search in one stage (rule 2 of docs/design.md) -----------------
// the even shift for a leading one at bit i: width - bit length (i + 1), rounded down to even
function [511:0] even_shifts(input integer width);
    integer i;
    begin
        for (i = 0; i < 64; i = i + 1)
            even_shifts[8 * i +: 8] = 8'((width - 1 - i) & ~1);
    end
endfunction

localparam [511:0] EVEN_SHIFTS = even_shifts(64);
localparam integer FACTOR_BYTES = 8;

wire [63:0] small_factor_c7;
wire [31:0] large_mant_c8;
reg [FACTOR_BYTES*8-1:0] byte_shifts_c6;
reg [FACTOR_BYTES-1:0] byte_ones_c6;
reg [6:0] shift_even_c7;
reg rim_c7;

genvar factor_byte;
generate
    for (factor_byte = 0; factor_byte < FACTOR_BYTES; factor_byte = factor_byte + 1)
    begin : small_factor_byte
        always @(posedge clk) begin
            if (ce) begin
                byte_shifts_c6[8 * factor_byte +: 8] <= byte_leading_entry(
                    small_factor_c5[8 * factor_byte +: 8], 8 * factor_byte, EVEN_SHIFTS);
                byte_ones_c6[factor_byte] <= |small_factor_c5[8 * factor_byte +: 8];
            end
        end
    end
endgenerate

// the factors wait beside the search: the small one for its shift (c8), the large one for its
// rounding (c9)
delay_line #(.WIDTH(64), .DEPTH(2)) small_factor_delay (
    .clk(clk),
    .ce(ce),
    .in_data(small_factor_c5),
    .out_data(small_factor_c7)
);

delay_line #(.WIDTH(32), .DEPTH(3)) large_mant_delay (
    .clk(clk),
    .ce(ce),
    .in_data(large_mant_c5),
    .out_data(large_mant_c8)
);

always @(posedge clk) begin
    if (ce) begin
        shift_even_c7 <= 7'(highest_byte_entry(byte_shifts_c6, byte_ones_c6, 8'd64));
        rim_c7 <= (byte_ones_c6 == {FACTOR_BYTES{1'b0}});
    end
end

// ---- stage c8: the shift ---------------------------------------------------------------------
wire [63:0] small_shifted = small_factor_c7 << shift_even_c7;
reg [31:0] small_mant_c8;

always @(posedge clk) begin
    if (ce)
        small_mant_c8 <= small_shifted[63:32];
end

// ---- stage c9: the factors rounded to a wide and a CAP_WIDTH unsigned operand ------------------
// (both mantissas have their leading one at bit 31 or 30, so each keeps its relative precision;
// where h = c + ws cancels s must match |ws_xy| closely)
reg [MUL_WIDE-2:0] small_wide_c9;
reg [CAP_WIDTH-2:0] large_cap_c9;

always @(posedge clk) begin
    if (ce) begin
        small_wide_c9 <= (MUL_WIDE - 1)'(round_to_operand(64'(small_mant_c8), 33 - MUL_WIDE,
                                                          MUL_WIDE));
        large_cap_c9 <= (CAP_WIDTH - 1)'(round_to_operand(64'(large_mant_c8), 33 - CAP_WIDTH,
                                                          CAP_WIDTH));
    end
end

// ---- stages c10 to c12: the product, its top 31 bits a Q1.31 value for the inverse square root
localparam integer FACTORS_WIDTH = MUL_WIDE + CAP_WIDTH - 2;  // small x large < 2^(W+C-2)
wire [FACTORS_WIDTH-1:0] s_sq_product;

pipelined_multiply #(
    .A_WIDTH(MUL_WIDE - 1), .B_WIDTH(CAP_WIDTH - 1), .A_SIGNED(0), .B_SIGNED(0),
    .SPLIT(MUL_SPLIT)
) cap_factors (
    .clk(clk), .ce(ce), .in_a(small_wide_c9), .in_b(large_cap_c9), .out_product(s_sq_product)
);
wire [31:0] s_sq_c12 = {1'b0, s_sq_product[FACTORS_WIDTH-1 -: 31]};

// the factor's normalisation and the rim wait beside stages c8 to c12
wire [6:0] shift_even_c12;
wire rim_c12;

delay_line #(.WIDTH(7 + 1), .DEPTH(ggx_cap_cycles() - (MULTIPLY_LATENCY + 4))) factor_delay (
    .clk(clk),
    .ce(ce),
    .in_data({shift_even_c7, rim_c7}),
    .out_data({shift_even_c12, rim_c12})
);

// ---- 1/sqrt(s^2 mantissa), at INV_SQRT_CYCLE ------------------------------------------------
wire [31:0] inv_mant;
wire [3:0] inv_exp;
wire [31:0] s_sq_is;
wire [6:0] shift_even_is;
wire rim_is;

fixed_inv_sqrt_newton #(
    .NR_ITERS(NR_ITERS),
    .MUL_WIDE(MUL_WIDE),
    .MUL_NARROW(MUL_NARROW),
    .MUL_SPLIT(MUL_SPLIT),
    .AUX_WIDTH(1 + 7 + 32)
) sine_height (
    .clk(clk),
    .ce(ce),
    .in_x(s_sq_c12),
    .in_aux({rim_c12, shift_even_c12, s_sq_c12}),
    .out_mant(inv_mant),
    .out_exp(inv_exp),
    .out_aux({rim_is, shift_even_is, s_sq_is})
);

// ---- stage s1: s^2 and the mantissa rounded to a wide and a CAP_WIDTH operand, the shift that
// undoes the factor's normalisation: s = s^2 / sqrt(s^2) ---------------------------------------
reg [MUL_WIDE-2:0] s_sq_wide_s1;
reg [CAP_WIDTH-2:0] mant_cap_s1;
reg [6:0] s_shift_s1;

always @(posedge clk) begin
    if (ce) begin
        s_sq_wide_s1 <= (MUL_WIDE - 1)'(round_to_operand(64'(s_sq_is), 32 - MUL_WIDE, MUL_WIDE));
        mant_cap_s1 <= (CAP_WIDTH - 1)'(round_to_operand(64'(inv_mant), 32 - CAP_WIDTH,
                                                         CAP_WIDTH));
        // s_sq 2^-(W-1) times mant 2^-(C-2) is 2^-(W+C-3); s in Q1.31 also takes back half the
        // factor's even shift and applies the inverse square root's exponent
        s_shift_s1 <= 7'(MUL_WIDE + CAP_WIDTH - 35) + {1'b0, shift_even_is[6:1]}
                      - {3'd0, inv_exp};
    end
end

// ---- stages s2 to s4: the product ------------------------------------------------------------
wire [FACTORS_WIDTH-1:0] s_product_s4;

pipelined_multiply #(
    .A_WIDTH(MUL_WIDE - 1), .B_WIDTH(CAP_WIDTH - 1), .A_SIGNED(0), .B_SIGNED(0),
    .SPLIT(MUL_SPLIT)
) radius (
    .clk(clk), .ce(ce), .in_a(s_sq_wide_s1), .in_b(mant_cap_s1), .out_product(s_product_s4)
);

// the shift waits beside the product, the rim beside stages s1 to s6
wire [6:0] s_shift_s4;
wire rim_s7;

delay_line #(.WIDTH(7), .DEPTH(MULTIPLY_LATENCY)) s_shift_delay (
    .clk(clk),
    .ce(ce),
    .in_data(s_shift_s1),
    .out_data(s_shift_s4)
);

delay_line #(.WIDTH(1), .DEPTH(ggx_radius_cycles() - 1)) rim_delay (
    .clk(clk),
    .ce(ce),
    .in_data(rim_is),
    .out_data(rim_s7)
);

// ---- stages s5 to s8: s rounded half up into Q1.31 (the bias, the shift by its multiple of 8,
// by the rest: in one cycle the 7-bit shift bound the block), saturated at 1 - 2^-31 (anything at
// or above 2^31) --------------------------------------------------------------------------------
reg [63:0] s_biased_s5;
reg [6:0] s_shift_s5;
reg [63:0] s_coarse_s6;
reg [2:0] s_shift_fine_s6;
reg [63:0] s_rounded_s7;
reg signed [31:0] s_s8;

always @(posedge clk) begin
    if (ce) begin
        s_biased_s5 <= 64'(s_product_s4) + 64'(half_up_bias({25'd0, s_shift_s4}));
        s_shift_s5 <= s_shift_s4;
        s_coarse_s6 <= shift_by_bytes(s_biased_s5, 1'b0, s_shift_s5[6:3]);
        s_shift_fine_s6 <= s_shift_s5[2:0];
        s_rounded_s7 <= shift_by_rest(s_coarse_s6, 1'b0, s_shift_fine_s6);
        s_s8 <= rim_s7 ? 32'sd0 : (|s_rounded_s7[63:31]) ? ONE : s_rounded_s7[31:0];
    end
end

// the view, h_z, alpha, u0 and the flags wait from WS_CYCLE (h_z from c3) to s (stage s8)
localparam integer CAP_CARRY = AUX_WIDTH + 1 + 32 + ALPHA_WIDTH + 32 + 32;
wire [63:0] h_z_s8;
wire signed [31:0] ws_x_s8, ws_y_s8;
wire [ALPHA_WIDTH-1:0] alpha_s8;
wire [31:0] u0_s8;
wire error_s8;
wire [AUX_WIDTH-1:0] aux_s8;

delay_line #(.WIDTH(CAP_CARRY), .DEPTH(S_CYCLE - WS_CYCLE)) cap_delay (
    .clk(clk),
    .ce(ce),
    .in_data({aux_ws, error_ws, u0_ws, alpha_ws, ws_y, ws_x}),
    .out_data({aux_s8, error_s8, u0_s8, alpha_s8, ws_y_s8, ws_x_s8})
);

delay_line #(.WIDTH(64), .DEPTH(S_CYCLE - (WS_CYCLE + HEIGHT_CYCLE))) h_z_delay (
    .clk(clk),
    .ce(ce),
    .in_data(h_z_c3),
    .out_data(h_z_s8)
);

// ---- cos and sin of 2 pi u0, at AZIMUTH_CYCLE -------------------------------------------------
wire signed [31:0] cos_phi, sin_phi;
wire signed [31:0] s_az;
wire [63:0] h_z_az;
wire signed [31:0] ws_x_az, ws_y_az;
wire [ALPHA_WIDTH-1:0] alpha_az;
wire error_az;
wire [AUX_WIDTH-1:0] aux_az;

sincos_lut #(
    .LUT_BITS(LUT_BITS),
    .INTERP(INTERP),
    .MUL_SPLIT(MUL_SPLIT),
    .AUX_WIDTH(AUX_WIDTH + 1 + ALPHA_WIDTH + 32 + 32 + 64 + 32)
) azimuth (
    .clk(clk),
    .ce(ce),
    .in_u(u0_s8),
    .in_aux({aux_s8, error_s8, alpha_s8, ws_y_s8, ws_x_s8, h_z_s8, s_s8}),
    .out_cos(cos_phi),
    .out_sin(sin_phi),
    .out_aux({aux_az, error_az, alpha_az, ws_y_az, ws_x_az, h_z_az, s_az})
);

// ---- stage h1: s rounded to a wide operand, cos and sin to narrow ones ---------------------
// (the cap radius s, not the unit circle, carries the wide precision: a narrowed cos errs in
// proportion to s, a narrowed s by its full LSB at the rim)
localparam integer TRIG_WIDTH = MUL_WIDE + MUL_NARROW - 1;  // |s cos| < 2^(W+N-2)
reg [MUL_WIDE-2:0] s_wide_h1;
reg signed [MUL_NARROW-1:0] cos_narrow_h1, sin_narrow_h1;

always @(posedge clk) begin
    if (ce) begin
        s_wide_h1 <= (MUL_WIDE - 1)'(round_to_operand(64'(s_az), 32 - MUL_WIDE, MUL_WIDE));
        cos_narrow_h1 <= MUL_NARROW'(round_to_operand(64'(cos_phi), 32 - MUL_NARROW, MUL_NARROW));
        sin_narrow_h1 <= MUL_NARROW'(round_to_operand(64'(sin_phi), 32 - MUL_NARROW, MUL_NARROW));
    end
end

// ---- stages h2 to h4: s cos and s sin at 2^-(W+N-2), one DSP each ------------------------------
wire signed [TRIG_WIDTH-1:0] s_cos_h4, s_sin_h4;

pipelined_multiply #(
    .A_WIDTH(MUL_WIDE - 1), .B_WIDTH(MUL_NARROW), .A_SIGNED(0), .B_SIGNED(1), .SPLIT(MUL_SPLIT)
) s_cos (
    .clk(clk), .ce(ce), .in_a(s_wide_h1), .in_b(cos_narrow_h1), .out_product(s_cos_h4)
);
pipelined_multiply #(
    .A_WIDTH(MUL_WIDE - 1), .B_WIDTH(MUL_NARROW), .A_SIGNED(0), .B_SIGNED(1), .SPLIT(MUL_SPLIT)
) s_sin (
    .clk(clk), .ce(ce), .in_a(s_wide_h1), .in_b(sin_narrow_h1), .out_product(s_sin_h4)
);

// ---- stage h5: the products rounded half up to 2^-30; stage h6: h_xy = s (cos, sin) + ws_xy ---
localparam integer TRIG_CYCLE = 1 + MULTIPLY_LATENCY;  // h4
wire signed [31:0] ws_x_h5, ws_y_h5;
reg signed [31:0] s_cos_h5, s_sin_h5;
reg signed [31:0] h_x_h6, h_y_h6;

always @(posedge clk) begin
    if (ce) begin
        // signed throughout, or >>> is logical
        s_cos_h5 <= 32'(round_half_up(64'(s_cos_h4), TRIG_WIDTH - 31));
        s_sin_h5 <= 32'(round_half_up(64'(s_sin_h4), TRIG_WIDTH - 31));
        h_x_h6 <= s_cos_h5 + (ws_x_h5 >>> 1);
        h_y_h6 <= s_sin_h5 + (ws_y_h5 >>> 1);
    end
end

// ---- stage h7: h_xy rounded to wide operands ------------------------------------------------
reg signed [MUL_WIDE-1:0] h_x_wide_h7, h_y_wide_h7;

always @(posedge clk) begin
    if (ce) begin
        h_x_wide_h7 <= MUL_WIDE'(round_to_operand(64'(h_x_h6), 32 - MUL_WIDE, MUL_WIDE));
        h_y_wide_h7 <= MUL_WIDE'(round_to_operand(64'(h_y_h6), 32 - MUL_WIDE, MUL_WIDE));
    end
end

// ---- stages h8 to h10: alpha h_x and alpha h_y at 2^-(W+N-3) 2^-shift, one DSP each ------------
localparam integer UNSTRETCH_WIDTH = MUL_WIDE + MUL_NARROW - 1;
localparam integer WIDE_H_CYCLE = TRIG_CYCLE + 3;  // h7
wire [MUL_NARROW-2:0] alpha_mant_h7;
wire signed [UNSTRETCH_WIDTH-1:0] alpha_h_x_h10, alpha_h_y_h10;

pipelined_multiply #(
    .A_WIDTH(MUL_NARROW - 1), .B_WIDTH(MUL_WIDE), .A_SIGNED(0), .B_SIGNED(1), .SPLIT(MUL_SPLIT)
) alpha_h_x (
    .clk(clk), .ce(ce), .in_a(alpha_mant_h7), .in_b(h_x_wide_h7), .out_product(alpha_h_x_h10)
);
pipelined_multiply #(
    .A_WIDTH(MUL_NARROW - 1), .B_WIDTH(MUL_WIDE), .A_SIGNED(0), .B_SIGNED(1), .SPLIT(MUL_SPLIT)
) alpha_h_y (
    .clk(clk), .ce(ce), .in_a(alpha_mant_h7), .in_b(h_y_wide_h7), .out_product(alpha_h_y_h10)
);

// ---- stages h11 to h13: unstretched, g = (alpha h_x, alpha h_y, h_z) at 2^-61: the products
// (below 2^(W+N-2)) shifted up by 64 - W - N - shift, rounded half up where the shift is
// negative (the bias, then the shift: by its multiple of 8, then by the rest, since a 64-bit
// shift by all 6 bits in one cycle bound the block, its amount fanning out to 64 mux trees) ----
localparam integer UNSTRETCH_UP = 64 - MUL_WIDE - MUL_NARROW + 1;  // one more, for the rounding
localparam integer PRODUCTS_H_CYCLE = WIDE_H_CYCLE + MULTIPLY_LATENCY;  // h10
// the shift, one more, added where it enters its delay line, as the stretch's
wire [5:0] unstretch_down_az = {1'b0, alpha_az[ALPHA_WIDTH-1 -: 5]} + 6'd1;
wire [5:0] unstretch_down_h10;
wire [63:0] h_z_h10;
reg signed [63:0] g_x_biased_h11, g_y_biased_h11;
reg [5:0] unstretch_down_h11;
reg [63:0] h_z_h11;
reg signed [63:0] g_x_coarse_h12, g_y_coarse_h12;
reg [2:0] unstretch_fine_h12;
reg signed [63:0] g_z_h12;
reg signed [63:0] g_x_h13, g_y_h13, g_z_h13;

always @(posedge clk) begin
    if (ce) begin
        g_x_biased_h11 <= (64'(alpha_h_x_h10) <<< UNSTRETCH_UP)
                         + half_up_bias({26'd0, unstretch_down_h10});
        g_y_biased_h11 <= (64'(alpha_h_y_h10) <<< UNSTRETCH_UP)
                         + half_up_bias({26'd0, unstretch_down_h10});
        unstretch_down_h11 <= unstretch_down_h10;
        h_z_h11 <= h_z_h10;
        g_x_coarse_h12 <= shift_by_bytes(g_x_biased_h11, 1'b0, {1'b0, unstretch_down_h11[5:3]});
        g_y_coarse_h12 <= shift_by_bytes(g_y_biased_h11, 1'b0, {1'b0, unstretch_down_h11[5:3]});
        unstretch_fine_h12 <= unstretch_down_h11[2:0];
        g_z_h12 <= {2'b00, h_z_h11[63:2]};
        g_x_h13 <= shift_by_rest(g_x_coarse_h12, 1'b0, unstretch_fine_h12);
        g_y_h13 <= shift_by_rest(g_y_coarse_h12, 1'b0, unstretch_fine_h12);
        g_z_h13 <= g_z_h12;
    end
end

// what waits from AZIMUTH_CYCLE: the view for h (stage h5), alpha's mantissa for the products
// (h7), its shift and h_z for g (h10), the flags beside g (h13)
wire error_h13;
wire [AUX_WIDTH-1:0] aux_h13;

delay_line #(.WIDTH(64), .DEPTH(TRIG_CYCLE + 1)) trig_delay (
    .clk(clk),
    .ce(ce),
    .in_data({ws_y_az, ws_x_az}),
    .out_data({ws_y_h5, ws_x_h5})
);

delay_line #(.WIDTH(MUL_NARROW - 1), .DEPTH(WIDE_H_CYCLE)) alpha_mantissa_delay (
    .clk(clk),
    .ce(ce),
    .in_data(alpha_az[MUL_NARROW-2:0]),
    .out_data(alpha_mant_h7)
);

delay_line #(.WIDTH(6 + 64), .DEPTH(PRODUCTS_H_CYCLE)) unstretch_delay (
    .clk(clk),
    .ce(ce),
    .in_data({unstretch_down_az, h_z_az}),
    .out_data({unstretch_down_h10, h_z_h10})
);

delay_line #(.WIDTH(AUX_WIDTH + 1), .DEPTH(ggx_half_vector_cycles())) flags_delay (
    .clk(clk),
    .ce(ce),
    .in_data({aux_az, error_az}),
    .out_data({aux_h13, error_h13})
);

// ---- m = normalize(g) ----------------------------------------------------------------------
wire signed [31:0] m_x, m_y, m_z;
wire error_m;
wire [AUX_WIDTH-1:0] aux_m;

fixed_norm3 #(
    .IN_WIDTH(64),
    .NR_ITERS(NR_ITERS),
    .MUL_WIDE(MUL_WIDE),
    .MUL_NARROW(MUL_NARROW),
    .MUL_SPLIT(MUL_SPLIT),
    .AUX_WIDTH(AUX_WIDTH + 1)
) half_vector (
    .clk(clk),
    .ce(ce),
    .in_x(g_x_h13),
    .in_y(g_y_h13),
    .in_z(g_z_h13),
    .in_aux({aux_h13, error_h13}),
    .out_x(m_x),
    .out_y(m_y),
    .out_z(m_z),
    .out_aux({aux_m, error_m})
);

// ---- the visible guard (VISIBLE_GUARD): a = m >> 7 and b = wi >> 14 exactly, so with the
// remainders r in [0, 2^7), t in [0, 2^14) m wi - a b 2^21 = 2^7 a t + 2^14 b r + r t
// > -(2^45 + 2^38) per component (|a| <= 2^24, |b| <= 2^17): sum a b >= 3 (2^24 + 2^17) proves
// wi . m > 0 (dut/model.py GUARD_BOUND); one 25 x 18 multiply (a DSP48E1) per component ------
localparam integer GUARD_CYCLES = ggx_visible_guard_cycles(VISIBLE_GUARD);
wire signed [31:0] m_x_out, m_y_out, m_z_out;  // m, error and aux as the output register takes
wire error_out, normal_out;                    // them; normal_out answers (0, 0, 1)
wire [AUX_WIDTH-1:0] aux_out;

generate
    if (VISIBLE_GUARD != 0) begin : visible_guard
        localparam signed [44:0] GUARD_BOUND = 45'sd50724864;  // 3 (2^24 + 2^17)
        // wi's floors wait for m, which leaves norm3 in the cycle before the unguarded output
        wire signed [17:0] wi_x_floor_m, wi_y_floor_m, wi_z_floor_m;
        delay_line #(.WIDTH(3 * 18), .DEPTH(LATENCY - GUARD_CYCLES - 1)) view_floors_delay (
            .clk(clk),
            .ce(ce),
            .in_data({in_wi_z[31:14], in_wi_y[31:14], in_wi_x[31:14]}),
            .out_data({wi_z_floor_m, wi_y_floor_m, wi_x_floor_m})
        );
        // whole signed wires at the ports: Yosys elaborates a slice of a signed wire at a port
        // only once the module is known, and re-deriving a -chparam top for it fails an assert
        wire signed [24:0] m_x_floor = m_x[31:7], m_y_floor = m_y[31:7], m_z_floor = m_z[31:7];
        wire signed [42:0] floors_x_g5, floors_y_g5, floors_z_g5;
        pipelined_multiply #(
            .A_WIDTH(25), .B_WIDTH(18), .A_SIGNED(1), .B_SIGNED(1), .SPLIT(MUL_SPLIT)
        ) floors_x (
            .clk(clk), .ce(ce), .in_a(m_x_floor), .in_b(wi_x_floor_m),
            .out_product(floors_x_g5)
        );
        pipelined_multiply #(
            .A_WIDTH(25), .B_WIDTH(18), .A_SIGNED(1), .B_SIGNED(1), .SPLIT(MUL_SPLIT)
        ) floors_y (
            .clk(clk), .ce(ce), .in_a(m_y_floor), .in_b(wi_y_floor_m),
            .out_product(floors_y_g5)
        );
        pipelined_multiply #(
            .A_WIDTH(25), .B_WIDTH(18), .A_SIGNED(1), .B_SIGNED(1), .SPLIT(MUL_SPLIT)
        ) floors_z (
            .clk(clk), .ce(ce), .in_a(m_z_floor), .in_b(wi_z_floor_m),
            .out_product(floors_z_g5)
        );
        reg signed [44:0] floors_dot_g6;
        reg visible_g7;
        always @(posedge clk) begin
            if (ce) begin
                floors_dot_g6 <= 45'(floors_x_g5) + 45'(floors_y_g5) + 45'(floors_z_g5);
                visible_g7 <= floors_dot_g6 >= GUARD_BOUND;
            end
        end
        delay_line #(.WIDTH(AUX_WIDTH + 1 + 96), .DEPTH(GUARD_CYCLES)) guarded_delay (
            .clk(clk),
            .ce(ce),
            .in_data({aux_m, error_m, m_z, m_y, m_x}),
            .out_data({aux_out, error_out, m_z_out, m_y_out, m_x_out})
        );
        assign normal_out = error_out || !visible_g7;
    end else begin : unguarded
        assign {aux_out, error_out, m_z_out, m_y_out, m_x_out} = {aux_m, error_m, m_z, m_y, m_x};
        assign normal_out = error_m;
    end
endgenerate

// ---- the output register, cycle LATENCY: a bad request answers (0, 0, 1) ----------------------
always @(posedge clk) begin
    if (ce) begin
        out_m_x <= normal_out ? 32'sd0 : m_x_out;
        out_m_y <= normal_out ? 32'sd0 : m_y_out;
        out_m_z <= normal_out ? ONE : m_z_out;
        out_error <= error_out;
        out_aux <= aux_out;
    end
end

// bits dropped by the floor shifts above, and those beyond each value's proven bound; LATENCY
// and AZIMUTH_CYCLE document cycles for parents and readers
wire unused = &{1'b0, one_plus_z[64], small_shifted[31:0], h_z_product_c3[64],
                s_sq_product[FACTORS_WIDTH-32:0], shift_even_is[0], h_z_h11[1:0], LATENCY[0],
                AZIMUTH_CYCLE[0]};

endmodule

`resetall
