// sincos_lut: (cos 2 pi u, sin 2 pi u) in Q1.31 for u in unsigned Q0.32, from one ROM of
// 2^LUT_BITS sine entries read twice (cos is sin a quarter period on). With INTERP = 0 the
// table holds sin at bin centres (k + 1/2) / 2^LUT_BITS, so the phase error is at most
// pi / 2^LUT_BITS (3.1e-3 rad for the paper's 10 bits). With INTERP = 1 each 64-bit word holds
// {sin[k + 1], sin[k]} and the low 32 - LUT_BITS bits of u interpolate linearly: error at most
// (2 pi / 2^LUT_BITS)^2 / 8. The ROM file comes from dut/roms.py (sincos_lut_bNN_iI.hex).
// Latency sincos_latency(INTERP): 2 cycles of ce, 4 + MULTIPLY_LATENCY with INTERP.
`resetall
`timescale 1ns / 1ps
`default_nettype none

module sincos_lut #(
    parameter integer LUT_BITS = 10,  // ROM address bits: 2^LUT_BITS entries per period
    parameter integer INTERP = 0,     // 1: linear interpolation between entries
    parameter integer MUL_SPLIT = 1,  // pipelined_multiply SPLIT: 0 DSP48E1, 1 18x18 digits, 2 MULT18X18D
    parameter integer AUX_WIDTH = 1   // sideband bits delayed with the data
) (
    input  wire                 clk,
    input  wire                 ce,
    input  wire [31:0]          in_u,
    input  wire [AUX_WIDTH-1:0] in_aux,
    output reg  signed [31:0]   out_cos,
    output reg  signed [31:0]   out_sin,
    output wire [AUX_WIDTH-1:0] out_aux
);

`include "sampler_latency.vh"

localparam integer LATENCY = sincos_latency(INTERP);
localparam integer ENTRIES = 1 << LUT_BITS;
localparam integer WORD_WIDTH = (INTERP != 0) ? 64 : 32;
localparam integer FRAC_BITS = 32 - LUT_BITS;

function [7:0] ascii_digit(input [3:0] value);
    ascii_digit = 8'd48 + {4'd0, value};
endfunction

// "sincos_lut_bNN_iI.hex", as dut/roms.py names it
localparam [8 * 21 - 1:0] ROM_FILE = {"sincos_lut_b", ascii_digit(4'(LUT_BITS / 10)),
                                      ascii_digit(4'(LUT_BITS % 10)), "_i",
                                      ascii_digit(4'(INTERP)), ".hex"};

reg [WORD_WIDTH-1:0] rom [0:ENTRIES-1];
initial $readmemh(ROM_FILE, rom);

wire [LUT_BITS-1:0] sin_index = in_u[31 -: LUT_BITS];
wire [LUT_BITS-1:0] cos_index = sin_index + LUT_BITS'(ENTRIES / 4);

// stage 1: registered ROM reads; stage 2: the words registered again, so the block RAM's
// clock-to-out (about 6 ns on ECP5, where Yosys does not use the RAM's own output register)
// has a stage to itself, not the interpolation's subtract after it (rule 4 of docs/design.md)
reg [WORD_WIDTH-1:0] sin_read_q1, cos_read_q1, sin_word_q2, cos_word_q2;
reg [FRAC_BITS-1:0] frac_q1, frac_q2;

always @(posedge clk) begin
    if (ce) begin
        sin_read_q1 <= rom[sin_index];
        cos_read_q1 <= rom[cos_index];
        frac_q1 <= in_u[FRAC_BITS-1:0];
        sin_word_q2 <= sin_read_q1;
        cos_word_q2 <= cos_read_q1;
        frac_q2 <= frac_q1;
    end
end

generate
    if (INTERP != 0) begin : interpolated
        // low + ((high - low) * frac) >> FRAC_BITS, floor; stays between the two. Stage 3: low
        // and delta (|delta| < 2^32, 33 bits signed); stages 4 to 6: the product, one
        // pipelined_multiply per component, exact; stage 7: the floor shift and the sum. The
        // shift leaves the step's top bits as copies of its sign: unused by design.
        localparam integer PRODUCT_WIDTH = 33 + FRAC_BITS;
        reg signed [32:0] cos_low_q3, sin_low_q3, cos_delta_q3, sin_delta_q3;
        reg [FRAC_BITS-1:0] frac_q3;
        wire signed [32:0] cos_low_q6, sin_low_q6;
        wire signed [PRODUCT_WIDTH-1:0] cos_step_q6, sin_step_q6;

        always @(posedge clk) begin
            if (ce) begin
                cos_low_q3 <= 33'($signed(cos_word_q2[31:0]));
                sin_low_q3 <= 33'($signed(sin_word_q2[31:0]));
                cos_delta_q3 <= 33'($signed(cos_word_q2[63:32])) - 33'($signed(cos_word_q2[31:0]));
                sin_delta_q3 <= 33'($signed(sin_word_q2[63:32])) - 33'($signed(sin_word_q2[31:0]));
                frac_q3 <= frac_q2;
            end
        end

        pipelined_multiply #(
            .A_WIDTH(33), .B_WIDTH(FRAC_BITS), .A_SIGNED(1), .B_SIGNED(0), .SPLIT(MUL_SPLIT)
        ) cos_step (
            .clk(clk), .ce(ce), .in_a(cos_delta_q3), .in_b(frac_q3), .out_product(cos_step_q6)
        );
        pipelined_multiply #(
            .A_WIDTH(33), .B_WIDTH(FRAC_BITS), .A_SIGNED(1), .B_SIGNED(0), .SPLIT(MUL_SPLIT)
        ) sin_step (
            .clk(clk), .ce(ce), .in_a(sin_delta_q3), .in_b(frac_q3), .out_product(sin_step_q6)
        );

        delay_line #(.WIDTH(66), .DEPTH(MULTIPLY_LATENCY)) low_delay (
            .clk(clk),
            .ce(ce),
            .in_data({cos_low_q3, sin_low_q3}),
            .out_data({cos_low_q6, sin_low_q6})
        );

        /* verilator lint_off UNUSEDSIGNAL */
        wire signed [PRODUCT_WIDTH-1:0] cos_floor = cos_step_q6 >>> FRAC_BITS;
        wire signed [PRODUCT_WIDTH-1:0] sin_floor = sin_step_q6 >>> FRAC_BITS;
        /* verilator lint_on UNUSEDSIGNAL */

        always @(posedge clk) begin
            if (ce) begin
                out_cos <= 32'(cos_low_q6 + cos_floor[32:0]);
                out_sin <= 32'(sin_low_q6 + sin_floor[32:0]);
            end
        end
    end else begin : nearest
        always @(*) begin
            out_cos = cos_word_q2;
            out_sin = sin_word_q2;
        end
        wire unused_frac = &{1'b0, frac_q2};
    end
endgenerate

// aux waits beside the whole block
delay_line #(.WIDTH(AUX_WIDTH), .DEPTH(LATENCY)) aux_delay (
    .clk(clk),
    .ce(ce),
    .in_data(in_aux),
    .out_data(out_aux)
);

endmodule

`resetall
