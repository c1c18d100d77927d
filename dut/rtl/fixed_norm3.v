// fixed_norm3: out = v / |v| in Q1.31 for a vector of signed IN_WIDTH-bit integers (any common
// scale: normalisation is scale-invariant). The three components are shifted together until the
// largest has its leading one at bit 30, so short vectors (down to one LSB) lose no precision;
// this is what keeps h = c + ws accurate where it cancels as u1 -> 1. Then the sum of squares
// (unsigned 64-bit, < 3 * 2^62) feeds fixed_inv_sqrt_newton and each component is scaled with
// round-half-up and saturated to +-(1 - 2^-31). The most negative input is read as its
// negation plus one; v = 0 gives (0, 0, 1).
// Latency norm3_latency(NR_ITERS) = 4 + inv_sqrt_latency(NR_ITERS) cycles of ce.
`resetall
`timescale 1ns / 1ps
`default_nettype none

module fixed_norm3 #(
    parameter integer IN_WIDTH = 32,  // input component width, 32..64
    parameter integer NR_ITERS = 3,   // Newton-Raphson iterations of the inverse square root
    parameter integer MUL_WIDE = 25,  // signed width of a multiply's wide operand
    parameter integer MUL_NARROW = 18, // signed width of a multiply's narrow operand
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
    output reg  [AUX_WIDTH-1:0]        out_aux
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
reg [AUX_WIDTH-1:0] aux_q1;

always @(posedge clk) begin
    if (ce) begin
        x_q1 <= x_sat;
        y_q1 <= y_sat;
        z_q1 <= z_sat;
        bit_length_q1 <= bit_length64(magnitude_bits_64);
        aux_q1 <= in_aux;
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
reg [AUX_WIDTH-1:0] aux_q2;

always @(posedge clk) begin
    if (ce) begin
        x_q2 <= align(x_q1, bit_length_q1);
        y_q2 <= align(y_q1, bit_length_q1);
        z_q2 <= align(z_q1, bit_length_q1);
        zero_q2 <= (bit_length_q1 == 7'd0);
        aux_q2 <= aux_q1;
    end
end

// stage 3: sum of squares, each below 2^62
wire [63:0] x_sq = 64'(x_q2 * x_q2);
wire [63:0] y_sq = 64'(y_q2 * y_q2);
wire [63:0] z_sq = 64'(z_q2 * z_q2);

reg [63:0] sum_sq_q3;
reg signed [31:0] x_q3, y_q3, z_q3;
reg zero_q3;
reg [AUX_WIDTH-1:0] aux_q3;

always @(posedge clk) begin
    if (ce) begin
        sum_sq_q3 <= x_sq + y_sq + z_sq;
        x_q3 <= x_q2;
        y_q3 <= y_q2;
        z_q3 <= z_q2;
        zero_q3 <= zero_q2;
        aux_q3 <= aux_q2;
    end
end

// 1/sqrt of the sum's top 31 bits (Q1.31 value sum_sq / 2^64), the vector riding alongside
localparam integer CARRY_WIDTH = 1 + 3 * 32 + AUX_WIDTH;
wire [31:0] inv_mant;
wire [3:0] inv_exp;
wire [CARRY_WIDTH-1:0] carry_out;

fixed_inv_sqrt_newton #(
    .NR_ITERS(NR_ITERS),
    .MUL_WIDE(MUL_WIDE),
    .MUL_NARROW(MUL_NARROW),
    .AUX_WIDTH(CARRY_WIDTH)
) inv_sqrt (
    .clk(clk),
    .ce(ce),
    .in_x({1'b0, sum_sq_q3[63:33]}),
    .in_aux({zero_q3, x_q3, y_q3, z_q3, aux_q3}),
    .out_mant(inv_mant),
    .out_exp(inv_exp),
    .out_aux(carry_out)
);

wire zero_is = carry_out[CARRY_WIDTH-1];
wire signed [31:0] x_is = carry_out[AUX_WIDTH + 64 +: 32];
wire signed [31:0] y_is = carry_out[AUX_WIDTH + 32 +: 32];
wire signed [31:0] z_is = carry_out[AUX_WIDTH +: 32];
wire [AUX_WIDTH-1:0] aux_is = carry_out[AUX_WIDTH-1:0];

// stage 4: out = n * mant * 2^(exp - 31), rounded half up, saturated
wire [5:0] out_shift = 6'd31 - {2'd0, inv_exp};

// |value| < 2^31 and inv_mant <= 2^31, so the product and its rounding fit 64 signed bits
function signed [31:0] scale(input signed [31:0] value);
    reg signed [63:0] product;
    begin
        product = 64'(value * $signed({1'b0, inv_mant})) + (64'sd1 <<< (out_shift - 6'd1));
        product = product >>> out_shift;
        if (product > 64'(ONE))
            scale = ONE;
        else if (product < -64'(ONE))
            scale = -ONE;
        else
            scale = product[31:0];
    end
endfunction

always @(posedge clk) begin
    if (ce) begin
        out_x <= zero_is ? 32'sd0 : scale(x_is);
        out_y <= zero_is ? 32'sd0 : scale(y_is);
        out_z <= zero_is ? ONE : scale(z_is);
        out_aux <= aux_is;
    end
end

wire unused = &{1'b0, sum_sq_q3[32:0], LATENCY[0]};

endmodule

`resetall
