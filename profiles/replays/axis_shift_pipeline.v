// axis_shift_pipeline: the pipeline shell (dut/rtl/axis_pipeline_shell.v) behind the datapath
// its proof gives it (flow/proofs/axis_pipeline_shell_formal.sv): a shift register of the
// requests, LATENCY stages loading every cycle, as the wrappers' datapaths do. A shell proof's
// counterexample then replays through the environment on the block it was found in, at the
// proof's parameters (shell_latency_5.toml). Test-only RTL.
`resetall
`timescale 1ns / 1ps
`default_nettype none

module axis_shift_pipeline #(
    parameter integer WIDTH = 32,
    parameter integer LATENCY = 5,  // the datapath's stages (the shell's LATENCY)
    parameter integer DEPTH = 8     // the output FIFO's entries
) (
    input  wire             clk,
    input  wire             rst,

    input  wire [WIDTH-1:0] s_axis_tdata,
    input  wire             s_axis_tvalid,
    output wire             s_axis_tready,

    output wire [WIDTH-1:0] m_axis_tdata,
    output wire             m_axis_tvalid,
    input  wire             m_axis_tready
);

`include "sampler_shell.vh"

// what the environment's cycle model of the shell reads (no logic does): s_axis to m_axis,
// and the FIFO
/* verilator lint_off UNUSEDPARAM */
localparam integer BLOCK_LATENCY = LATENCY + SHELL_LATENCY;
localparam integer FIFO_DEPTH = DEPTH;
/* verilator lint_on UNUSEDPARAM */

wire [WIDTH-1:0]   request;
wire [LATENCY-1:0] stage_valid;
reg  [WIDTH-1:0]   stages [0:LATENCY-1];

axis_pipeline_shell #(.WIDTH(WIDTH), .OUT_WIDTH(WIDTH), .LATENCY(LATENCY), .DEPTH(DEPTH)) shell (
    .clk(clk), .rst(rst),
    .s_axis_tdata(s_axis_tdata), .s_axis_tvalid(s_axis_tvalid), .s_axis_tready(s_axis_tready),
    .request(request), .stage_valid(stage_valid), .response(stages[LATENCY-1]),
    .response_valid(stage_valid[LATENCY-1]),
    .m_axis_tdata(m_axis_tdata), .m_axis_tvalid(m_axis_tvalid), .m_axis_tready(m_axis_tready)
);

integer k;
always @(posedge clk) begin
    stages[0] <= request;
    for (k = 1; k < LATENCY; k = k + 1)
        stages[k] <= stages[k - 1];
end

endmodule

`resetall
