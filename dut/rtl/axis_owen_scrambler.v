// axis_owen_scrambler: AXI-Stream wrapper of nested_uniform_scramble. In: s_axis_tdata =
// {seed, x}, both u32. Out: m_axis_tdata = rev(LK(rev(x), seed)), u32; tlast passes through.
// One beat per clock; a global clock enable (ce = !m_axis_tvalid || m_axis_tready) holds every
// stage while the output waits, behind an input skid buffer (s_axis_tready is a register;
// both in axis_pipeline_shell).
// Latency LAINE_KARRAS_LATENCY cycles (sampler_latency.vh).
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

localparam integer LATENCY = LAINE_KARRAS_LATENCY;

// {tlast, seed, x}
wire ce;
wire [64:0] beat;
wire [LATENCY-1:0] stage_valid;

axis_pipeline_shell #(.WIDTH(65), .LATENCY(LATENCY)) shell (
    .clk(clk),
    .rst(rst),
    .s_axis_tdata({s_axis_tlast, s_axis_tdata}),
    .s_axis_tvalid(s_axis_tvalid),
    .s_axis_tready(s_axis_tready),
    .out_valid(m_axis_tvalid),
    .out_ready(m_axis_tready),
    .ce(ce),
    .request(beat),
    .stage_valid(stage_valid)
);
assign m_axis_tvalid = stage_valid[LATENCY-1];

nested_uniform_scramble #(.AUX_WIDTH(1)) scramble (
    .clk(clk),
    .ce(ce),
    .in_x(beat[31:0]),
    .in_seed(beat[63:32]),
    .in_aux(beat[64]),
    .out_x(m_axis_tdata),
    .out_aux(m_axis_tlast)
);

endmodule

`resetall
