// ggx_vndf: GGX visible normal by spherical caps (Dupuy and Benyoub, HPG 2023), datapath with
// clock enable. In: u0, u1 unsigned Q0.32 (u0 azimuth, u1 cap height), alpha and wi Q1.31.
// Out: unit half-vector m in Q1.31 and an error flag. Operands are rounded half up to
// MUL_WIDE x MUL_NARROW signed bits (one DSP) where an error only scales what it multiplies
// (cos, sin, alpha as a normalised mantissa, the half-vector's length), to MUL_WIDE x CAP_WIDTH
// where h = c + ws cancels as u1 -> 1 and a length must hold closely (the view's normalisation,
// the cap radius s), exact for the cap height and |wi|^2 of the error predicate. Each multiply
// stands alone in its stage. The steps, scales 2^-k:
//   ws = norm3(alpha wi_x, alpha wi_y, wi_z)                v rounded into Q1.31
//   1 - z = u1 (1 + ws_z), h_z = (1 - u1)(1 + ws_z)       exact at 2^-63: h_z = z + ws_z
//                                                          never cancels as u1 -> 1
//   s = sqrt((1 - z)(1 + z)), 1 + z = 2 - (1 - z)           the smaller factor is exact and
//                                                          normalised by an even shift
//   h = (s cos 2 pi u0 + ws_x, s sin 2 pi u0 + ws_y, h_z)   2^-30 (|h| < 2); s at MUL_WIDE,
//                                                          cos and sin at MUL_NARROW bits
//   m = norm3(alpha h_x, alpha h_y, h_z)                    2^-61, 64-bit components
// Error (m = (0, 0, 1)): alpha <= 0, |wi| < 0.5, or (alpha wi_x, alpha wi_y) rounded to zero
// with wi_z = 0. wi_z <= 0 is valid input. dut/model.py ggx_vndf() is the bit-exact reference.
// Latency ggx_vndf_latency(NR_ITERS, INTERP) cycles of ce; in_aux rides alongside.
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
`include "sampler_constants.vh"
`include "fixed_point.vh"
`include "sampler_faults.vh"

localparam integer LATENCY = ggx_vndf_latency(NR_ITERS, INTERP);
localparam signed [31:0] ONE = `Q31_ONE;

// Stage names give the cycle: _qN is cycle N; each block the datapath waits on ends a section,
// and the stages after it count from there: _cN (the cap) is cycle WS_CYCLE + N, _sN (s) is
// INV_SQRT_CYCLE + N, _hN (the half-vector) is AZIMUTH_CYCLE + N; the output register is cycle
// LATENCY. Values out of a block carry its section's suffix (_ws, _is, _az).
localparam integer WS_CYCLE = 4 + norm3_latency(NR_ITERS);
localparam integer INV_SQRT_CYCLE = WS_CYCLE + 4 + inv_sqrt_latency(NR_ITERS);
localparam integer S_CYCLE = INV_SQRT_CYCLE + 3;
localparam integer AZIMUTH_CYCLE = S_CYCLE + sincos_latency(INTERP);

// ---- stage 1: alpha normalised (alpha = mant 2^-shift, mant in [1/2, 1)), the view rounded
// to wide operands, the squares of |wi| for the error predicate ------------------------------
// (alpha's relative precision is what the stretch needs; a fixed-point alpha of 1e-3 would keep
// ten bits fewer)
localparam integer ALPHA_WIDTH = 5 + MUL_NARROW - 1;  // {shift, mant}
wire [31:0] alpha_positive = (in_alpha > 32'sd0) ? in_alpha : 32'd1;
wire [4:0] alpha_shift = 5'(7'd31 - bit_length64({32'd0, alpha_positive}));

reg [31:0] alpha_norm_q1;
reg alpha_invalid_q1;
reg signed [MUL_WIDE-1:0] wi_x_wide_q1, wi_y_wide_q1;
reg [63:0] wi_x_sq_q1, wi_y_sq_q1, wi_z_sq_q1;

always @(posedge clk) begin
    if (ce) begin
        alpha_norm_q1 <= alpha_positive << alpha_shift;
        alpha_invalid_q1 <= (in_alpha <= 32'sd0);
        wi_x_wide_q1 <= MUL_WIDE'(round_to_operand(64'(in_wi_x), 32 - MUL_WIDE, MUL_WIDE));
        wi_y_wide_q1 <= MUL_WIDE'(round_to_operand(64'(in_wi_y), 32 - MUL_WIDE, MUL_WIDE));
        wi_x_sq_q1 <= 64'(in_wi_x * in_wi_x);
        wi_y_sq_q1 <= 64'(in_wi_y * in_wi_y);
        wi_z_sq_q1 <= 64'(in_wi_z * in_wi_z);
    end
