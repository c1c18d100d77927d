// axis_sobol: the paper's incremental Sobol generator (Eq. 3), x_n = x_(n-1) ^ v_ctz(n), one
// two-dimensional point per clock. That recurrence visits sobol(n ^ (n >> 1)): Gray-code
// order, not natural order (every power-of-two prefix is the same point set; ALGORITHMS.md
// section 1). A command beat s_axis_tdata = {count, start} streams points n = start ..
// start + count - 1 as m_axis_tdata = {x1, x0} (unsigned Q0.32), tlast on the last; the first
// point comes from random access (Eq. 2) of gray(start). A command with count = 0 emits
// nothing. Index 2^32 - 1 is followed by index 0 (ctz(0) is taken as 31). The next command
// leaves the input skid buffer (s_axis_tready is a register) in the cycle the last point
// leaves, so back-to-back streams have no bubble. The next point's direction is selected by
// the lowest clear bit of the current index (ctz(n + 1) is the count of n's trailing ones), so
// no increment sits before the selection, and tlast is a register: neither a carry chain nor a
// 32-bit compare lies on the path into the point registers (rule 2 of docs/design.md).
`resetall
`timescale 1ns / 1ps
`default_nettype none

module axis_sobol (
    input  wire        clk,
    input  wire        rst,

    input  wire [63:0] s_axis_tdata,
    input  wire        s_axis_tvalid,
    output wire        s_axis_tready,

    output wire [63:0] m_axis_tdata,
    output reg         m_axis_tvalid,
    input  wire        m_axis_tready,
    output wire        m_axis_tlast
);

`include "sobol_directions.vh"

// ctz(index + 1) as a one-hot: index's lowest clear bit, or bit 31 where index + 1 wraps to 0;
// Eq. 2 of a one-hot index is the one direction number it selects
function [31:0] next_direction_one_hot(input [31:0] index);
    integer k;
    begin
        next_direction_one_hot = 32'd0;
        for (k = 0; k < 32; k = k + 1)
            if (!index[k] && (index & ((32'd1 << k) - 32'd1)) == ((32'd1 << k) - 32'd1))
                next_direction_one_hot[k] = 1'b1;
        if (&index)
            next_direction_one_hot[31] = 1'b1;
    end
endfunction

reg [31:0] x0_q, x1_q;     // point of index_q
reg [31:0] index_q;
reg [31:0] remaining_q;    // points still to send, including the current one
reg last_point_q;          // remaining_q == 1

wire point_taken = m_axis_tvalid && m_axis_tready;
wire command_ready = !m_axis_tvalid || (point_taken && last_point_q);

wire [63:0] command;
wire command_valid;
axis_skid_buffer #(.WIDTH(64)) input_skid (
    .clk(clk),
    .rst(rst),
    .s_axis_tdata(s_axis_tdata),
    .s_axis_tvalid(s_axis_tvalid),
    .s_axis_tready(s_axis_tready),
    .m_axis_tdata(command),
    .m_axis_tvalid(command_valid),
    .m_axis_tready(command_ready)
);
wire command_taken = command_valid && command_ready;

wire [31:0] command_start = command[31:0];
wire [31:0] command_count = command[63:32];
wire [31:0] command_gray = command_start ^ (command_start >> 1);

wire [31:0] next_direction = next_direction_one_hot(index_q);

always @(posedge clk) begin
    if (command_taken) begin
        x0_q <= sobol_point(0, command_gray);
        x1_q <= sobol_point(1, command_gray);
        index_q <= command_start;
        remaining_q <= command_count;
        last_point_q <= (command_count == 32'd1);
    end else if (point_taken) begin
        x0_q <= x0_q ^ sobol_point(0, next_direction);
        x1_q <= x1_q ^ sobol_point(1, next_direction);
        index_q <= index_q + 32'd1;
        remaining_q <= remaining_q - 32'd1;
        last_point_q <= (remaining_q == 32'd2);
    end
    if (rst)
        m_axis_tvalid <= 1'b0;
    else if (command_taken)
        m_axis_tvalid <= (command_count != 32'd0);
    else if (point_taken && last_point_q)
        m_axis_tvalid <= 1'b0;
end

assign m_axis_tdata = {x1_q, x0_q};
assign m_axis_tlast = last_point_q;

endmodule

`resetall
