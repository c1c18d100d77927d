// constant_multiply: out_product = in_x * CONSTANT mod 2^32 in fabric adders, no DSP. The
// constant is written in canonical signed digits (no two adjacent digits nonzero, so at most 16
// in 32 bits; 9 to 14 for the hash constants), each digit adds or subtracts in_x shifted to its
// place. Stage 1 sums the digits in groups of DIGITS_PER_GROUP, stage 2 sums the groups: at most
// three chained 32-bit adders per stage. Bit-exact: the hashes stay what the model says, and the
// DSPs are left to the data multiplies (the hashes' 18 constant multiplies would take 54 DSP48E1
// even as 16 x 16 partial products). In and out: u32. Latency CONSTANT_MULTIPLY_LATENCY = 2
// cycles of ce; in_aux rides alongside.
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
localparam integer DIGITS_PER_GROUP = 4;
localparam integer GROUPS = 4;  // 16 digits at most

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

// The sum of the digits numbered group * DIGITS_PER_GROUP .. + DIGITS_PER_GROUP - 1, counted
// from the least significant nonzero digit.
function [31:0] group_sum(input [31:0] x, input integer group);
    reg [31:0] sum;
    integer k, digit;
    begin
        sum = 32'd0;
        digit = 0;
        for (k = 0; k < 32; k = k + 1) begin
            if (PLUS[k] || MINUS[k]) begin
                if (digit / DIGITS_PER_GROUP == group)
                    sum = PLUS[k] ? sum + (x << k) : sum - (x << k);
                digit = digit + 1;
            end
        end
        group_sum = sum;
    end
endfunction

reg [31:0] group_q1 [0:GROUPS-1];

genvar g;
generate
    for (g = 0; g < GROUPS; g = g + 1) begin : groups
        always @(posedge clk) begin
            if (ce)
                group_q1[g] <= group_sum(in_x, g);
        end
    end
endgenerate

always @(posedge clk) begin
    if (ce)
        out_product <= group_q1[0] + group_q1[1] + group_q1[2] + group_q1[3];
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
