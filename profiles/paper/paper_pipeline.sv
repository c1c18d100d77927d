// paper_pipeline: the integrated core as the paper's pipeline describes it, for test only:
// axis_sobol -> axis_owen_scrambler -> axis_ggx_vndf, one clock and one active-low reset for
// every port, the ids, view and roughness passed to the blocks that read them. Nothing is
// added between the blocks: what the chain does is what the paper's blocks do together.
`timescale 1ns / 1ps
`default_nettype none

module paper_pipeline (
    input  wire        clk,
    input  wire        rst_n,
    input  wire [31:0] pixel_id,
    input  wire [31:0] sample_id,
    input  wire [31:0] view_x,
    input  wire [31:0] view_y,
    input  wire [31:0] view_z,
    input  wire [31:0] alpha,
    output wire [95:0] m_axis_tdata,
    output wire        m_axis_tvalid,
    input  wire        m_axis_tready
);

wire [63:0] sobol_tdata;
wire        sobol_tvalid;
wire        sobol_tready;
wire [63:0] scrambled_tdata;
wire        scrambled_tvalid;
wire        scrambled_tready;
/* verilator lint_off UNUSEDSIGNAL */
wire        sobol_tlast, scrambled_tlast, m_axis_tlast;
wire [7:0]  sobol_tstrb, scrambled_tstrb;
wire [11:0] m_axis_tstrb;
wire        unused_tready;
/* verilator lint_on UNUSEDSIGNAL */

axis_sobol sobol (
    .s00_axis_aclk(clk), .s00_axis_aresetn(rst_n), .s00_axis_tlast(1'b0),
    .s00_axis_tvalid(1'b0), .s00_axis_tdata(32'd0), .s00_axis_tstrb(4'hF),
    .s00_axis_tready(unused_tready),
    .m00_axis_aclk(clk), .m00_axis_aresetn(rst_n), .m00_axis_tready(sobol_tready),
    .m00_axis_tvalid(sobol_tvalid), .m00_axis_tlast(sobol_tlast), .m00_axis_tdata(sobol_tdata),
    .m00_axis_tstrb(sobol_tstrb)
);

axis_owen_scrambler scrambler (
    .s00_axis_aclk(clk), .s00_axis_aresetn(rst_n), .s00_axis_tlast(sobol_tlast),
    .s00_axis_tvalid(sobol_tvalid), .s00_axis_tdata(sobol_tdata), .s00_axis_tstrb(sobol_tstrb),
    .s00_axis_tready(sobol_tready),
    .m00_axis_aclk(clk), .m00_axis_aresetn(rst_n), .m00_axis_tready(scrambled_tready),
    .m00_axis_tvalid(scrambled_tvalid), .m00_axis_tlast(scrambled_tlast),
    .m00_axis_tdata(scrambled_tdata), .m00_axis_tstrb(scrambled_tstrb),
    .pixel_id(pixel_id), .sample_id(sample_id), .sample_index(32'd0)
);

axis_ggx_vndf vndf (
    .s00_axis_aclk(clk), .s00_axis_aresetn(rst_n), .s00_axis_tlast(scrambled_tlast),
    .s00_axis_tvalid(scrambled_tvalid), .s00_axis_tdata(scrambled_tdata),
    .s00_axis_tstrb(scrambled_tstrb), .s00_axis_tready(scrambled_tready),
    .m00_axis_aclk(clk), .m00_axis_aresetn(rst_n), .m00_axis_tready(m_axis_tready),
    .m00_axis_tvalid(m_axis_tvalid), .m00_axis_tlast(m_axis_tlast),
    .m00_axis_tdata(m_axis_tdata), .m00_axis_tstrb(m_axis_tstrb),
    .view_x(view_x), .view_y(view_y), .view_z(view_z), .alpha(alpha)
);

endmodule

`default_nettype wire
