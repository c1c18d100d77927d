// fixed_inv_sqrt_newton: y = 1/sqrt(x) for x in Q1.31, x > 0 (x <= 0 is read as 2^-31).
// The input is shifted left by an even 2 * out_exp bits into [0.25, 1), a 64-entry ROM on its
// six leading bits seeds Newton-Raphson y' = y (3 - x y^2) / 2, NR_ITERS times, one multiply per
// stage. Out: 1/sqrt(x) = out_mant / 2^30 * 2^out_exp, out_mant unsigned Q2.30 in (1, 2],
// out_exp in [0, 15]; the normalisation keeps the relative error below 1e-9 over the whole
// positive range, where the paper's fixed 0.25 x^-0.5 output overflows below x = 1/16.
// Latency inv_sqrt_latency(NR_ITERS) = 2 + 3 NR_ITERS cycles of ce; in_aux rides alongside.
`resetall
`timescale 1ns / 1ps
`default_nettype none

module fixed_inv_sqrt_newton #(
    parameter integer NR_ITERS = 3,   // Newton-Raphson iterations after the ROM seed
    parameter integer AUX_WIDTH = 1   // sideband bits delayed with the data
) (
    input  wire                 clk,
    input  wire                 ce,
    input  wire [31:0]          in_x,
    input  wire [AUX_WIDTH-1:0] in_aux,
    output wire [31:0]          out_mant,
    output wire [3:0]           out_exp,
    output wire [AUX_WIDTH-1:0] out_aux
);

`include "sampler_latency.vh"
`include "fixed_point.vh"

localparam integer LATENCY = inv_sqrt_latency(NR_ITERS);
localparam integer SEED_BITS = 6;
localparam [31:0] THREE_Q2_30 = 32'hC0000000;  // 3.0 in Q2.30

// stage 1: normalise by an even shift so the leading one sits at bit 30 or 29
wire [31:0] x_positive = ($signed(in_x) > 32'sd0) ? in_x : 32'd1;
wire [6:0] x_bit_length = bit_length64({32'd0, x_positive});
wire [6:0] leading_zero_pairs = (7'd32 - x_bit_length - 7'd1) >> 1;
wire [3:0] exponent = leading_zero_pairs[3:0];

reg [31:0] x_norm_q1;
reg [3:0] exp_q1;
reg [AUX_WIDTH-1:0] aux_q1;

always @(posedge clk) begin
    if (ce) begin
        x_norm_q1 <= x_positive << {exponent, 1'b0};
        exp_q1 <= exponent;
        aux_q1 <= in_aux;
    end
end

// stage 2: seed from the ROM (indices below 16 are unreachable: x_norm >= 0.25)
reg [31:0] seed_rom [0:(1 << SEED_BITS) - 1];
initial $readmemh("inv_sqrt_seed.hex", seed_rom);

// Per iteration k the Newton state lives in index k; index 0 is the seed.
reg [31:0] y_iter [0:NR_ITERS];
reg [31:0] x_iter [0:NR_ITERS];
reg [3:0] exp_iter [0:NR_ITERS];
reg [AUX_WIDTH-1:0] aux_iter [0:NR_ITERS];

always @(posedge clk) begin
    if (ce) begin
        y_iter[0] <= seed_rom[x_norm_q1[30:31-SEED_BITS]];
        x_iter[0] <= x_norm_q1;
        exp_iter[0] <= exp_q1;
        aux_iter[0] <= aux_q1;
    end
end

genvar k;
generate
    for (k = 0; k < NR_ITERS; k = k + 1) begin : newton
        // stage a: y^2 in Q2.30 (y <= 2, so y^2 <= 4 needs 33 bits)
        wire [63:0] y_sq_full = y_iter[k] * y_iter[k];
        reg [32:0] y_sq_a;
        reg [31:0] y_a, x_a;
        reg [3:0] exp_a;
        reg [AUX_WIDTH-1:0] aux_a;
        // stage b: x y^2 in Q2.30 (about 1)
        wire [63:0] x_y_sq_full = {32'd0, x_a} * {31'd0, y_sq_a};
        reg [32:0] x_y_sq_b;
        reg [31:0] y_b, x_b;
        reg [3:0] exp_b;
        reg [AUX_WIDTH-1:0] aux_b;
        // stage c: y (3 - x y^2) / 2; x y^2 <= 1.03 for any ROM seed, so the factor is positive
        wire [31:0] three_minus = THREE_Q2_30 - x_y_sq_b[31:0];
        wire [63:0] y_next_full = y_b * three_minus;
        // the dropped bits: above each value's proven bound and below its LSB
        wire unused_bits = &{1'b0, y_sq_full[63], y_sq_full[29:0], x_y_sq_full[63],
                             x_y_sq_full[30:0], x_y_sq_b[32], y_next_full[63],
                             y_next_full[30:0]};

        always @(posedge clk) begin
            if (ce) begin
                y_sq_a <= y_sq_full[62:30];
                y_a <= y_iter[k];
                x_a <= x_iter[k];
                exp_a <= exp_iter[k];
                aux_a <= aux_iter[k];

                x_y_sq_b <= x_y_sq_full[63:31];
                y_b <= y_a;
                x_b <= x_a;
                exp_b <= exp_a;
                aux_b <= aux_a;

                y_iter[k + 1] <= y_next_full[62:31];
                x_iter[k + 1] <= x_b;
                exp_iter[k + 1] <= exp_b;
                aux_iter[k + 1] <= aux_b;
            end
        end
    end
endgenerate

assign out_mant = y_iter[NR_ITERS];
assign out_exp = exp_iter[NR_ITERS];
assign out_aux = aux_iter[NR_ITERS];

// The last iteration's x is not needed; LATENCY documents the depth for parents.
wire unused = &{1'b0, x_iter[NR_ITERS], leading_zero_pairs[6:4], LATENCY[0]};

endmodule

`resetall
