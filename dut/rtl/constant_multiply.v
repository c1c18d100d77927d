// constant_multiply: out_product = in_x * CONSTANT mod 2^32 in fabric adders, no DSP. The
// constant is written in canonical signed digits (no two adjacent digits nonzero, so at most 16
// in 32 bits; 9 to 14 for the hash constants), each digit adds or subtracts in_x shifted to its
// place. Stage 1 sums the digits in pairs (one 32-bit adder), stage 2 the pairs in two halves of
// four (a balanced tree, two adders deep), stage 3 the halves. Bit-exact: the hashes stay what
// the model says, and the DSPs are left to the data multiplies (the hashes' 18 constant
// multiplies would take 54 DSP48E1 even as 16 x 16 partial products). In and out: u32.
// Latency CONSTANT_MULTIPLY_LATENCY = 3 cycles of ce; in_aux rides alongside.
`resetall
`timescale 1ns / 1ps
`default_nettype none

module constant_multiply #(
    parameter [31:0] CONSTANT = 32'd1,  // the multiplier, read mod 2^32
    parameter integer AUX_WIDTH = 1     // sideband bits delayed with the data
) (
    input  wire                 clk,
    input  wire                 ce,
    input  wire [31:0]          in_x,
    input  wire [AUX_WIDTH-1:0] in_aux,
    output reg  [31:0]          out_product,
    output wire [AUX_WIDTH-1:0] out_aux
);

`include "sampler_latency.vh"

localparam integer LATENCY = CONSTANT_MULTIPLY_LATENCY;
localparam integer PAIRS = 8;  // 16 digits at most

