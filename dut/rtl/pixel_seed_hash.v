// pixel_seed_hash: the three per-pixel seeds, each fmix32(pixel_id + offset) (murmur3
// finaliser) with the offsets of sampler_constants.vh: one for the index shuffle, one per Sobol
// dimension. Independent avalanche hashes, unlike Burley's hash_combine(s, 0/1), whose two
// outputs are nearly equal (ALGORITHMS.md section 2). In: pixel_id u32; out: three u32 seeds.
// Latency PIXEL_SEED_LATENCY = 2 cycles of ce (one multiply each).
`resetall
`timescale 1ns / 1ps
`default_nettype none

module pixel_seed_hash #(
    parameter integer AUX_WIDTH = 1  // sideband bits delayed with the data
) (
    input  wire                 clk,
    input  wire                 ce,
    input  wire [31:0]          in_pixel_id,
    input  wire [AUX_WIDTH-1:0] in_aux,
    output reg  [31:0]          out_seed_shuffle,
    output reg  [31:0]          out_seed_u0,
    output reg  [31:0]          out_seed_u1,
    output reg  [AUX_WIDTH-1:0] out_aux
);

`include "sampler_latency.vh"
`include "sampler_constants.vh"

localparam integer LATENCY = PIXEL_SEED_LATENCY;

// fmix32 split at its second multiply
function [31:0] fmix32_first(input [31:0] value);
    reg [31:0] x;
    begin
        x = value ^ (value >> 16);
        fmix32_first = x * `FMIX32_C0;
    end
endfunction

function [31:0] fmix32_second(input [31:0] value);
    reg [31:0] x;
    begin
        x = (value ^ (value >> 13)) * `FMIX32_C1;
        fmix32_second = x ^ (x >> 16);
    end
endfunction

reg [31:0] shuffle_q1, u0_q1, u1_q1;
reg [AUX_WIDTH-1:0] aux_q1;

always @(posedge clk) begin
    if (ce) begin
        shuffle_q1 <= fmix32_first(in_pixel_id + `SEED_OFFSET_SHUFFLE);
        u0_q1 <= fmix32_first(in_pixel_id + `SEED_OFFSET_U0);
        u1_q1 <= fmix32_first(in_pixel_id + `SEED_OFFSET_U1);
        aux_q1 <= in_aux;
        out_seed_shuffle <= fmix32_second(shuffle_q1);
        out_seed_u0 <= fmix32_second(u0_q1);
        out_seed_u1 <= fmix32_second(u1_q1);
        out_aux <= aux_q1;
    end
end

wire unused = &{1'b0, LATENCY[0]};

endmodule

`resetall
