// fixed_norm3: out = v / |v| in Q1.31 for a vector of signed IN_WIDTH-bit integers (any common
// scale: normalisation is scale-invariant). The three components are shifted together until the
// largest has its leading one at bit 30, so short vectors (down to one LSB) lose no precision;
// this is what keeps h = c + ws accurate where it cancels as u1 -> 1. Each component is then
// rounded half up to a MUL_WIDE and a LENGTH_WIDTH signed operand: the squares x_wide x_length
// and the scaling x_wide times the inverse square root's mantissa at LENGTH_WIDTH bits are one
// multiply each (one DSP at LENGTH_WIDTH = MUL_NARROW). The wide operand alone sets the
// direction (2^-(W-1) of the largest component); the length operand only the length (|out| - 1
// about 2^-(L-1)), a common factor that leaves the direction alone. Outputs are rounded half
// up and saturated to +-(1 - 2^-31). The most negative input is read as its negation plus
// one; v = 0 gives (0, 0, 1).
// Latency norm3_latency(NR_ITERS) = 8 + inv_sqrt_latency(NR_ITERS) cycles of ce.
`resetall
`timescale 1ns / 1ps
`default_nettype none

module fixed_norm3 #(
    parameter integer IN_WIDTH = 32,  // input component width, 32..64
    parameter integer NR_ITERS = 3,   // Newton-Raphson iterations of the inverse square root
    parameter integer MUL_WIDE = 25,  // signed width of a multiply's wide operand
    parameter integer MUL_NARROW = 18, // signed width of a multiply's narrow operand
    parameter integer LENGTH_WIDTH = MUL_NARROW, // signed width of the length-setting operand
    parameter integer AUX_WIDTH = 1   // sideband bits delayed with the data
) (
    input  wire                        clk,
    input  wire                        ce,
    input  wire signed [IN_WIDTH-1:0]  in_x,
    input  wire signed [IN_WIDTH-1:0]  in_y,
    input  wire signed [IN_WIDTH-1:0]  in_z,
    input  wire [AUX_WIDTH-1:0]        in_aux,
    output reg  signed [31:0]          out_x,
    output reg  signed [31:0]          out_y,
    output reg  signed [31:0]          out_z,
    output wire [AUX_WIDTH-1:0]        out_aux
);

`include "sampler_latency.vh"
`include "fixed_point.vh"
`include "sampler_constants.vh"

