// shell_handshake: the invariants of axis_pipeline_shell's credits and FIFO count, for a formal
// top that instantiates the shell (alone, or inside a wrapper): outstanding = taken - handed
// over, never above DEPTH; s_axis_tready exactly when a credit is free; outstanding = the
// datapath's valid bits + the FIFO's count + the output register; the count never above DEPTH
// and the write address the read address plus the count. Both ports' AXI-Stream source rules
// come with it (the input's assumed, the output's asserted). The shell's state comes in
// through the formal top's probe wires; taken and handed over count outside reset only.
`default_nettype none

module shell_handshake #(
    parameter integer DEPTH = 4,
    parameter integer LATENCY = 1,
    parameter integer IN_WIDTH = 1,   // the input's payload bits (every bus packed)
    parameter integer OUT_WIDTH = 1   // the output's
) (
    input wire                       clk,
    input wire                       rst,
    input wire                       s_tvalid,
    input wire                       s_tready,
    input wire [IN_WIDTH-1:0]        s_payload,
    input wire                       m_tvalid,
    input wire                       m_tready,
    input wire [OUT_WIDTH-1:0]       m_payload,
    input wire [LATENCY-1:0]         stage_valid,
    input wire [$clog2(DEPTH):0]     outstanding,
    input wire [$clog2(DEPTH):0]     stored,
    input wire [$clog2(DEPTH)-1:0]   write_address,
    input wire [$clog2(DEPTH)-1:0]   read_address,
    // beats taken and handed over since the last reset, modulo 2^(log2(DEPTH) + 2)
    output reg [$clog2(DEPTH)+1:0]   taken_count,
    output reg [$clog2(DEPTH)+1:0]   emitted_count
);

localparam integer ADDRESS_BITS = $clog2(DEPTH);
localparam integer COUNT_BITS = ADDRESS_BITS + 2;  // counts modulo more than DEPTH apart

axis_source_rules #(.WIDTH(IN_WIDTH), .ASSUME(1)) input_rules (
    .clk(clk), .rst(rst), .tvalid(s_tvalid), .tready(s_tready), .payload(s_payload));
axis_source_rules #(.WIDTH(OUT_WIDTH), .ASSUME(0)) output_rules (
    .clk(clk), .rst(rst), .tvalid(m_tvalid), .tready(m_tready), .payload(m_payload));

reg past_valid = 1'b0;
always @(posedge clk)
    past_valid <= 1'b1;

always @(posedge clk)
    if (rst) begin
        taken_count <= {COUNT_BITS{1'b0}};
        emitted_count <= {COUNT_BITS{1'b0}};
    end else begin
        taken_count <= taken_count + COUNT_BITS'(s_tvalid && s_tready);
        emitted_count <= emitted_count + COUNT_BITS'(m_tvalid && m_tready);
    end

// the read address plus the count, modulo DEPTH
wire [ADDRESS_BITS-1:0] write_address_expected = read_address + stored[ADDRESS_BITS-1:0];

// The beats inside the datapath, counted by one register per stage: prefix k holds how many of
// stage_valid[k-1:0] are set, the count one stage back a cycle ago plus what entered. Each is
// asserted to be the one before it plus its own stage's bit, a fact every step keeps locally;
// the sum of all LATENCY bits at once is a counting argument SAT solvers cannot make at the
// hundreds of stages of the GGX tops (the induction step did not finish in 10 minutes).
wire entering = s_tvalid && s_tready && !rst;
wire [ADDRESS_BITS:0] prefix [0:LATENCY];
assign prefix[0] = {(ADDRESS_BITS + 1){1'b0}};
genvar stage;
generate
    for (stage = 1; stage <= LATENCY; stage = stage + 1) begin : counted
        reg [ADDRESS_BITS:0] count = {(ADDRESS_BITS + 1){1'b0}};
        always @(posedge clk)
            count <= rst ? {(ADDRESS_BITS + 1){1'b0}}
                         : prefix[stage - 1] + (ADDRESS_BITS + 1)'(entering);
        assign prefix[stage] = count;
`ifndef OBSERVABLE_ONLY
        always @(*)
            if (past_valid && !rst)
                assert(prefix[stage] == prefix[stage - 1]
                                        + (ADDRESS_BITS + 1)'(stage_valid[stage - 1]));
`endif
    end
endgenerate
wire [ADDRESS_BITS:0] in_datapath = prefix[LATENCY];
always @(*) begin
    if (past_valid && !rst) begin
        // what the ports show: never more than DEPTH beats inside, and s_tready exactly when
        // fewer are
        assert(taken_count - emitted_count <= COUNT_BITS'(DEPTH));
        assert(s_tready == (taken_count - emitted_count < COUNT_BITS'(DEPTH)));
`ifndef OBSERVABLE_ONLY
        // what the shell holds, for the induction to close (a counterexample to replay in
        // simulation leaves them out: it must fail at the ports)
        assert(COUNT_BITS'(outstanding) == taken_count - emitted_count);
        assert(outstanding == in_datapath + stored + (ADDRESS_BITS + 1)'(m_tvalid));
        assert(stored <= (ADDRESS_BITS + 1)'(DEPTH));
        assert(write_address == write_address_expected);
`endif
    end
end

endmodule