// {minus, plus}: bit k of plus (minus) set where the digit of 2^k is +1 (-1). A digit at 2^32
// vanishes mod 2^32.
function [63:0] signed_digits(input [31:0] value);
    reg [32:0] rest;
    reg [31:0] plus, minus;
    integer k;
    begin
        rest = {1'b0, value};
        plus = 32'd0;
        minus = 32'd0;
        for (k = 0; k < 32; k = k + 1) begin
            if (rest[0]) begin
                if (rest[1]) begin  // ...11: -1 here, carry up
                    minus[k] = 1'b1;
                    rest = rest + 33'd1;
                end else begin
                    plus[k] = 1'b1;
                    rest = rest - 33'd1;
                end
            end
            rest = rest >> 1;
        end
        signed_digits = {minus, plus};
    end
endfunction

localparam [63:0] DIGITS = signed_digits(CONSTANT);
localparam [31:0] PLUS = DIGITS[31:0];
localparam [31:0] MINUS = DIGITS[63:32];

// The sums are balanced trees whose every node adds or subtracts its two children: their signs
// are known at elaboration (a digit's, or a node's below), so each node is one adder and four
// terms are two adders deep, not three in a chain (rule 2 of docs/design.md).
localparam [1:0] EMPTY = 2'd0, POSITIVE = 2'd1, NEGATIVE = 2'd2;

function [1:0] node_sign(input [1:0] a, input [1:0] b);
    node_sign = (a == EMPTY) ? b : (b == EMPTY) ? a
              : (a == NEGATIVE && b == NEGATIVE) ? NEGATIVE : POSITIVE;
endfunction

// a node's magnitude from its children's: the sum taken with node_sign's sign
function [31:0] node_value(input [31:0] a, input [1:0] a_sign, input [31:0] b,
                           input [1:0] b_sign);
    if (a_sign == EMPTY)
        node_value = b;
    else if (b_sign == EMPTY)
        node_value = a;
    else if (a_sign == b_sign)
        node_value = a + b;
    else if (a_sign == POSITIVE)
        node_value = a - b;
    else
        node_value = b - a;
endfunction

// digit n, counted from the least significant nonzero one: its sign and its place (the power of
// two it weighs)
function [1:0] digit_sign(input integer n);
    integer k, digit;
    begin
        digit_sign = EMPTY;
        digit = 0;
        for (k = 0; k < 32; k = k + 1) begin
            if (PLUS[k] || MINUS[k]) begin
                if (digit == n)
                    digit_sign = PLUS[k] ? POSITIVE : NEGATIVE;
                digit = digit + 1;
            end
        end
    end
endfunction

function integer digit_place(input integer n);
    integer k, digit;
    begin
        digit_place = 0;
        digit = 0;
        for (k = 0; k < 32; k = k + 1) begin
            if (PLUS[k] || MINUS[k]) begin
                if (digit == n)
                    digit_place = k;
                digit = digit + 1;
            end
        end
    end
endfunction

// pair p, digits 2 p and 2 p + 1: its sign
function [1:0] pair_sign(input integer p);
    pair_sign = node_sign(digit_sign(2 * p), digit_sign(2 * p + 1));
endfunction

// half h, pairs 4 h .. 4 h + 3: its sign
function [1:0] half_sign(input integer h);
    half_sign = node_sign(node_sign(pair_sign(4 * h), pair_sign(4 * h + 1)),
                          node_sign(pair_sign(4 * h + 2), pair_sign(4 * h + 3)));
endfunction

// stage 1: each pair's magnitude, one adder behind in_x: in_x fans out to every digit, so its
// route is long and leaves room for one adder, not two (groups of four would chain them)
// The digits' signs and places are localparams, so their loops run once, at elaboration: called
// in an always block, Icarus ran them at every clock, and the top simulated 19x slower there.
reg [31:0] pair_q1 [0:PAIRS-1];

genvar p;
generate
    for (p = 0; p < PAIRS; p = p + 1) begin : pairs
        localparam [1:0] LOW_SIGN = digit_sign(2 * p), HIGH_SIGN = digit_sign(2 * p + 1);
        localparam integer LOW_PLACE = digit_place(2 * p), HIGH_PLACE = digit_place(2 * p + 1);
        // past the last digit, a term of zero (a constant of fewer than 16 digits)
        wire [31:0] low_term = (LOW_SIGN == EMPTY) ? 32'd0 : in_x << LOW_PLACE;
        wire [31:0] high_term = (HIGH_SIGN == EMPTY) ? 32'd0 : in_x << HIGH_PLACE;
        always @(posedge clk) begin
            if (ce)
                pair_q1[p] <= node_value(low_term, LOW_SIGN, high_term, HIGH_SIGN);
        end
    end
endgenerate

// stage 2: each half's magnitude, a tree of its four pairs
reg [31:0] half_q2 [0:1];

genvar h;
generate
    for (h = 0; h < 2; h = h + 1) begin : halves
        localparam [1:0] SIGN_0 = pair_sign(4 * h), SIGN_1 = pair_sign(4 * h + 1),
                         SIGN_2 = pair_sign(4 * h + 2), SIGN_3 = pair_sign(4 * h + 3);
        always @(posedge clk) begin
            if (ce)
                half_q2[h] <= node_value(
                    node_value(pair_q1[4 * h], SIGN_0, pair_q1[4 * h + 1], SIGN_1),
                    node_sign(SIGN_0, SIGN_1),
                    node_value(pair_q1[4 * h + 2], SIGN_2, pair_q1[4 * h + 3], SIGN_3),
                    node_sign(SIGN_2, SIGN_3));
        end
    end
endgenerate

// stage 3: the halves' sum; a root of negative sign (a constant of negative digits only) is
// negated, one adder more
localparam [1:0] LOW_HALF_SIGN = half_sign(0), HIGH_HALF_SIGN = half_sign(1);
wire [31:0] product_magnitude = node_value(half_q2[0], LOW_HALF_SIGN, half_q2[1],
                                           HIGH_HALF_SIGN);

always @(posedge clk) begin
    if (ce)
        out_product <= (node_sign(LOW_HALF_SIGN, HIGH_HALF_SIGN) == NEGATIVE) ? -product_magnitude
                                                                              : product_magnitude;
end

// aux waits beside the whole block
delay_line #(.WIDTH(AUX_WIDTH), .DEPTH(LATENCY)) aux_delay (
    .clk(clk),
    .ce(ce),
    .in_data(in_aux),
    .out_data(out_aux)
);

endmodule

`resetall