end

// ---- stage 2: alpha's mantissa rounded to a narrow operand; alpha <= 0 or |wi|^2 < 1/4 --------
reg [MUL_NARROW-2:0] alpha_mant_q2;
reg invalid_q2;

always @(posedge clk) begin
    if (ce) begin
        alpha_mant_q2 <= (MUL_NARROW - 1)'(round_to_operand(64'(alpha_norm_q1), 32 - MUL_NARROW,
                                                            MUL_NARROW));
        // below 2^60 at Q2.62; each square < 2^62 so the sum fits 64 bits
        invalid_q2 <= alpha_invalid_q1
                      || (wi_x_sq_q1 + wi_y_sq_q1 + wi_z_sq_q1 < 64'h1000_0000_0000_0000);
    end
end

// ---- stage 3: alpha wi_x and alpha wi_y at 2^-(W+N-2) 2^-shift, one DSP each ------------------
localparam integer STRETCH_WIDTH = MUL_WIDE + MUL_NARROW - 1;
wire signed [MUL_WIDE-1:0] wi_x_wide_q2, wi_y_wide_q2;
wire signed [MUL_NARROW-1:0] alpha_signed_q2 = $signed({1'b0, alpha_mant_q2});
reg signed [STRETCH_WIDTH-1:0] alpha_wi_x_q3, alpha_wi_y_q3;

always @(posedge clk) begin
    if (ce) begin
        alpha_wi_x_q3 <= alpha_signed_q2 * wi_x_wide_q2;
        alpha_wi_y_q3 <= alpha_signed_q2 * wi_y_wide_q2;
    end
end

// ---- stage 4: the stretched view v in Q1.31, rounded half up; a bad request continues as the
// normal view so the datapath stays defined ---------------------------------------------------
wire [4:0] alpha_shift_q3;
wire [MUL_NARROW-2:0] alpha_mant_q3;
wire signed [31:0] wi_z_q3;
wire invalid_q3;
wire [6:0] stretch_shift = 7'(MUL_WIDE + MUL_NARROW - 33) + {2'd0, alpha_shift_q3};
wire signed [31:0] v_x = 32'(round_half_up(64'(alpha_wi_x_q3), {25'd0, stretch_shift}));
wire signed [31:0] v_y = 32'(round_half_up(64'(alpha_wi_y_q3), {25'd0, stretch_shift}));
wire request_error = invalid_q3 || (v_x == 32'sd0 && v_y == 32'sd0 && wi_z_q3 == 32'sd0);

reg signed [31:0] v_x_q4, v_y_q4, v_z_q4;
reg error_q4;

always @(posedge clk) begin
    if (ce) begin
        v_x_q4 <= request_error ? 32'sd0 : v_x;
        v_y_q4 <= request_error ? 32'sd0 : v_y;
        v_z_q4 <= request_error ? ONE : wi_z_q3;
        error_q4 <= request_error;
    end
end

// what waits beside stages 1-4: the rounded view for alpha's mantissa, the mantissa and the
// flag for the products, alpha's shift and wi_z for the stretch, alpha for the norm3's aux,
// u0, u1 and aux for the cap
wire [ALPHA_WIDTH-1:0] alpha_q4;
wire [31:0] u0_q4, u1_q4;
wire [AUX_WIDTH-1:0] aux_q4;

delay_line #(.WIDTH(2 * MUL_WIDE), .DEPTH(1)) view_operand_delay (
    .clk(clk),
    .ce(ce),
    .in_data({wi_y_wide_q1, wi_x_wide_q1}),
    .out_data({wi_y_wide_q2, wi_x_wide_q2})
);

delay_line #(.WIDTH(1 + MUL_NARROW - 1), .DEPTH(1)) mantissa_delay (
    .clk(clk),
    .ce(ce),
    .in_data({invalid_q2, alpha_mant_q2}),
    .out_data({invalid_q3, alpha_mant_q3})
);

delay_line #(.WIDTH(5 + 32), .DEPTH(3)) stretch_delay (
    .clk(clk),
    .ce(ce),
    .in_data({alpha_shift, in_wi_z}),
    .out_data({alpha_shift_q3, wi_z_q3})
);

delay_line #(.WIDTH(ALPHA_WIDTH), .DEPTH(1)) alpha_delay (
    .clk(clk),
    .ce(ce),
    .in_data({alpha_shift_q3, alpha_mant_q3}),
    .out_data(alpha_q4)
);

delay_line #(.WIDTH(AUX_WIDTH + 64), .DEPTH(4)) request_delay (
    .clk(clk),
    .ce(ce),
    .in_data({in_aux, in_u1, in_u0}),
    .out_data({aux_q4, u1_q4, u0_q4})
);

