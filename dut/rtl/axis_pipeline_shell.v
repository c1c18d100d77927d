// axis_pipeline_shell: the handshake of a clock-enabled datapath LATENCY stages deep, shared by
// every AXI-Stream wrapper (house style rule 4): an input skid buffer, so s_axis_tready is a
// register; the global clock enable ce = !out_valid || out_ready, which holds every stage while
// the output waits, so backpressure loses and reorders nothing; and the valid bits, the only
// reset state of a block (datapath registers carry no reset, a valid bit says which hold a
// beat). The wrapper puts its datapath between request and its output register and hands back
// what that output presents: out_valid (stage_valid[LATENCY-1] unless a fault intervenes) and
// out_ready (m_axis_tready). Data: WIDTH request bits, unchanged; stage k + 1 of the datapath
// holds a beat when stage_valid[k] is set. Latency of stage_valid[LATENCY-1]: LATENCY cycles of ce.
`resetall
`timescale 1ns / 1ps
`default_nettype none

module axis_pipeline_shell #(
    parameter integer WIDTH = 64,  // request bits (tdata with any tuser and tlast packed in)
    parameter integer LATENCY = 1  // the datapath's stages
) (
    input  wire               clk,
    input  wire               rst,

    input  wire [WIDTH-1:0]   s_axis_tdata,
    input  wire               s_axis_tvalid,
    output wire               s_axis_tready,

    input  wire               out_valid,
    input  wire               out_ready,
    output wire               ce,
    output wire [WIDTH-1:0]   request,
    output wire [LATENCY-1:0] stage_valid
);

`include "sampler_faults.vh"

assign ce = !out_valid || out_ready;

wire request_valid;
axis_skid_buffer #(.WIDTH(WIDTH)) input_skid (
    .clk(clk),
    .rst(rst),
    .s_axis_tdata(s_axis_tdata),
    .s_axis_tvalid(s_axis_tvalid),
    .s_axis_tready(s_axis_tready),
    .m_axis_tdata(request),
    .m_axis_tvalid(request_valid),
    .m_axis_tready(ce)
);

reg [LATENCY-1:0] valid_q;
// the fault lets reset act only on an enabled cycle: a stalled pipeline keeps its valid bits
wire clear = rst && !(`FAULT(`FAULT_VALID_RESET_GATED_BY_CE) && !ce);

generate
    if (LATENCY == 1) begin : single
        always @(posedge clk) begin
            if (clear)
                valid_q <= 1'b0;
            else if (ce)
                valid_q <= request_valid;
        end
    end else begin : shift
        always @(posedge clk) begin
            if (clear)
                valid_q <= {LATENCY{1'b0}};
            else if (ce)
                valid_q <= {valid_q[LATENCY-2:0], request_valid};
        end
    end
endgenerate

assign stage_valid = valid_q;

endmodule

`resetall
