// axis_vndf_sampler_lanes: LANES samplers side by side behind one AXI-Stream handshake, LANES
// samples per clock. A beat carries one request per lane, lane k's fields at k times the
// lane's width on each bus (s_axis_tdata[64 k +: 64], s_axis_tuser[128 k +: 128],
// m_axis_tdata[128 k +: 128], m_axis_tuser[65 k +: 65]), each laid out as axis_vndf_sampler's
// own ports; tlast belongs to the beat. Lane k's response is axis_vndf_sampler's answer to lane
// k's request, bit for bit.
// Each lane is a whole axis_vndf_sampler, its shell included: every lane sees the same tvalid,
// tready and reset, so their credits, valid bits and FIFO addresses are the same registers
// cycle by cycle, and lane 0's handshake speaks for all. The price is each further lane's
// copy of that control (its valid chain, one bit per datapath stage, and four counters of the FIFO's
// address width), which no synthesis pass merges since each copy closes its own loop; the
// datapath, ROMs and FIFO entries are per lane in any layout. Latency and FIFO depth:
// axis_vndf_sampler's.
// Synchronous active-high rst.
`resetall
`timescale 1ns / 1ps
`default_nettype none

module axis_vndf_sampler_lanes #(
    parameter integer LANES = 2,      // requests and responses per beat
    parameter integer LUT_BITS = 10,  // the lanes' axis_vndf_sampler parameters
    parameter integer INTERP = 0,
    parameter integer NR_ITERS = 3,
    parameter integer MUL_WIDE = 25,
    parameter integer MUL_NARROW = 18,
    parameter integer CAP_WIDTH = 18,
    parameter integer VISIBLE_GUARD = 0,
    parameter integer MUL_SPLIT = 1
) (
    input  wire                   clk,
    input  wire                   rst,

    input  wire [64*LANES-1:0]    s_axis_tdata,
    input  wire [128*LANES-1:0]   s_axis_tuser,
    input  wire                   s_axis_tvalid,
    output wire                   s_axis_tready,
    input  wire                   s_axis_tlast,

    output wire [128*LANES-1:0]   m_axis_tdata,
    output wire [65*LANES-1:0]    m_axis_tuser,
    output wire                   m_axis_tvalid,
    input  wire                   m_axis_tready,
    output wire                   m_axis_tlast
);

`include "sampler_latency.vh"
`include "ggx_visible_guard.vh"
`include "sampler_shell.vh"

localparam integer CORE_LATENCY = vndf_sampler_latency(NR_ITERS, INTERP)
                                + ggx_visible_guard_cycles(VISIBLE_GUARD);
// s_axis to m_axis and the output FIFO's entries: the benches and the environment read them
/* verilator lint_off UNUSEDPARAM */
localparam integer LATENCY = CORE_LATENCY + SHELL_LATENCY;
localparam integer FIFO_DEPTH = shell_fifo_depth(CORE_LATENCY);
/* verilator lint_on UNUSEDPARAM */

wire [LANES-1:0] lane_ready, lane_valid, lane_last;

genvar lane;
generate
    for (lane = 0; lane < LANES; lane = lane + 1) begin : lanes
        axis_vndf_sampler #(
            .LUT_BITS(LUT_BITS),
            .INTERP(INTERP),
            .NR_ITERS(NR_ITERS),
            .MUL_WIDE(MUL_WIDE),
            .MUL_NARROW(MUL_NARROW),
            .CAP_WIDTH(CAP_WIDTH),
            .VISIBLE_GUARD(VISIBLE_GUARD),
            .MUL_SPLIT(MUL_SPLIT)
        ) sampler (
            .clk(clk),
            .rst(rst),
            .s_axis_tdata(s_axis_tdata[64*lane +: 64]),
            .s_axis_tuser(s_axis_tuser[128*lane +: 128]),
            .s_axis_tvalid(s_axis_tvalid),
            .s_axis_tready(lane_ready[lane]),
            .s_axis_tlast(s_axis_tlast),
            .m_axis_tdata(m_axis_tdata[128*lane +: 128]),
            .m_axis_tuser(m_axis_tuser[65*lane +: 65]),
            .m_axis_tvalid(lane_valid[lane]),
            .m_axis_tready(m_axis_tready),
            .m_axis_tlast(lane_last[lane])
        );
    end
endgenerate

assign s_axis_tready = lane_ready[0];
assign m_axis_tvalid = lane_valid[0];
assign m_axis_tlast = lane_last[0];

// the other lanes' handshakes equal lane 0's (see the header)
wire unused = &{1'b0, lane_ready, lane_valid, lane_last};

endmodule

`resetall