// ---- ws = normalize(v), at WS_CYCLE --------------------------------------------------------
wire signed [31:0] ws_x, ws_y, ws_z;
wire [31:0] u0_ws, u1_ws;
wire [ALPHA_WIDTH-1:0] alpha_ws;
wire error_ws;
wire [AUX_WIDTH-1:0] aux_ws;

fixed_norm3 #(
    .IN_WIDTH(32),
    .NR_ITERS(NR_ITERS),
    .MUL_WIDE(MUL_WIDE),
    .MUL_NARROW(MUL_NARROW),
    .LENGTH_WIDTH(CAP_WIDTH),  // h = c + ws cancels as u1 -> 1, where |ws| = 1 must hold
    .AUX_WIDTH(AUX_WIDTH + 1 + ALPHA_WIDTH + 64)
) stretched_view (
    .clk(clk),
    .ce(ce),
    .in_x(v_x_q4),
    .in_y(v_y_q4),
    .in_z(v_z_q4),
    .in_aux({aux_q4, error_q4, alpha_q4, u1_q4, u0_q4}),
    .out_x(ws_x),
    .out_y(ws_y),
    .out_z(ws_z),
    .out_aux({aux_ws, error_ws, alpha_ws, u1_ws, u0_ws})
);

// ---- stage c1: the cap height, as 1 - z and h_z at 2^-63 ----------------------------------
wire [31:0] one_plus_ws_z = 32'h8000_0000 + ws_z;  // in [1, 2^32): 1 + ws_z at 2^-31
// the fault is the paper's u > 0.51 failure: u1 (Q0.32) sign-extended as if it were Q1.31
wire [32:0] one_minus_u1 = 33'h1_0000_0000 - {`FAULT(`FAULT_U_READ_AS_SIGNED) && u1_ws[31], u1_ws};

reg [63:0] one_minus_z_c1, h_z_c1;

always @(posedge clk) begin
    if (ce) begin
        one_minus_z_c1 <= u1_ws * one_plus_ws_z;
        h_z_c1 <= 64'(one_minus_u1 * {1'b0, one_plus_ws_z});
    end
end

