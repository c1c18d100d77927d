// axis_skid_buffer: a registered-ready input boundary (axis_sobol's command input).
// s_axis_tready is a register (!skid_valid), so no combinational path runs from downstream's
// ready back upstream. A beat offered while downstream is stalled is taken into the skid
// register and handed on first once downstream moves; otherwise data passes straight through,
// so the buffer adds no latency (ZipCPU's skidbuffer without the output register). Data: WIDTH
// bits, any format, unchanged. Latency 0 cycles when not stalled.
`resetall
`timescale 1ns / 1ps
`default_nettype none

module axis_skid_buffer #(
    parameter integer WIDTH = 64  // bits of tdata (with any tuser and tlast packed in)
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

reg             skid_valid;
reg [WIDTH-1:0] skid_data;

assign s_axis_tready = !skid_valid;
assign m_axis_tvalid = s_axis_tvalid || skid_valid;
assign m_axis_tdata = skid_valid ? skid_data : s_axis_tdata;

always @(posedge clk) begin
    if (rst)
        skid_valid <= 1'b0;
    else if (s_axis_tvalid && s_axis_tready && !m_axis_tready)
        skid_valid <= 1'b1;  // taken from upstream while downstream holds: keep it
    else if (m_axis_tready)
        skid_valid <= 1'b0;
end

// the datapath register needs no reset: it is read only while skid_valid
always @(posedge clk)
    if (s_axis_tready)
        skid_data <= s_axis_tdata;

endmodule

`resetall
