// held_beat_shim: this project's axis_owen_scrambler with one AXI4-Stream rule broken on
// purpose, for the proofs that the profile checks see it (tests/test_profiles.py): a response
// the sink stalled on changes in the next cycle, its lowest bit flipped, or (UNKNOWN_WHEN_STALLED)
// every bit X, which a four-state simulator shows.
`resetall
`timescale 1ns / 1ps
`default_nettype none

module held_beat_shim #(
    parameter integer UNKNOWN_WHEN_STALLED = 0  // 1: X on tdata instead of a flipped bit
) (
    input  wire        clk,
    input  wire        rst,
    input  wire [63:0] s_axis_tdata,
    input  wire        s_axis_tvalid,
    output wire        s_axis_tready,
    input  wire        s_axis_tlast,
    output wire [31:0] m_axis_tdata,
    output wire        m_axis_tvalid,
    input  wire        m_axis_tready,
    output wire        m_axis_tlast
);

wire [31:0] scrambled;
reg stalled;

axis_owen_scrambler scrambler (
    .clk(clk), .rst(rst),
    .s_axis_tdata(s_axis_tdata), .s_axis_tvalid(s_axis_tvalid), .s_axis_tready(s_axis_tready),
    .s_axis_tlast(s_axis_tlast),
    .m_axis_tdata(scrambled), .m_axis_tvalid(m_axis_tvalid), .m_axis_tready(m_axis_tready),
    .m_axis_tlast(m_axis_tlast)
);

always @(posedge clk) begin
    stalled <= !rst && m_axis_tvalid && !m_axis_tready;
end

assign m_axis_tdata = !stalled ? scrambled
                    : UNKNOWN_WHEN_STALLED != 0 ? 32'bx : scrambled ^ 32'd1;

endmodule

`resetall
