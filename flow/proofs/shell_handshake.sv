// shell_handshake: the invariants of axis_pipeline_shell's credits and FIFO count, for a formal
// top that instantiates the shell (alone, or inside a wrapper): outstanding = taken - handed
// over, never above DEPTH; s_axis_tready exactly when a credit is free; outstanding = the
// datapath's valid bits + the FIFO's count (placed + unfetched) + the output register; the count
// never above DEPTH, the fetch address the read address plus the placed entries and the write
// address the fetch address plus the unfetched ones; each of the placed entries in exactly one
// of its slot, the landing register and the RAM's read, and no other there. Both ports'
// AXI-Stream source rules come with it (the input's assumed, the output's asserted). The shell's
// state comes in through the formal top's probe wires; taken and handed over count outside
// reset only.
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
    input wire [$clog2(DEPTH):0]     unfetched,
    input wire                       none_unfetched,
    input wire [2:0]                 placed,
    input wire [$clog2(DEPTH)-1:0]   write_address,
    input wire [$clog2(DEPTH)-1:0]   fetch_address,
    input wire [$clog2(DEPTH)-1:0]   read_address,
    input wire [3:0]                 slot_valid,
    input wire                       fetched_valid,
    input wire [1:0]                 fetched_slot,
    input wire                       landing_valid,
    input wire [1:0]                 landing_slot,
    // the FIFO's count: the entries between the read and the write address
    output wire [$clog2(DEPTH):0]    stored,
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

localparam integer HEAD_SLOTS = 4;  // axis_pipeline_shell's
wire [ADDRESS_BITS+1:0] stored_wide = {1'b0, unfetched} + (ADDRESS_BITS + 2)'(placed);
assign stored = stored_wide[ADDRESS_BITS:0];
// the addresses the counts give, modulo DEPTH (declared widths: the sums wrap as the addresses)
wire [ADDRESS_BITS-1:0] placed_span = ADDRESS_BITS'(placed);
wire [ADDRESS_BITS-1:0] fetch_address_expected = read_address + placed_span;
wire [ADDRESS_BITS-1:0] write_address_expected = fetch_address + unfetched[ADDRESS_BITS-1:0];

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
integer j;
reg [2:0] here;  // the places slot j's entry is in
reg [1:0] position;  // slot j's place in the queue's window, from its head
always @(*) begin
    j = 0;  // every variable assigned on every path: no latch
    here = 3'd0;
    position = 2'd0;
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
        assert(stored_wide <= (ADDRESS_BITS + 2)'(DEPTH));  // and so the count never wraps
        assert(placed <= 3'(HEAD_SLOTS));
        assert(none_unfetched == (unfetched == {(ADDRESS_BITS + 1){1'b0}}));
        assert(fetch_address == fetch_address_expected);
        assert(write_address == write_address_expected);
        // slot j holds window position (j - read_address) mod HEAD_SLOTS
        for (j = 0; j < HEAD_SLOTS; j = j + 1) begin
            position = 2'(j) - read_address[1:0];
            here = 3'(slot_valid[j]) + 3'(fetched_valid && fetched_slot == 2'(j))
                   + 3'(landing_valid && landing_slot == 2'(j));
            assert(here == ((3'(position) < placed) ? 3'd1 : 3'd0));
        end
`endif
    end
end

endmodule
