// axis_owen_scrambler: AXI-Stream wrapper of nested_uniform_scramble. In: s_axis_tdata =
// {seed, x}, both u32. Out: m_axis_tdata = rev(LK(rev(x), seed)), u32; tlast passes through.
// One beat per clock; the scrambler runs free and its responses wait in the shell's output
// FIFO, whose credits set s_axis_tready (a register; axis_pipeline_shell).
// Latency LATENCY = LAINE_KARRAS_LATENCY + SHELL_LATENCY cycles (sampler_latency.vh,
// sampler_shell.vh).
`resetall
`timescale 1ns / 1ps
`default_nettype none

module axis_owen_scrambler (
    input  wire        clk,
    input  wire        rst,

    input  wire [63:0] s_axis_tdata,
    input  wire        s_axis_tvalid,
    output wire        s_axis_tready,
    input  wire        s_axis_tlast,

    output wire [31:0] m_axis_tdata,
    output wire        m_axis_tvalid,
    input  wire        m_axis_tready,
    output wire        m_axis_tlast
);

`include "sampler_latency.vh"
`include "sampler_shell.vh"

localparam integer PIPELINE_LATENCY = LAINE_KARRAS_LATENCY;
// s_axis to m_axis: the benches and the environment read it
/* verilator lint_off UNUSEDPARAM */
localparam integer LATENCY = PIPELINE_LATENCY + SHELL_LATENCY;
/* verilator lint_on UNUSEDPARAM */
localparam integer FIFO_DEPTH = shell_fifo_depth(PIPELINE_LATENCY);

// {tlast, seed, x} in, {tlast, scrambled x} out
wire [64:0] beat;
wire [PIPELINE_LATENCY-1:0] stage_valid;
wire [31:0] scrambled;
wire last;

axis_pipeline_shell #(
    .WIDTH(65),
    .OUT_WIDTH(33),
    .LATENCY(PIPELINE_LATENCY),
    .DEPTH(FIFO_DEPTH)
) shell (
    .clk(clk),
    .rst(rst),
    .s_axis_tdata({s_axis_tlast, s_axis_tdata}),
    .s_axis_tvalid(s_axis_tvalid),
    .s_axis_tready(s_axis_tready),
    .request(beat),
    .stage_valid(stage_valid),
    .response({last, scrambled}),
    .response_valid(stage_valid[PIPELINE_LATENCY-1]),
    .m_axis_tdata({m_axis_tlast, m_axis_tdata}),
    .m_axis_tvalid(m_axis_tvalid),
    .m_axis_tready(m_axis_tready)
);

nested_uniform_scramble #(.AUX_WIDTH(1)) scramble (
    .clk(clk),
    .ce(1'b1),
    .in_x(beat[31:0]),
    .in_seed(beat[63:32]),
    .in_aux(beat[64]),
    .out_x(scrambled),
    .out_aux(last)
);

endmodule

`resetall
