// sincos_lut: (cos 2 pi u, sin 2 pi u) in Q1.31 for u in unsigned Q0.32, from one ROM of
// 2^LUT_BITS sine entries read twice (cos is sin a quarter period on). With INTERP = 0 the
// table holds sin at bin centres (k + 1/2) / 2^LUT_BITS, so the phase error is at most
// pi / 2^LUT_BITS (3.1e-3 rad for the paper's 10 bits). With INTERP = 1 each 64-bit word holds
// {sin[k + 1], sin[k]} and the low 32 - LUT_BITS bits of u interpolate linearly: error at most
// (2 pi / 2^LUT_BITS)^2 / 8. The ROM file comes from dut/roms.py (sincos_lut_bNN_iI.hex).
// Latency sincos_latency(INTERP) = 1 (+1 with INTERP) cycles of ce.
`resetall
`timescale 1ns / 1ps
`default_nettype none

module sincos_lut #(
    parameter integer LUT_BITS = 10,  // ROM address bits: 2^LUT_BITS entries per period
    parameter integer INTERP = 0,     // 1: linear interpolation between entries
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

// stage 1: registered ROM reads
reg [WORD_WIDTH-1:0] sin_word_q1, cos_word_q1;
reg [FRAC_BITS-1:0] frac_q1;

always @(posedge clk) begin
    if (ce) begin
        sin_word_q1 <= rom[sin_index];
        cos_word_q1 <= rom[cos_index];
        frac_q1 <= in_u[FRAC_BITS-1:0];
    end
end

generate
    if (INTERP != 0) begin : interpolated
        // stage 2: low + ((high - low) * frac) >> FRAC_BITS, floor; stays between the two.
        // |delta| < 2^33 and frac < 2^FRAC_BITS (<= 2^28), so the product fits 64 bits.
        // The floor shift leaves the step's top bits as copies of its sign: unused by design.
        /* verilator lint_off UNUSEDSIGNAL */
        function signed [31:0] interpolate(input [63:0] word);
            reg signed [32:0] low, delta;
            reg signed [63:0] step;
            begin
                low = 33'($signed(word[31:0]));
                delta = 33'($signed(word[63:32])) - low;
                step = 64'(delta * $signed({1'b0, frac_q1})) >>> FRAC_BITS;
                interpolate = 32'(low + 33'(step));
            end
        endfunction
        /* verilator lint_on UNUSEDSIGNAL */

        always @(posedge clk) begin
            if (ce) begin
                out_cos <= interpolate(cos_word_q1);
                out_sin <= interpolate(sin_word_q1);
            end
        end
    end else begin : nearest
        always @(*) begin
            out_cos = cos_word_q1;
            out_sin = sin_word_q1;
        end
        wire unused_frac = &{1'b0, frac_q1};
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
