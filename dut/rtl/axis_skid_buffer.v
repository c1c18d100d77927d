// axis_skid_buffer: the input boundary of every clock-enabled pipeline. s_axis_tready is a
// register (!skid_valid), so no combinational path runs from a pipeline's m_axis_tready back to
// its upstream. A beat offered while the pipeline is stalled is taken into the skid register
// and handed on first once the pipeline moves; otherwise data passes straight through, so the
// buffer adds no latency (ZipCPU's skidbuffer without the output register). Data: WIDTH bits,
// any format, unchanged. Latency 0 cycles when not stalled.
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

`include "sampler_faults.vh"

reg             skid_valid;
reg [WIDTH-1:0] skid_data;
`ifdef SAMPLER_FAULTS
// fault sites only (tests/test_faults.py): the skid held a beat last cycle; a cycle counter
reg             skid_was_valid;
reg [5:0]       fault_cycle;

always @(posedge clk) begin
    skid_was_valid <= skid_valid;
    fault_cycle <= rst ? 6'd0 : fault_cycle + 6'd1;
end
`else
wire            skid_was_valid = 1'b0;
wire [5:0]      fault_cycle = 6'd0;
`endif

assign s_axis_tready = (!skid_valid
                        && !(`FAULT(`FAULT_SKID_EXTRA_STALL) && skid_was_valid)
                        && !(`FAULT(`FAULT_II_BUBBLE) && &fault_cycle)
                        && !(`FAULT(`FAULT_COMBINATIONAL_READY) && !m_axis_tready))
                       || `FAULT(`FAULT_SKID_ALWAYS_READY);
// a fault that lowers s_axis_tready while the skid is empty also stops the pass-through, so that
// it delays beats instead of duplicating them (without faults a beat always passes)
wire pass_through = s_axis_tready || !(`FAULT(`FAULT_SKID_EXTRA_STALL) || `FAULT(`FAULT_II_BUBBLE)
                                       || `FAULT(`FAULT_COMBINATIONAL_READY));
assign m_axis_tvalid = (s_axis_tvalid && pass_through) || skid_valid;
assign m_axis_tdata = skid_valid ? skid_data : s_axis_tdata;

always @(posedge clk) begin
    if (rst && !(`FAULT(`FAULT_SKID_RESET_PRIORITY) && s_axis_tvalid && !m_axis_tready))
        skid_valid <= 1'b0;
    else if (s_axis_tvalid && s_axis_tready && !m_axis_tready)
        skid_valid <= 1'b1;  // taken from upstream while the pipeline holds: keep it
    else if (m_axis_tready)
        skid_valid <= 1'b0;
end

// the datapath register needs no reset: it is read only while skid_valid
always @(posedge clk)
    if (s_axis_tready)
        skid_data <= s_axis_tdata;

endmodule

`resetall