localparam integer LATENCY = norm3_latency(NR_ITERS);
localparam signed [IN_WIDTH-1:0] IN_LIMIT = {1'b0, {(IN_WIDTH - 1){1'b1}}};
localparam signed [31:0] ONE = `Q31_ONE;

// stage 1: saturate the most negative value, find the leading bit of the largest magnitude
function signed [IN_WIDTH-1:0] saturate(input signed [IN_WIDTH-1:0] value);
    saturate = (value < -IN_LIMIT) ? -IN_LIMIT : value;
endfunction

function [IN_WIDTH-1:0] magnitude(input signed [IN_WIDTH-1:0] value);
    magnitude = value[IN_WIDTH-1] ? -value : value;
endfunction

wire signed [IN_WIDTH-1:0] x_sat = saturate(in_x);
wire signed [IN_WIDTH-1:0] y_sat = saturate(in_y);
wire signed [IN_WIDTH-1:0] z_sat = saturate(in_z);
wire [IN_WIDTH-1:0] magnitude_bits = magnitude(x_sat) | magnitude(y_sat) | magnitude(z_sat);
wire [63:0] magnitude_bits_64 = 64'(magnitude_bits);

reg signed [IN_WIDTH-1:0] x_q1, y_q1, z_q1;
reg [6:0] bit_length_q1;

always @(posedge clk) begin
    if (ce) begin
        x_q1 <= x_sat;
        y_q1 <= y_sat;
        z_q1 <= z_sat;
        bit_length_q1 <= bit_length64(magnitude_bits_64);
    end
end

// stage 2: common shift bringing the leading bit to position 30 (left for short vectors,
// right, truncating, for wide inputs)
function signed [31:0] align(input signed [IN_WIDTH-1:0] value, input [6:0] bit_length);
    reg signed [63:0] wide;
    begin
        wide = 64'(value);
        if (bit_length <= 7'd31)
            wide = wide <<< (7'd31 - bit_length);
        else
            wide = wide >>> (bit_length - 7'd31);
        align = wide[31:0];
    end
endfunction

reg signed [31:0] x_q2, y_q2, z_q2;
reg zero_q2;

always @(posedge clk) begin
    if (ce) begin
        x_q2 <= align(x_q1, bit_length_q1);
        y_q2 <= align(y_q1, bit_length_q1);
        z_q2 <= align(z_q1, bit_length_q1);
        zero_q2 <= (bit_length_q1 == 7'd0);
    end
end

// stage 3: each component rounded half up to a wide (MUL_WIDE) and a length (LENGTH_WIDTH)
// signed operand; only 2^31 - 1 rounds up past the range and saturates. Rounding, not
// truncation: a truncated operand biases every product, and bias survives Monte Carlo.
localparam integer SQUARE_WIDTH = MUL_WIDE + LENGTH_WIDTH - 1;  // |x_wide x_length| <= 2^(W+L-2)
localparam integer SUM_WIDTH = MUL_WIDE + LENGTH_WIDTH;         // three squares < 2^(W+L)

reg signed [MUL_WIDE-1:0] x_wide_q3, y_wide_q3, z_wide_q3;
reg signed [LENGTH_WIDTH-1:0] x_length_q3, y_length_q3, z_length_q3;

always @(posedge clk) begin
    if (ce) begin
        x_wide_q3 <= MUL_WIDE'(round_to_operand(64'(x_q2), 32 - MUL_WIDE, MUL_WIDE));
        y_wide_q3 <= MUL_WIDE'(round_to_operand(64'(y_q2), 32 - MUL_WIDE, MUL_WIDE));
        z_wide_q3 <= MUL_WIDE'(round_to_operand(64'(z_q2), 32 - MUL_WIDE, MUL_WIDE));
        x_length_q3 <= LENGTH_WIDTH'(round_to_operand(64'(x_q2), 32 - LENGTH_WIDTH,
                                                      LENGTH_WIDTH));
        y_length_q3 <= LENGTH_WIDTH'(round_to_operand(64'(y_q2), 32 - LENGTH_WIDTH,
                                                      LENGTH_WIDTH));
        z_length_q3 <= LENGTH_WIDTH'(round_to_operand(64'(z_q2), 32 - LENGTH_WIDTH,
                                                      LENGTH_WIDTH));
    end
end

// stage 4: the squares, one DSP each: x_wide x_length = x^2 to the narrow operand's rounding,
// never negative (both roundings keep the sign or give 0)
reg [SQUARE_WIDTH-1:0] x_sq_q4, y_sq_q4, z_sq_q4;

always @(posedge clk) begin
    if (ce) begin
        x_sq_q4 <= SQUARE_WIDTH'(x_wide_q3 * x_length_q3);
        y_sq_q4 <= SQUARE_WIDTH'(y_wide_q3 * y_length_q3);
        z_sq_q4 <= SQUARE_WIDTH'(z_wide_q3 * z_length_q3);
    end
end

// stage 5: their sum, at least 2^(W+L-4) since the largest |x| >= 2^30
reg [SUM_WIDTH-1:0] sum_sq_q5;

always @(posedge clk) begin
    if (ce)
        sum_sq_q5 <= SUM_WIDTH'(x_sq_q4) + SUM_WIDTH'(y_sq_q4) + SUM_WIDTH'(z_sq_q4);
end

// 1/sqrt of the sum's top 31 bits (Q1.31, in [2^27, 3 2^29]), ready at INV_SQRT_CYCLE, then
// three stages past it, _pN at cycle INV_SQRT_CYCLE + N: the mantissa rounded to a narrow
// operand, the products, their rounding.
localparam integer INV_SQRT_CYCLE = 5 + inv_sqrt_latency(NR_ITERS);
wire [31:0] inv_mant;
wire [3:0] inv_exp;
wire inv_sqrt_aux_unused;

fixed_inv_sqrt_newton #(
    .NR_ITERS(NR_ITERS),
    .MUL_WIDE(MUL_WIDE),
    .MUL_NARROW(MUL_NARROW),
    .AUX_WIDTH(1)
) inv_sqrt (
    .clk(clk),
    .ce(ce),
    .in_x({1'b0, sum_sq_q5[SUM_WIDTH-1 -: 31]}),
    .in_aux(1'b0),
    .out_mant(inv_mant),
    .out_exp(inv_exp),
    .out_aux(inv_sqrt_aux_unused)
);

// the wide components wait for the rounded mantissa (stage p1), the zero flag for the products
// (stage p2), beside which it enters the output register; aux waits beside the whole block
localparam integer COMPONENTS_WIDTH = 3 * MUL_WIDE;
wire [COMPONENTS_WIDTH-1:0] components_p1;
wire zero_p2;

delay_line #(.WIDTH(COMPONENTS_WIDTH), .DEPTH(INV_SQRT_CYCLE + 1 - 3)) components_delay (
    .clk(clk),
    .ce(ce),
    .in_data({x_wide_q3, y_wide_q3, z_wide_q3}),
    .out_data(components_p1)
);

delay_line #(.WIDTH(1), .DEPTH(INV_SQRT_CYCLE + 2 - 2)) zero_delay (
    .clk(clk),
    .ce(ce),
    .in_data(zero_q2),
    .out_data(zero_p2)
);

delay_line #(.WIDTH(AUX_WIDTH), .DEPTH(LATENCY)) aux_delay (
    .clk(clk),
    .ce(ce),
    .in_data(in_aux),
    .out_data(out_aux)
);

// stage p1: the mantissa (Q2.30, in (1, 2]) rounded half up to an unsigned LENGTH_WIDTH - 1 bits
// at 2^-(L-2); 2 exactly saturates one LSB below
reg [LENGTH_WIDTH-2:0] mant_length_p1;
reg [3:0] exp_p1;

always @(posedge clk) begin
    if (ce) begin
        mant_length_p1 <= (LENGTH_WIDTH - 1)'(round_to_operand(64'(inv_mant),
                                                               32 - LENGTH_WIDTH, LENGTH_WIDTH));
        exp_p1 <= inv_exp;
    end
end

// stage p2: each wide component times the narrow mantissa, one DSP each
localparam integer PRODUCT_WIDTH = MUL_WIDE + LENGTH_WIDTH;
wire signed [MUL_WIDE-1:0] x_wide_p1 = components_p1[2 * MUL_WIDE +: MUL_WIDE];
wire signed [MUL_WIDE-1:0] y_wide_p1 = components_p1[MUL_WIDE +: MUL_WIDE];
wire signed [MUL_WIDE-1:0] z_wide_p1 = components_p1[0 +: MUL_WIDE];
wire signed [LENGTH_WIDTH-1:0] mant_signed_p1 = $signed({1'b0, mant_length_p1});
reg signed [PRODUCT_WIDTH-1:0] x_scaled_p2, y_scaled_p2, z_scaled_p2;
reg [3:0] exp_p2;

always @(posedge clk) begin
    if (ce) begin
        x_scaled_p2 <= x_wide_p1 * mant_signed_p1;
        y_scaled_p2 <= y_wide_p1 * mant_signed_p1;
        z_scaled_p2 <= z_wide_p1 * mant_signed_p1;
        exp_p2 <= exp_p1;
    end
end

// stage p3: out = x_wide 2^-(W-1) mant_length 2^-(L-2) 2^exp in Q1.31, rounded half up and
// saturated to +-(1 - 2^-31). The sum of squares is at least 2^27, so exp is 0 or 1 and the
// rounding shift W + L - 33 - exp one of two: a mux, a short add (round half up is
// (p >> (d - 1) + 1) >> 1) and bit tests for the saturation, not a barrel shift, a 64-bit add
// and two compares (that chain bound the block at 51 MHz)
localparam integer OUT_SHIFT = PRODUCT_WIDTH - 33;  // exp = 0; at least 4 since W + L >= 37
localparam integer HALVES_WIDTH = PRODUCT_WIDTH - OUT_SHIFT + 2;  // 35 bits, signed

function signed [31:0] scale(input signed [PRODUCT_WIDTH-1:0] product, input exp_is_one);
    reg signed [HALVES_WIDTH-1:0] halves, rounded;
    begin
        halves = exp_is_one ? HALVES_WIDTH'(product >>> (OUT_SHIFT - 2))
                            : HALVES_WIDTH'(product >>> (OUT_SHIFT - 1));
        rounded = (halves + 1) >>> 1;
        // rounded > ONE or < -ONE: the bits above 31 not all equal to the sign, or exactly -2^31
        if (!rounded[HALVES_WIDTH-1] && |rounded[HALVES_WIDTH-2:31])
            scale = ONE;
        else if (rounded[HALVES_WIDTH-1]
                 && (!(&rounded[HALVES_WIDTH-2:31]) || rounded[30:0] == 31'd0))
            scale = -ONE;
        else
            scale = rounded[31:0];
    end
endfunction

always @(posedge clk) begin
    if (ce) begin
        out_x <= zero_p2 ? 32'sd0 : scale(x_scaled_p2, exp_p2[0]);
        out_y <= zero_p2 ? 32'sd0 : scale(y_scaled_p2, exp_p2[0]);
        out_z <= zero_p2 ? ONE : scale(z_scaled_p2, exp_p2[0]);
    end
end

wire unused = &{1'b0, sum_sq_q5[SUM_WIDTH-32:0], inv_sqrt_aux_unused, exp_p2[3:1]};

endmodule

`resetall
