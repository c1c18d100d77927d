// axis_source_rules: the rules an AXI4-Stream source keeps, for one port (ZipCPU's
// faxis_master, written anew). ASSUME = 0 asserts them of a design's output; ASSUME = 1 assumes
// them of the environment driving a design's input, so a proof covers every source that keeps
// them. The rules (reset synchronous and active high):
//   hold: a beat offered and not taken is offered again, tvalid and every payload bit
//     unchanged, unless a reset comes between;
//   quiet after reset: tvalid is low in every cycle after a reset cycle (the second cycle of a
//     reset on, and the first cycle after it). Only asserted: the environment may offer beats
//     in reset, which a design must then drop, so assuming it would make the proof weaker.
// Yosys reads it with read -formal; it has no bind, so a formal top instantiates it beside the
// design (flow/proofs/*_formal.sv).
`default_nettype none

module axis_source_rules #(
    parameter integer WIDTH = 8,  // payload bits (tdata, tuser and tlast packed together)
    parameter integer ASSUME = 0
) (
    input wire             clk,
    input wire             rst,
    input wire             tvalid,
    input wire             tready,
    input wire [WIDTH-1:0] payload
);

reg past_valid = 1'b0;  // the registers below hold the previous cycle from the second on
reg past_rst, past_waiting;
reg [WIDTH-1:0] past_payload;
always @(posedge clk) begin
    past_valid <= 1'b1;
    past_rst <= rst;
    past_waiting <= tvalid && !tready;
    past_payload <= payload;
end

wire held = past_valid && !past_rst && !rst && past_waiting;

generate
    if (ASSUME) begin : environment
        always @(*)
            if (held)
                assume(tvalid && payload == past_payload);
    end else begin : design
        always @(*) begin
            if (held)
                assert(tvalid && payload == past_payload);
            if (past_valid && past_rst)
                assert(!tvalid);
        end
    end
endgenerate

endmodule
