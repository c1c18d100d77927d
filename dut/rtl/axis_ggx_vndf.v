// axis_ggx_vndf: AXI-Stream wrapper of the ggx_vndf core, for testing it with u given directly.
// In: s_axis_tdata = {u1, u0} (unsigned Q0.32), s_axis_tuser = {aux, wi_z, wi_y, wi_x, alpha}
// (Q1.31; aux passes through). Out: m_axis_tdata = {32'd0, m_z, m_y, m_x} (Q1.31 unit vector),
// m_axis_tuser = {error, aux}; tlast passes through. One beat per clock; the core runs free
// and its responses wait in the shell's output FIFO, whose credits set s_axis_tready (a
// register), so nothing is lost or reordered under backpressure (axis_pipeline_shell).
// Latency LATENCY = ggx_vndf_latency(NR_ITERS, INTERP) + ggx_visible_guard_cycles(VISIBLE_GUARD)
// + SHELL_LATENCY cycles.
`resetall
`timescale 1ns / 1ps
`default_nettype none

module axis_ggx_vndf #(
    parameter integer LUT_BITS = 10,  // sin/cos ROM address bits
    parameter integer INTERP = 0,     // 1: interpolate sin/cos between ROM entries
    parameter integer NR_ITERS = 3,   // Newton-Raphson iterations of each inverse square root
    parameter integer MUL_WIDE = 25,  // signed width of a multiply's wide operand
    parameter integer MUL_NARROW = 18, // signed width of a multiply's narrow operand
    parameter integer CAP_WIDTH = 18, // signed width of the operands setting |ws| and s
    parameter integer VISIBLE_GUARD = 0, // 1: no answer behind the view (ggx_vndf.v)
    parameter integer MUL_SPLIT = 1,  // pipelined_multiply SPLIT: 0 DSP48E1, 1 18x18 digits, 2 MULT18X18D
    parameter integer AUX_WIDTH = 64  // tuser bits passed through beside the operands
) (
    input  wire                       clk,
    input  wire                       rst,

    input  wire [63:0]                s_axis_tdata,
    input  wire [128+AUX_WIDTH-1:0]   s_axis_tuser,
    input  wire                       s_axis_tvalid,
    output wire                       s_axis_tready,
    input  wire                       s_axis_tlast,

    output wire [127:0]               m_axis_tdata,
    output wire [AUX_WIDTH:0]         m_axis_tuser,
    output wire                       m_axis_tvalid,
    input  wire                       m_axis_tready,
    output wire                       m_axis_tlast
);

`include "sampler_latency.vh"
`include "ggx_visible_guard.vh"
`include "sampler_shell.vh"
`include "sampler_ports.vh"

localparam integer CORE_LATENCY = ggx_vndf_latency(NR_ITERS, INTERP)
                                + ggx_visible_guard_cycles(VISIBLE_GUARD);
// s_axis to m_axis: the benches and the environment read it
/* verilator lint_off UNUSEDPARAM */
localparam integer LATENCY = CORE_LATENCY + SHELL_LATENCY;
/* verilator lint_on UNUSEDPARAM */
localparam integer FIFO_DEPTH = shell_fifo_depth(CORE_LATENCY);

// the request as the shell hands it over: {tlast, tuser, tdata}
localparam integer BEAT_TUSER_LSB = 64;
localparam integer BEAT_TLAST_BIT = BEAT_TUSER_LSB + 128 + AUX_WIDTH;
localparam integer BEAT_WIDTH = BEAT_TLAST_BIT + 1;
// the response: {tlast, tuser, tdata}
localparam integer RESPONSE_WIDTH = 128 + AUX_WIDTH + 2;
wire [BEAT_WIDTH-1:0] beat;
wire [CORE_LATENCY-1:0] stage_valid;
wire [RESPONSE_WIDTH-1:0] response;

axis_pipeline_shell #(
    .WIDTH(BEAT_WIDTH),
    .OUT_WIDTH(RESPONSE_WIDTH),
    .LATENCY(CORE_LATENCY),
    .DEPTH(FIFO_DEPTH)
) shell (
    .clk(clk),
    .rst(rst),
    .s_axis_tdata({s_axis_tlast, s_axis_tuser, s_axis_tdata}),
    .s_axis_tvalid(s_axis_tvalid),
    .s_axis_tready(s_axis_tready),
    .request(beat),
    .stage_valid(stage_valid),
    .response(response),
    .response_valid(stage_valid[CORE_LATENCY-1]),
    .m_axis_tdata({m_axis_tlast, m_axis_tuser, m_axis_tdata}),
    .m_axis_tvalid(m_axis_tvalid),
    .m_axis_tready(m_axis_tready)
);
wire [128+AUX_WIDTH-1:0] operands = beat[BEAT_TUSER_LSB +: 128 + AUX_WIDTH];

wire signed [31:0] m_x, m_y, m_z;
wire error;
wire [AUX_WIDTH-1:0] aux;
wire last;

ggx_vndf #(
    .LUT_BITS(LUT_BITS),
    .INTERP(INTERP),
    .NR_ITERS(NR_ITERS),
    .MUL_WIDE(MUL_WIDE),
    .MUL_NARROW(MUL_NARROW),
    .CAP_WIDTH(CAP_WIDTH),
    .VISIBLE_GUARD(VISIBLE_GUARD),
    .MUL_SPLIT(MUL_SPLIT),
    .AUX_WIDTH(AUX_WIDTH + 1)
) core (
    .clk(clk),
    .ce(1'b1),
    .in_u0(beat[REQ_U0_LSB +: 32]),
    .in_u1(beat[REQ_U1_LSB +: 32]),
    .in_alpha(operands[REQ_ALPHA_LSB +: 32]),
    .in_wi_x(operands[REQ_WI_X_LSB +: 32]),
    .in_wi_y(operands[REQ_WI_Y_LSB +: 32]),
    .in_wi_z(operands[REQ_WI_Z_LSB +: 32]),
    .in_aux({operands[REQ_TAG_LSB +: AUX_WIDTH], beat[BEAT_TLAST_BIT]}),
    .out_m_x(m_x),
    .out_m_y(m_y),
    .out_m_z(m_z),
    .out_error(error),
    .out_aux({aux, last})
);

assign response[RESP_M_X_LSB +: 32] = m_x;
assign response[RESP_M_Y_LSB +: 32] = m_y;
assign response[RESP_M_Z_LSB +: 32] = m_z;
assign response[RESP_PAD_LSB +: 32] = 32'd0;
assign response[128 + RESP_TAG_LSB +: AUX_WIDTH] = aux;
assign response[128 + AUX_WIDTH] = error;
assign response[RESPONSE_WIDTH-1] = last;

endmodule

`resetall
