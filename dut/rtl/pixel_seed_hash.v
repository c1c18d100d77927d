// pixel_seed_hash: the three per-pixel seeds, each fmix32(pixel_id + offset) (murmur3
// finaliser) with the offsets of sampler_constants.vh: one for the index shuffle, one per Sobol
// dimension. Independent avalanche hashes, unlike Burley's hash_combine(s, 0/1), whose two
// outputs are nearly equal (ALGORITHMS.md section 2). In: pixel_id u32; out: three u32 seeds.
// Latency PIXEL_SEED_LATENCY = 1 + 2 CONSTANT_MULTIPLY_LATENCY cycles of ce.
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
    output wire [31:0]          out_seed_shuffle,
    output wire [31:0]          out_seed_u0,
    output wire [31:0]          out_seed_u1,
    output wire [AUX_WIDTH-1:0] out_aux
);

`include "sampler_latency.vh"
`include "sampler_constants.vh"

localparam integer LATENCY = PIXEL_SEED_LATENCY;

localparam [95:0] OFFSETS = {`SEED_OFFSET_U1, `SEED_OFFSET_U0, `SEED_OFFSET_SHUFFLE};

// fmix32: x ^= x >> 16; x *= c0; x ^= x >> 13; x *= c1; x ^= x >> 16, the products from
// constant_multiply; seed 0 carries the sideband.
wire [31:0] seed [0:2];
wire [AUX_WIDTH-1:0] aux_seed [0:2];

genvar k;
generate
    for (k = 0; k < 3; k = k + 1) begin : fmix32
        // stage 1: pixel_id + offset and its first xor-shift, a register of their own (the
        // add's carry chain ahead of the first product's adders binds the top's input)
        wire [31:0] hashed = in_pixel_id + OFFSETS[32 * k +: 32];
        reg [31:0] mixed_q1;
        reg [AUX_WIDTH-1:0] aux_q1;
        always @(posedge clk) begin
            if (ce) begin
                mixed_q1 <= hashed ^ (hashed >> 16);
                aux_q1 <= in_aux;
            end
        end
        wire [31:0] first_product, second_product;
        wire [AUX_WIDTH-1:0] aux_first;
        constant_multiply #(.CONSTANT(`FMIX32_C0), .AUX_WIDTH(AUX_WIDTH)) first (
            .clk(clk),
            .ce(ce),
            .in_x(mixed_q1),
            .in_aux(aux_q1),
            .out_product(first_product),
            .out_aux(aux_first)
        );
        constant_multiply #(.CONSTANT(`FMIX32_C1), .AUX_WIDTH(AUX_WIDTH)) second (
            .clk(clk),
            .ce(ce),
            .in_x(first_product ^ (first_product >> 13)),
            .in_aux(aux_first),
            .out_product(second_product),
            .out_aux(aux_seed[k])
        );
        assign seed[k] = second_product ^ (second_product >> 16);
    end
endgenerate

assign out_seed_shuffle = seed[0];
assign out_seed_u0 = seed[1];
assign out_seed_u1 = seed[2];
assign out_aux = aux_seed[0];

// the other two seeds' sideband copies are the same bits
wire unused = &{1'b0, aux_seed[1], aux_seed[2], LATENCY[0]};

endmodule

`resetall
