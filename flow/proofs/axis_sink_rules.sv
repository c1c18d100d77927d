// axis_sink_rules: what an AXI4-Stream sink may promise beyond the protocol, for one port:
// that it refuses no offered beat for more than MAX_STALL cycles in a row. ASSUME = 1 assumes it
// of the environment taking a design's output (a fair sink, so a proof can say a design's
// input is not refused forever); ASSUME = 0 asserts it of a design's input, given a fair
// environment downstream. Outside reset only: in reset a design may hold tready low.
`default_nettype none

module axis_sink_rules #(
    parameter integer MAX_STALL = 4,  // cycles a valid beat may wait on tready
    parameter integer ASSUME = 0
) (
    input wire clk,
    input wire rst,
    input wire tvalid,
    input wire tready
);

localparam integer COUNT_BITS = $clog2(MAX_STALL + 2);

reg [COUNT_BITS-1:0] waited = {COUNT_BITS{1'b0}};  // cycles the offered beat has waited
always @(posedge clk)
    if (rst || !tvalid || tready)
        waited <= {COUNT_BITS{1'b0}};
    else
        waited <= waited + 1'b1;

wire refused_too_long = !rst && tvalid && !tready && waited >= COUNT_BITS'(MAX_STALL);

generate
    if (ASSUME) begin : environment
        always @(*)
            assume(!refused_too_long);
    end else begin : design
        always @(*)
            assert(!refused_too_long);
    end
endgenerate

endmodule