// ---- stage c2: s^2 = small * large with small = min(1 - z, 1 + z) ---------------------------
wire [64:0] one_plus_z = 65'h1_0000_0000_0000_0000 - {1'b0, one_minus_z_c1};
wire small_is_one_minus_z = ({1'b0, one_minus_z_c1} <= one_plus_z);
wire [63:0] small_factor = small_is_one_minus_z ? one_minus_z_c1 : one_plus_z[63:0];
wire [64:0] large_factor = small_is_one_minus_z ? one_plus_z : {1'b0, one_minus_z_c1};
wire [6:0] small_bits = bit_length64(small_factor);
wire [6:0] shift_even = (7'd64 - small_bits) & 7'b111_1110;
wire [63:0] small_shifted = small_factor << shift_even;

reg [31:0] small_mant_c2, large_mant_c2;
reg [6:0] shift_even_c2;
reg rim_c2;

always @(posedge clk) begin
    if (ce) begin
        small_mant_c2 <= small_shifted[63:32];
        large_mant_c2 <= large_factor[63:32];  // large_factor < 2^64 unless small_factor = 0 (the rim, s = 0)
        shift_even_c2 <= shift_even;
        rim_c2 <= (small_factor == 64'd0);
    end
end

// ---- stage c3: the factors rounded to a wide and a CAP_WIDTH unsigned operand ------------------
// (both mantissas have their leading one at bit 31 or 30, so each keeps its relative precision;
// where h = c + ws cancels s must match |ws_xy| closely)
reg [MUL_WIDE-2:0] small_wide_c3;
reg [CAP_WIDTH-2:0] large_cap_c3;

always @(posedge clk) begin
    if (ce) begin
        small_wide_c3 <= (MUL_WIDE - 1)'(round_to_operand(64'(small_mant_c2), 33 - MUL_WIDE,
                                                          MUL_WIDE));
        large_cap_c3 <= (CAP_WIDTH - 1)'(round_to_operand(64'(large_mant_c2), 33 - CAP_WIDTH,
                                                          CAP_WIDTH));
    end
end

// ---- stage c4: the product's top 31 bits as a Q1.31 value for the inverse square root --------
localparam integer FACTORS_WIDTH = MUL_WIDE + CAP_WIDTH - 2;  // small x large < 2^(W+C-2)
wire [FACTORS_WIDTH-1:0] s_sq_product = small_wide_c3 * large_cap_c3;

reg [31:0] s_sq_c4;

always @(posedge clk) begin
    if (ce)
        s_sq_c4 <= {1'b0, s_sq_product[FACTORS_WIDTH-1 -: 31]};
end

// the factor's normalisation and the rim wait beside stages c3 and c4
wire [6:0] shift_even_c4;
wire rim_c4;

delay_line #(.WIDTH(7 + 1), .DEPTH(2)) factor_delay (
    .clk(clk),
    .ce(ce),
    .in_data({shift_even_c2, rim_c2}),
    .out_data({shift_even_c4, rim_c4})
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
    .AUX_WIDTH(1 + 7 + 32)
) sine_height (
    .clk(clk),
    .ce(ce),
    .in_x(s_sq_c4),
    .in_aux({rim_c4, shift_even_c4, s_sq_c4}),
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

// ---- stage s2: the product ------------------------------------------------------------------
reg [FACTORS_WIDTH-1:0] s_product_s2;

always @(posedge clk) begin
    if (ce)
        s_product_s2 <= s_sq_wide_s1 * mant_cap_s1;
end

// the shift waits beside the product, the rim beside stages s1 and s2
wire [6:0] s_shift_s2;
wire rim_s2;

delay_line #(.WIDTH(7), .DEPTH(1)) s_shift_delay (
    .clk(clk),
    .ce(ce),
    .in_data(s_shift_s1),
    .out_data(s_shift_s2)
);

delay_line #(.WIDTH(1), .DEPTH(2)) rim_delay (
    .clk(clk),
    .ce(ce),
    .in_data(rim_is),
    .out_data(rim_s2)
);

