// The handshake of the two tops around the GGX core, axis_ggx_vndf (SAMPLER 0) and
// axis_vndf_sampler (SAMPLER 1), at their default parameters, proven with the datapath
// abstracted (datapath_stubs.sv: the seed hash, the scramblers, Sobol and the GGX core free) and
// the shell's FIFO storage cut (the job's cutpoint: its read data free), so that only control
// state is left: the shell's credits and FIFO count as the top wires it (shell_handshake.sv),
// and both ports' AXI-Stream source rules, every bus of each port its payload. The output
// register loads only on a handshake whatever the FIFO reads, so the payload rules hold of any
// FIFO contents.
`default_nettype none

module ggx_tops_formal #(
    parameter integer SAMPLER = 0,  // 1: axis_vndf_sampler, 0: axis_ggx_vndf
    localparam integer TUSER_WIDTH = SAMPLER ? 128 : 192  // alpha and wi (and the block's tag)
) (
    input wire                   clk,
    input wire                   rst,
    input wire [63:0]            s_axis_tdata,
    input wire [TUSER_WIDTH-1:0] s_axis_tuser,
    input wire                   s_axis_tvalid,
    input wire                   s_axis_tlast,
    input wire                   m_axis_tready
);

`include "sampler_latency.vh"
`include "sampler_shell.vh"
localparam integer CORE_LATENCY = SAMPLER ? vndf_sampler_latency(3, 0) : ggx_vndf_latency(3, 0);
localparam integer DEPTH = shell_fifo_depth(CORE_LATENCY);
localparam integer ADDRESS_BITS = $clog2(DEPTH);

wire         s_axis_tready;
wire [127:0] m_axis_tdata;
wire [64:0]  m_axis_tuser;
wire         m_axis_tvalid;
wire         m_axis_tlast;

generate
    if (SAMPLER) begin : top
        axis_vndf_sampler dut (
            .clk(clk), .rst(rst),
            .s_axis_tdata(s_axis_tdata), .s_axis_tuser(s_axis_tuser),
            .s_axis_tvalid(s_axis_tvalid), .s_axis_tready(s_axis_tready),
            .s_axis_tlast(s_axis_tlast),
            .m_axis_tdata(m_axis_tdata), .m_axis_tuser(m_axis_tuser),
            .m_axis_tvalid(m_axis_tvalid), .m_axis_tready(m_axis_tready),
            .m_axis_tlast(m_axis_tlast));
    end else begin : top
        axis_ggx_vndf dut (
            .clk(clk), .rst(rst),
            .s_axis_tdata(s_axis_tdata), .s_axis_tuser(s_axis_tuser),
            .s_axis_tvalid(s_axis_tvalid), .s_axis_tready(s_axis_tready),
            .s_axis_tlast(s_axis_tlast),
            .m_axis_tdata(m_axis_tdata), .m_axis_tuser(m_axis_tuser),
            .m_axis_tvalid(m_axis_tvalid), .m_axis_tready(m_axis_tready),
            .m_axis_tlast(m_axis_tlast));
    end
endgenerate

(* keep *) wire [CORE_LATENCY-1:0] probe_stage_valid;
`include "shell_probes.svh"
wire [ADDRESS_BITS+1:0] taken_count, emitted_count;

shell_handshake #(.DEPTH(DEPTH), .LATENCY(CORE_LATENCY), .IN_WIDTH(65 + TUSER_WIDTH),
                  .OUT_WIDTH(194))
handshake (
    .clk(clk), .rst(rst),
    .s_tvalid(s_axis_tvalid), .s_tready(s_axis_tready),
    .s_payload({s_axis_tlast, s_axis_tuser, s_axis_tdata}),
    .m_tvalid(m_axis_tvalid), .m_tready(m_axis_tready),
    .m_payload({m_axis_tlast, m_axis_tuser, m_axis_tdata}),
    .stage_valid(probe_stage_valid), `SHELL_PROBE_PORTS
    .taken_count(taken_count), .emitted_count(emitted_count));

initial assume(rst);
// the run is not vacuous: beats enter and wait while the sink stalls, a reset comes with beats
// inside, and a beat leaves after the whole datapath (a cover about 300 cycles deep, 35 s for the
// block). The FIFO full stays the shell's own proofs' cover: here it lies DEPTH + LATENCY (about
// 800) cycles from reset, and the search took 3 s a step by step 413
always @(*)
    cover(!rst && probe_outstanding >= (ADDRESS_BITS + 1)'(3) && !m_axis_tready);
always @(posedge clk)
    cover(rst && probe_outstanding >= (ADDRESS_BITS + 1)'(2));
always @(*)
    cover(!rst && emitted_count != 0);

endmodule
