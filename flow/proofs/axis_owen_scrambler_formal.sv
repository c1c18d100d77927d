// axis_owen_scrambler's handshake, proven with its datapath abstracted (datapath_stubs.sv: the
// scramble's outputs free): the shell's credits and FIFO count as wired in this top
// (shell_handshake.sv), and both ports' AXI-Stream source rules, with every bus of each port
// (tdata, tlast) its payload.
`default_nettype none

module axis_owen_scrambler_formal (
    input wire        clk,
    input wire        rst,
    input wire [63:0] s_axis_tdata,
    input wire        s_axis_tvalid,
    input wire        s_axis_tlast,
    input wire        m_axis_tready
);

`include "sampler_latency.vh"
`include "sampler_shell.vh"
localparam integer DEPTH = shell_fifo_depth(LAINE_KARRAS_LATENCY);
localparam integer ADDRESS_BITS = $clog2(DEPTH);

wire        s_axis_tready;
wire [31:0] m_axis_tdata;
wire        m_axis_tvalid;
wire        m_axis_tlast;

axis_owen_scrambler dut (
    .clk(clk), .rst(rst),
    .s_axis_tdata(s_axis_tdata), .s_axis_tvalid(s_axis_tvalid), .s_axis_tready(s_axis_tready),
    .s_axis_tlast(s_axis_tlast),
    .m_axis_tdata(m_axis_tdata), .m_axis_tvalid(m_axis_tvalid), .m_axis_tready(m_axis_tready),
    .m_axis_tlast(m_axis_tlast));

(* keep *) wire [LAINE_KARRAS_LATENCY-1:0] probe_stage_valid;
`include "shell_probes.svh"
wire [ADDRESS_BITS+1:0] taken_count, emitted_count;

shell_handshake #(.DEPTH(DEPTH), .LATENCY(LAINE_KARRAS_LATENCY), .IN_WIDTH(65), .OUT_WIDTH(33))
handshake (
    .clk(clk), .rst(rst),
    .s_tvalid(s_axis_tvalid), .s_tready(s_axis_tready), .s_payload({s_axis_tlast, s_axis_tdata}),
    .m_tvalid(m_axis_tvalid), .m_tready(m_axis_tready), .m_payload({m_axis_tlast, m_axis_tdata}),
    .stage_valid(probe_stage_valid), `SHELL_PROBE_PORTS
    .taken_count(taken_count), .emitted_count(emitted_count));

initial assume(rst);
`ifdef OBSERVABLE_ONLY
// a counterexample to replay starts from a reset the sink is ready in, which clears whatever
// the registers powered up with: simulation cannot give them the solver's initial values
initial assume(m_axis_tready);
`endif
always @(*)
    cover(!rst && probe_outstanding == (ADDRESS_BITS + 1)'(DEPTH));  // every credit spent

endmodule