// ---- stage s3: s rounded half up into Q1.31, saturated at 1 - 2^-31 --------------------------
wire [63:0] s_rounded = 64'(round_half_up(64'(s_product_s2), {25'd0, s_shift_s2}));
reg signed [31:0] s_s3;

always @(posedge clk) begin
    if (ce)
        s_s3 <= rim_s2 ? 32'sd0 : (s_rounded > 64'(ONE)) ? ONE : s_rounded[31:0];
end

// the view, h_z, alpha, u0 and the flags wait from WS_CYCLE (h_z from c1) to s (stage s3)
localparam integer CAP_CARRY = AUX_WIDTH + 1 + 32 + ALPHA_WIDTH + 32 + 32;
wire [63:0] h_z_s3;
wire signed [31:0] ws_x_s3, ws_y_s3;
wire [ALPHA_WIDTH-1:0] alpha_s3;
wire [31:0] u0_s3;
wire error_s3;
wire [AUX_WIDTH-1:0] aux_s3;

delay_line #(.WIDTH(CAP_CARRY), .DEPTH(S_CYCLE - WS_CYCLE)) cap_delay (
    .clk(clk),
    .ce(ce),
    .in_data({aux_ws, error_ws, u0_ws, alpha_ws, ws_y, ws_x}),
    .out_data({aux_s3, error_s3, u0_s3, alpha_s3, ws_y_s3, ws_x_s3})
);

delay_line #(.WIDTH(64), .DEPTH(S_CYCLE - (WS_CYCLE + 1))) h_z_delay (
    .clk(clk),
    .ce(ce),
    .in_data(h_z_c1),
    .out_data(h_z_s3)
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
    .AUX_WIDTH(AUX_WIDTH + 1 + ALPHA_WIDTH + 32 + 32 + 64 + 32)
) azimuth (
    .clk(clk),
    .ce(ce),
    .in_u(u0_s3),
    .in_aux({aux_s3, error_s3, alpha_s3, ws_y_s3, ws_x_s3, h_z_s3, s_s3}),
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

// ---- stage h2: s cos and s sin at 2^-(W+N-2), one DSP each -----------------------------------
reg signed [TRIG_WIDTH-1:0] s_cos_h2, s_sin_h2;

always @(posedge clk) begin
    if (ce) begin
        s_cos_h2 <= $signed({1'b0, s_wide_h1}) * cos_narrow_h1;
        s_sin_h2 <= $signed({1'b0, s_wide_h1}) * sin_narrow_h1;
    end
end

// ---- stage h3: h_xy = s (cos, sin) + ws_xy at 2^-30, the products rounded half up -----------
wire signed [31:0] ws_x_h2, ws_y_h2;
reg signed [31:0] h_x_h3, h_y_h3;

always @(posedge clk) begin
    if (ce) begin
        // signed throughout, or >>> is logical
        h_x_h3 <= 32'(round_half_up(64'(s_cos_h2), TRIG_WIDTH - 31)) + (ws_x_h2 >>> 1);
        h_y_h3 <= 32'(round_half_up(64'(s_sin_h2), TRIG_WIDTH - 31)) + (ws_y_h2 >>> 1);
    end
end

// ---- stage h4: h_xy rounded to wide operands ------------------------------------------------
reg signed [MUL_WIDE-1:0] h_x_wide_h4, h_y_wide_h4;

always @(posedge clk) begin
    if (ce) begin
        h_x_wide_h4 <= MUL_WIDE'(round_to_operand(64'(h_x_h3), 32 - MUL_WIDE, MUL_WIDE));
        h_y_wide_h4 <= MUL_WIDE'(round_to_operand(64'(h_y_h3), 32 - MUL_WIDE, MUL_WIDE));
    end
end

// ---- stage h5: alpha h_x and alpha h_y at 2^-(W+N-3) 2^-shift, one DSP each -------------------
localparam integer UNSTRETCH_WIDTH = MUL_WIDE + MUL_NARROW - 1;
wire [MUL_NARROW-2:0] alpha_mant_h4;
reg signed [UNSTRETCH_WIDTH-1:0] alpha_h_x_h5, alpha_h_y_h5;

