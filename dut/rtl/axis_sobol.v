// axis_sobol: the paper's incremental Sobol generator (Eq. 3), x_n = x_(n-1) ^ v_ctz(n), one
// two-dimensional point per clock. That recurrence visits sobol(n ^ (n >> 1)): Gray-code
// order, not natural order (every power-of-two prefix is the same point set; ALGORITHMS.md
// section 1). A command beat s_axis_tdata = {count, start} streams points n = start ..
// start + count - 1 as m_axis_tdata = {x1, x0} (unsigned Q0.32), tlast on the last; the first
// point comes from random access (Eq. 2) of gray(start). A command with count = 0 emits
// nothing. Index 2^32 - 1 is followed by index 0 (ctz(0) is taken as 31). The next command
// leaves the input skid buffer (s_axis_tready is a register) in the cycle the last point
// leaves, so back-to-back streams have no bubble.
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

function [4:0] trailing_zeros(input [31:0] value);
    integer i;
    begin
        trailing_zeros = 5'd31;
        for (i = 31; i >= 0; i = i - 1)
            if (value[i])
                trailing_zeros = i[4:0];
    end
endfunction

function [31:0] direction_table(input integer dim, input [4:0] k);
    integer i;
    begin
        direction_table = 32'd0;
        for (i = 0; i < 32; i = i + 1)
            if (k == i[4:0])
                direction_table = sobol_direction(dim, i);
    end
endfunction

reg [31:0] x0_q, x1_q;     // point of index_q
reg [31:0] index_q;
reg [31:0] remaining_q;    // points still to send, including the current one

wire last_point = (remaining_q == 32'd1);
wire point_taken = m_axis_tvalid && m_axis_tready;
wire command_ready = !m_axis_tvalid || (point_taken && last_point);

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

wire [31:0] next_index = index_q + 32'd1;
wire [4:0] next_direction = trailing_zeros(next_index);

always @(posedge clk) begin
    if (command_taken) begin
        x0_q <= sobol_point(0, command_gray);
        x1_q <= sobol_point(1, command_gray);
        index_q <= command_start;
        remaining_q <= command_count;
    end else if (point_taken) begin
        x0_q <= x0_q ^ direction_table(0, next_direction);
        x1_q <= x1_q ^ direction_table(1, next_direction);
        index_q <= next_index;
        remaining_q <= remaining_q - 32'd1;
    end
    if (rst)
        m_axis_tvalid <= 1'b0;
    else if (command_taken)
        m_axis_tvalid <= (command_count != 32'd0);
    else if (point_taken && last_point)
        m_axis_tvalid <= 1'b0;
end

assign m_axis_tdata = {x1_q, x0_q};
assign m_axis_tlast = last_point;

endmodule

`resetall
