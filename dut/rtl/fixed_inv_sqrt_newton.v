// fixed_inv_sqrt_newton: y = 1/sqrt(x) for x in Q1.31, x > 0 (x <= 0 is read as 2^-31).
// The input is shifted left by an even 2 * out_exp bits into [0.25, 1), a 64-entry ROM on its
// six leading bits seeds Newton-Raphson y' = y + y e / 2 with e = 1 - x y^2, NR_ITERS times.
// Every multiply takes operands rounded half up to at most MUL_WIDE x MUL_NARROW signed bits
// (one DSP48E1; unsigned operands one bit less): q = y_h (2 y - y_h) is y^2 to 2^-2B, r = x q
// with q at B bits (2B in the last step, two DSPs: its residual is the one not squared away),
// and y e with e below 2^-5, each a pipelined_multiply of its own. dut/model.py
// _newton_inv_sqrt is the same arithmetic. Out:
// 1/sqrt(x) = out_mant / 2^30 * 2^out_exp, out_mant unsigned Q2.30 about (1, 2], out_exp in
// [0, 15]; relative error bound in stats/accuracy.py (inv_sqrt_relative_bound).
// Latency inv_sqrt_latency(NR_ITERS) = 3 + 14 NR_ITERS cycles of ce; in_aux rides alongside.
`resetall
`timescale 1ns / 1ps
`default_nettype none

module fixed_inv_sqrt_newton #(
    parameter integer NR_ITERS = 3,     // Newton-Raphson iterations after the ROM seed
    parameter integer MUL_WIDE = 25,    // signed width of a multiply's wide operand
    parameter integer MUL_NARROW = 18,  // signed width of a multiply's narrow operand
    parameter integer MUL_SPLIT = 1,    // pipelined_multiply SPLIT: 0 DSP48E1, 1 18x18 digits, 2 MULT18X18D
    parameter integer AUX_WIDTH = 1     // sideband bits delayed with the data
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
localparam integer A = MUL_WIDE - 1;    // unsigned operand bits, wide
localparam integer B = MUL_NARROW - 1;  // unsigned operand bits, narrow
localparam integer RESIDUAL_SCALE = 5;  // |e| < 2^-5 (dut/model.py NEWTON_RESIDUAL_SCALE)

// stages 1 and 2: normalise by an even shift so the leading one sits at bit 30 or 29: the
// shift's exponent from the leading-one search on in_x beside the test x > 0, then the shift
// (two stages, not one: rule 2 of docs/design.md)
wire x_valid = !in_x[31] && (in_x != 32'd0);
wire [6:0] x_bit_length = x_valid ? bit_length64({32'd0, in_x}) : 7'd1;
wire [6:0] leading_zero_pairs = (7'd32 - x_bit_length - 7'd1) >> 1;
wire [3:0] exponent = leading_zero_pairs[3:0];

reg [31:0] x_positive_q1, x_norm_q2;
reg [3:0] exponent_q1;
reg [AUX_WIDTH-1:0] aux_q1;

always @(posedge clk) begin
    if (ce) begin
        x_positive_q1 <= x_valid ? in_x : 32'd1;
        exponent_q1 <= exponent;
        aux_q1 <= in_aux;
        x_norm_q2 <= x_positive_q1 << {exponent_q1, 1'b0};
    end
end

// the exponent and aux wait beside the rest of the computation, from their registers (rule 4
// of docs/design.md: only registers drive the delay line's RAM)
delay_line #(.WIDTH(4 + AUX_WIDTH), .DEPTH(LATENCY - 1)) exponent_delay (
    .clk(clk),
    .ce(ce),
    .in_data({exponent_q1, aux_q1}),
    .out_data({out_exp, out_aux})
);

// stage 3: seed from the ROM (indices below 16 are unreachable: x_norm >= 0.25)
reg [31:0] seed_rom [0:(1 << SEED_BITS) - 1];
initial $readmemh("inv_sqrt_seed.hex", seed_rom);

// Iteration k reads y_iter[k] and x_iter[k] (registered at cycle 3 + 14 k; index 0 is the
// seed) in its stages _a.._n, cycles 4 + 14 k .. 17 + 14 k, the last writing y_iter[k + 1]; each
// product is ready MULTIPLY_LATENCY cycles after its operands. x is held rounded to A bits
// (2^-A), the only form the iterations read; x_iter holds iteration k's at [k A +: A].
reg [31:0] y_iter [0:NR_ITERS];
wire [NR_ITERS*A-1:0] x_iter;
reg [A-1:0] x_q3;

always @(posedge clk) begin
    if (ce) begin
        y_iter[0] <= seed_rom[x_norm_q2[30:31-SEED_BITS]];
        x_q3 <= A'(round_to_operand(64'(x_norm_q2), 31 - A, A + 1));
    end
end

assign x_iter[0 +: A] = x_q3;

genvar k;
generate
    for (k = 0; k < NR_ITERS; k = k + 1) begin : newton
        localparam integer Q_BITS = (k == NR_ITERS - 1) ? 2 * B : B;
        localparam integer R_SCALE = A + Q_BITS - 3;  // r = x q at 2^-R_SCALE, about 1
        // stage a: y rounded to B bits (2^-(B-1)) and A bits (2^-(A-1))
        reg [B-1:0] y_narrow_a;
        reg [A-1:0] y_wide_a;
        reg [31:0] y_a;
        // stage b: 2 y - y_h at 2^-(A-2), about y
        wire [63:0] twice_y_less = 64'(round_half_up(64'({y_a, 1'b0})
                                                     - 64'({y_narrow_a, {(31 - B){1'b0}}}),
                                                     32 - A));
        reg [A-1:0] twice_y_less_b;
        wire [B-1:0] y_narrow_b;
        // stages c to e: q = y_h (2 y - y_h) at 2^-(A+B-3), below 4
        wire [A+B-1:0] q_e;
        // stage f: q rounded to Q_BITS at 2^-(Q_BITS-3): room up to 8, so a y overshooting 2
        // (x near 1/4) still sees its r > 1 (a q saturated at 4 would hide it)
        reg [Q_BITS-1:0] q_f;
        wire [A-1:0] x_f;
        // stages g to i: r = x q
        wire [A+Q_BITS-1:0] r_i;
        // stage j: e = 1 - r rounded to a signed B + 1 bits at 2^-(5+B)
        wire signed [63:0] residual = round_half_up((64'sd1 <<< R_SCALE) - $signed(64'(r_i)),
                                                    R_SCALE - RESIDUAL_SCALE - B);
        reg signed [B:0] residual_j;
        wire [A-1:0] y_wide_j;
        // stages k to m: y e at 2^-(A+B+4)
        wire signed [A+B:0] correction_m;
        wire [31:0] y_m;
        // stage n: y' = y + y e / 2 (index k + 1)
        wire signed [63:0] half_correction = round_half_up(64'(correction_m), A + B + 5 - 30);
        // the rounded values' bits above their proven bounds
        wire unused_bits = &{1'b0, twice_y_less[63:A], residual[63:B+1], half_correction[63:32]};

        always @(posedge clk) begin
            if (ce) begin
                y_narrow_a <= B'(round_to_operand(64'(y_iter[k]), 31 - B, B + 1));
                y_wide_a <= A'(round_to_operand(64'(y_iter[k]), 31 - A, A + 1));
                y_a <= y_iter[k];
                twice_y_less_b <= twice_y_less[A-1:0];
                q_f <= Q_BITS'(round_half_up($signed(64'(q_e)), A + B - Q_BITS));
                residual_j <= residual[B:0];
                y_iter[k + 1] <= 32'($signed({1'b0, y_m}) + half_correction);
            end
        end

        pipelined_multiply #(
            .A_WIDTH(B), .B_WIDTH(A), .A_SIGNED(0), .B_SIGNED(0), .SPLIT(MUL_SPLIT)
        ) square (
            .clk(clk), .ce(ce), .in_a(y_narrow_b), .in_b(twice_y_less_b), .out_product(q_e)
        );
        pipelined_multiply #(
            .A_WIDTH(A), .B_WIDTH(Q_BITS), .A_SIGNED(0), .B_SIGNED(0), .SPLIT(MUL_SPLIT)
        ) residual_product (
            .clk(clk), .ce(ce), .in_a(x_f), .in_b(q_f), .out_product(r_i)
        );
        pipelined_multiply #(
            .A_WIDTH(A), .B_WIDTH(B + 1), .A_SIGNED(0), .B_SIGNED(1), .SPLIT(MUL_SPLIT)
        ) correction (
            .clk(clk), .ce(ce), .in_a(y_wide_j), .in_b(residual_j), .out_product(correction_m)
        );

        // y and its roundings wait from stage a for the stages that read them
        delay_line #(.WIDTH(B), .DEPTH(1)) y_narrow_delay (
            .clk(clk), .ce(ce), .in_data(y_narrow_a), .out_data(y_narrow_b)
        );
        delay_line #(.WIDTH(A), .DEPTH(3 + 2 * MULTIPLY_LATENCY)) y_wide_delay (
            .clk(clk), .ce(ce), .in_data(y_wide_a), .out_data(y_wide_j)
        );
        delay_line #(.WIDTH(32), .DEPTH(3 + 3 * MULTIPLY_LATENCY)) y_delay (
            .clk(clk), .ce(ce), .in_data(y_a), .out_data(y_m)
        );
        // x waits for stage f; the next iteration reads it an iteration on
        delay_line #(.WIDTH(A), .DEPTH(3 + MULTIPLY_LATENCY)) x_delay (
            .clk(clk), .ce(ce), .in_data(x_iter[k*A +: A]), .out_data(x_f)
        );
        if (k < NR_ITERS - 1) begin : next_x
            delay_line #(.WIDTH(A), .DEPTH(2 + 2 * MULTIPLY_LATENCY)) x_next_delay (
                .clk(clk), .ce(ce), .in_data(x_f), .out_data(x_iter[(k+1)*A +: A])
            );
        end
    end
endgenerate

assign out_mant = y_iter[NR_ITERS];

wire unused = &{1'b0, leading_zero_pairs[6:4]};

endmodule

`resetall