always @(posedge clk) begin
    if (ce) begin
        alpha_h_x_h5 <= $signed({1'b0, alpha_mant_h4}) * h_x_wide_h4;
        alpha_h_y_h5 <= $signed({1'b0, alpha_mant_h4}) * h_y_wide_h4;
    end
end

// ---- stage h6: unstretched, g = (alpha h_x, alpha h_y, h_z) at 2^-61: the products (below
// 2^(W+N-2)) shifted up by 64 - W - N - shift, rounded half up where the shift is negative ----
localparam integer UNSTRETCH_UP = 64 - MUL_WIDE - MUL_NARROW + 1;  // one more, for the rounding
wire [4:0] alpha_shift_h5;
wire [63:0] h_z_h5;
wire [5:0] unstretch_down = {1'b0, alpha_shift_h5} + 6'd1;
reg signed [63:0] g_x_h6, g_y_h6, g_z_h6;

always @(posedge clk) begin
    if (ce) begin
        g_x_h6 <= round_half_up(64'(alpha_h_x_h5) <<< UNSTRETCH_UP, {26'd0, unstretch_down});
        g_y_h6 <= round_half_up(64'(alpha_h_y_h5) <<< UNSTRETCH_UP, {26'd0, unstretch_down});
        g_z_h6 <= {2'b00, h_z_h5[63:2]};
    end
end

// what waits from AZIMUTH_CYCLE: the view for h (stage h3), alpha's mantissa for the products
// (h5), its shift and h_z for g (h6), the flags beside g
wire error_h6;
wire [AUX_WIDTH-1:0] aux_h6;

delay_line #(.WIDTH(64), .DEPTH(2)) trig_delay (
    .clk(clk),
    .ce(ce),
    .in_data({ws_y_az, ws_x_az}),
    .out_data({ws_y_h2, ws_x_h2})
);

delay_line #(.WIDTH(MUL_NARROW - 1), .DEPTH(4)) alpha_mantissa_delay (
    .clk(clk),
    .ce(ce),
    .in_data(alpha_az[MUL_NARROW-2:0]),
    .out_data(alpha_mant_h4)
);

delay_line #(.WIDTH(5 + 64), .DEPTH(5)) unstretch_delay (
    .clk(clk),
    .ce(ce),
    .in_data({alpha_az[ALPHA_WIDTH-1 -: 5], h_z_az}),
    .out_data({alpha_shift_h5, h_z_h5})
);

delay_line #(.WIDTH(AUX_WIDTH + 1), .DEPTH(6)) flags_delay (
    .clk(clk),
    .ce(ce),
    .in_data({aux_az, error_az}),
    .out_data({aux_h6, error_h6})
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
    .AUX_WIDTH(AUX_WIDTH + 1)
) half_vector (
    .clk(clk),
    .ce(ce),
    .in_x(g_x_h6),
    .in_y(g_y_h6),
    .in_z(g_z_h6),
    .in_aux({aux_h6, error_h6}),
    .out_x(m_x),
    .out_y(m_y),
    .out_z(m_z),
    .out_aux({aux_m, error_m})
);

// ---- the output register, cycle LATENCY: a bad request answers (0, 0, 1) ----------------------
always @(posedge clk) begin
    if (ce) begin
        out_m_x <= error_m ? 32'sd0 : m_x;
        out_m_y <= error_m ? 32'sd0 : m_y;
        out_m_z <= error_m ? ONE : m_z;
        out_error <= error_m;
        out_aux <= aux_m;
    end
end

// bits dropped by the floor shifts above, and those beyond each value's proven bound; LATENCY
// and AZIMUTH_CYCLE document cycles for parents and readers
wire unused = &{1'b0, large_factor[64], large_factor[31:0], small_shifted[31:0],
                s_sq_product[FACTORS_WIDTH-32:0], shift_even_is[0], s_rounded[63:32],
                h_z_h5[1:0], LATENCY[0], AZIMUTH_CYCLE[0]};

endmodule

`resetall
