// axis_delay_line: a delay line (dut/rtl/delay_line.v) as the datapaths use it, beside valid
// bits in registers of their own, made a stream block so that a delay line proof's
// counterexample replays through the environment: the line's ce is the sink's ready (the
// proof's free ce, cycle for cycle), and a value leaves with its valid bit DEPTH cycles of ce
// after it entered. s_axis_tready is m_axis_tready: a stalled sink stops the line and its valid
// bits alike, so a beat offered is held. Test-only RTL.
`resetall
`timescale 1ns / 1ps
`default_nettype none

module axis_delay_line #(
    parameter integer WIDTH = 32,
    parameter integer DEPTH = 5,          // cycles of ce, >= 2
    parameter integer RAM_MIN_DEPTH = 8  // the line's: from this depth on, a circular buffer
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

wire ce = m_axis_tready;
assign s_axis_tready = ce;

reg [DEPTH-1:0] valid_q;
always @(posedge clk)
    if (rst)
        valid_q <= {DEPTH{1'b0}};
    else if (ce)
        valid_q <= {valid_q[DEPTH-2:0], s_axis_tvalid};
assign m_axis_tvalid = valid_q[DEPTH-1];

delay_line #(.WIDTH(WIDTH), .DEPTH(DEPTH), .RAM_MIN_DEPTH(RAM_MIN_DEPTH)) line (
    .clk(clk), .ce(ce), .in_data(s_axis_tdata), .out_data(m_axis_tdata));

endmodule

`resetall
