// axis_owen_scrambler: AXI-Stream wrapper of nested_uniform_scramble. In: s_axis_tdata =
// {seed, x}, both u32. Out: m_axis_tdata = rev(LK(rev(x), seed)), u32; tlast passes through.
// One beat per clock; a global clock enable (ce = !m_axis_tvalid || m_axis_tready) holds every
// stage while the output waits, behind an input skid buffer (s_axis_tready is a register).
// Latency LAINE_KARRAS_LATENCY = 4 cycles.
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

wire ce = !m_axis_tvalid || m_axis_tready;

// {tlast, seed, x}
wire [64:0] beat;
wire beat_valid;
axis_skid_buffer #(.WIDTH(65)) input_skid (
    .clk(clk),
    .rst(rst),
    .s_axis_tdata({s_axis_tlast, s_axis_tdata}),
    .s_axis_tvalid(s_axis_tvalid),
    .s_axis_tready(s_axis_tready),
    .m_axis_tdata(beat),
    .m_axis_tvalid(beat_valid),
    .m_axis_tready(ce)
);

valid_pipeline #(.DEPTH(LATENCY)) valid (
    .clk(clk),
    .rst(rst),
    .ce(ce),
    .in_valid(beat_valid),
    .out_valid(m_axis_tvalid)
);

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
