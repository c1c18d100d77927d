// nested_uniform_scramble: Owen scrambling by hashing (Burley 2020, after Laine and Karras):
// out = rev(LK(rev(in_x), in_seed)) with LK: x += seed, then x ^= x * c for the four even
// constants of sampler_constants.vh, one multiply per stage. In and out: u32. Each output digit
// depends only on the digits above it, so the map is a nested uniform scramble and a bijection
// for every seed. Latency LAINE_KARRAS_LATENCY = 4 cycles of ce.
`resetall
`timescale 1ns / 1ps
`default_nettype none

module nested_uniform_scramble #(
    parameter integer AUX_WIDTH = 1  // sideband bits delayed with the data
) (
    input  wire                 clk,
    input  wire                 ce,
    input  wire [31:0]          in_x,
    input  wire [31:0]          in_seed,
    input  wire [AUX_WIDTH-1:0] in_aux,
    output wire [31:0]          out_x,
    output wire [AUX_WIDTH-1:0] out_aux
);

`include "sampler_latency.vh"
`include "sampler_constants.vh"
`include "fixed_point.vh"

localparam integer LATENCY = LAINE_KARRAS_LATENCY;

function [31:0] xor_multiply(input [31:0] value, input [31:0] constant);
    xor_multiply = value ^ (value * constant);
endfunction

wire [31:0] seeded = reverse32(in_x) + in_seed;

reg [31:0] lk_q1, lk_q2, lk_q3, lk_q4;
reg [AUX_WIDTH-1:0] aux_q1, aux_q2, aux_q3, aux_q4;

always @(posedge clk) begin
    if (ce) begin
        lk_q1 <= xor_multiply(seeded, `LAINE_KARRAS_C0);
        lk_q2 <= xor_multiply(lk_q1, `LAINE_KARRAS_C1);
        lk_q3 <= xor_multiply(lk_q2, `LAINE_KARRAS_C2);
        lk_q4 <= xor_multiply(lk_q3, `LAINE_KARRAS_C3);
        aux_q1 <= in_aux;
        aux_q2 <= aux_q1;
        aux_q3 <= aux_q2;
        aux_q4 <= aux_q3;
    end
end

assign out_x = reverse32(lk_q4);
assign out_aux = aux_q4;

wire unused = &{1'b0, LATENCY[0]};

endmodule

`resetall
