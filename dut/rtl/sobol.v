// sobol: random-access two-dimensional Sobol point (paper Eq. 2), x_d = XOR of the direction
// numbers v_(d,k) over the set bits k of in_index, natural order. In: index u32. Out: x0, x1 in
// unsigned Q0.32. Stage 1 XORs each byte lane of the index separately, stage 2 joins the four
// partial words. Latency SOBOL_LATENCY = 2 cycles of ce.
`resetall
`timescale 1ns / 1ps
`default_nettype none

module sobol #(
    parameter integer AUX_WIDTH = 1  // sideband bits delayed with the data
) (
    input  wire                 clk,
    input  wire                 ce,
    input  wire [31:0]          in_index,
    input  wire [AUX_WIDTH-1:0] in_aux,
    output reg  [31:0]          out_x0,
    output reg  [31:0]          out_x1,
    output wire [AUX_WIDTH-1:0] out_aux
);

`include "sampler_latency.vh"
`include "sobol_directions.vh"

localparam integer LATENCY = SOBOL_LATENCY;

// stage 1: per-lane partial points (lane b covers index bits 8b .. 8b + 7)
reg [31:0] x0_lane_q1 [0:3];
reg [31:0] x1_lane_q1 [0:3];

integer lane;
always @(posedge clk) begin
    if (ce) begin
        for (lane = 0; lane < 4; lane = lane + 1) begin
            x0_lane_q1[lane] <= sobol_point(0, in_index & (32'hFF << (8 * lane)));
            x1_lane_q1[lane] <= sobol_point(1, in_index & (32'hFF << (8 * lane)));
        end
    end
end

// stage 2: join the lanes
always @(posedge clk) begin
    if (ce) begin
        out_x0 <= x0_lane_q1[0] ^ x0_lane_q1[1] ^ x0_lane_q1[2] ^ x0_lane_q1[3];
        out_x1 <= x1_lane_q1[0] ^ x1_lane_q1[1] ^ x1_lane_q1[2] ^ x1_lane_q1[3];
    end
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
