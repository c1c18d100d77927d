// nested_uniform_scramble: Owen scrambling by hashing (Burley 2020, after Laine and Karras):
// out = rev(LK(rev(in_x), in_seed)) with LK: x += seed, then x ^= x * c for the four even
// constants of sampler_constants.vh, each product from a constant_multiply. In and out: u32.
// Each output digit depends only on the digits above it, so the map is a nested uniform
// scramble and a bijection for every seed. Latency LAINE_KARRAS_LATENCY = 1 + 4
// CONSTANT_MULTIPLY_LATENCY cycles of ce.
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

localparam [127:0] CONSTANTS = {`LAINE_KARRAS_C3, `LAINE_KARRAS_C2, `LAINE_KARRAS_C1,
                                 `LAINE_KARRAS_C0};

// Step k's input x_step[k]; its product x * c_k leaves constant_multiply with x and the
// sideband beside it, and x ^ x * c_k is the next step's input.
wire [31:0] x_step [0:4];
wire [AUX_WIDTH-1:0] aux_step [0:4];
// stage 1: rev(x) + seed, a register of its own, so its carry chain does not chain into the
// first product's adders (rule 2 of docs/design.md)
reg [31:0] x_seeded_q1;
reg [AUX_WIDTH-1:0] aux_q1;

always @(posedge clk) begin
    if (ce) begin
        x_seeded_q1 <= reverse32(in_x) + in_seed;
        aux_q1 <= in_aux;
    end
end

assign x_step[0] = x_seeded_q1;
assign aux_step[0] = aux_q1;

genvar k;
generate
    for (k = 0; k < 4; k = k + 1) begin : laine_karras
        wire [31:0] product, x_delayed;
        constant_multiply #(
            .CONSTANT(CONSTANTS[32 * k +: 32]),
            .AUX_WIDTH(AUX_WIDTH + 32)
        ) step (
            .clk(clk),
            .ce(ce),
            .in_x(x_step[k]),
            .in_aux({aux_step[k], x_step[k]}),
            .out_product(product),
            .out_aux({aux_step[k + 1], x_delayed})
        );
        assign x_step[k + 1] = x_delayed ^ product;
    end
endgenerate

assign out_x = reverse32(x_step[4]);
assign out_aux = aux_step[4];

wire unused = &{1'b0, LATENCY[0]};

endmodule

`resetall
