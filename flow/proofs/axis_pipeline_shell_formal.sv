// The pipeline shell, proven with its output FIFO and credits. Its datapath is a shift register
// of the requests, LATENCY stages loading every cycle as the wrappers' datapaths do (the shell
// never reads a payload, so the datapath's arithmetic is beside the point). Each request
// offered outside reset carries its sequence number since the last reset: the shell moves
// payloads without reading them, so the numbers stand for any data (data independence), and a
// response lost, repeated, reordered or left over from before a reset shows as a wrong number.
// Proven by k-induction with the invariants of its state (read through probe wires, connected
// by flow/formal.py after flattening):
//   credits and the FIFO's count (shell_handshake.sv): no bubble, no beat without a credit, no
//     overflow;
//   order: the output register, every FIFO entry from the read address on (in the RAM, and
//     each placed one in its slot, the landing register or the RAM's read) and every valid
//     datapath stage from the oldest hold the consecutive numbers after those handed over;
//   both ports keep the AXI-Stream source rules (the input's assumed, the output's asserted).
// Reset may come in any cycle for any length: after it nothing from before leaves.
`default_nettype none

module axis_pipeline_shell_formal #(
    parameter integer LATENCY = 1,
    parameter integer DEPTH = 4
) (
    input wire                                clk,
    input wire                                rst,
    input wire [$clog2(DEPTH)+1:0]            s_axis_tdata,
    input wire                                s_axis_tvalid,
    input wire                                m_axis_tready
);

localparam integer ADDRESS_BITS = $clog2(DEPTH);
localparam integer W = ADDRESS_BITS + 2;  // sequence numbers: more than DEPTH apart never meet

wire         s_axis_tready;
wire [W-1:0] request;
wire [LATENCY-1:0] stage_valid;
wire [W-1:0] response;
wire         response_valid;
wire [W-1:0] m_axis_tdata;
wire         m_axis_tvalid;

axis_pipeline_shell #(.WIDTH(W), .OUT_WIDTH(W), .LATENCY(LATENCY), .DEPTH(DEPTH)) dut (
    .clk(clk), .rst(rst),
    .s_axis_tdata(s_axis_tdata), .s_axis_tvalid(s_axis_tvalid), .s_axis_tready(s_axis_tready),
    .request(request), .stage_valid(stage_valid), .response(response),
    .response_valid(response_valid),
    .m_axis_tdata(m_axis_tdata), .m_axis_tvalid(m_axis_tvalid), .m_axis_tready(m_axis_tready)
);

reg [LATENCY*W-1:0] pipe;  // stage k's payload at [k*W +: W]
generate
    if (LATENCY == 1) begin : single
        always @(posedge clk)
            pipe <= request;
    end else begin : shift
        always @(posedge clk)
            pipe <= {pipe[(LATENCY-1)*W-1:0], request};
    end
endgenerate
assign response = pipe[(LATENCY-1)*W +: W];
assign response_valid = stage_valid[LATENCY-1];

`include "shell_probes.svh"
(* keep *) wire [DEPTH*W-1:0]      probe_entries;  // entry k at [k*W +: W]
(* keep *) wire [4*W-1:0]          probe_slots;    // slot j at [j*W +: W]
(* keep *) wire [W-1:0]            probe_fetched, probe_landing;

// the credits, the FIFO's count and both ports' source rules; the beats counted since reset
wire [W-1:0] taken_count, emitted_count;
shell_handshake #(.DEPTH(DEPTH), .LATENCY(LATENCY), .IN_WIDTH(W), .OUT_WIDTH(W)) handshake (
    .clk(clk), .rst(rst),
    .s_tvalid(s_axis_tvalid), .s_tready(s_axis_tready), .s_payload(s_axis_tdata),
    .m_tvalid(m_axis_tvalid), .m_tready(m_axis_tready), .m_payload(m_axis_tdata),
    .stage_valid(stage_valid), `SHELL_PROBE_PORTS
    .taken_count(taken_count), .emitted_count(emitted_count));

reg past_valid = 1'b0;
reg past_rst, past_waiting_out, past_emitted, past_waiting_in;
always @(posedge clk) begin
    past_valid <= 1'b1;
    past_rst <= rst;
    past_waiting_out <= m_axis_tvalid && !m_axis_tready;
    past_emitted <= emitted;
    past_waiting_in <= s_axis_tvalid && !s_axis_tready;
end
initial assume(rst);

wire taken = s_axis_tvalid && s_axis_tready && !rst;
wire emitted = m_axis_tvalid && m_axis_tready && !rst;

integer k;
reg [W-1:0] next_number;
reg [1:0] slot;
always @(*) begin
    k = 0;  // every variable assigned on every path: no latch
    slot = 2'd0;
    if (s_axis_tvalid && !rst)
        assume(s_axis_tdata == taken_count);
    next_number = emitted_count + W'(m_axis_tvalid);
    if (past_valid && !rst) begin
        if (m_axis_tvalid)
            assert(m_axis_tdata == emitted_count);
`ifndef OBSERVABLE_ONLY
        // the order inside, for the induction to close (a counterexample to replay in
        // simulation leaves it out: it must fail at the ports)
        for (k = 0; k < DEPTH; k = k + 1)
            if ((ADDRESS_BITS + 1)'(k) < probe_stored)
                assert(probe_entries[ADDRESS_BITS'(probe_read_address + ADDRESS_BITS'(k)) * W +: W]
                       == next_number + W'(k));
        // the placed entries, wherever each is: its slot, the landing register, the RAM's read
        for (k = 0; k < 4; k = k + 1)
            if (3'(k) < probe_placed) begin
                slot = 2'(probe_read_address) + 2'(k);
                if (probe_slot_valid[slot])
                    assert(probe_slots[slot * W +: W] == next_number + W'(k));
                if (probe_landing_valid && probe_landing_slot == slot)
                    assert(probe_landing == next_number + W'(k));
                if (probe_fetched_valid && probe_fetched_slot == slot)
                    assert(probe_fetched == next_number + W'(k));
            end
        next_number = next_number + W'(probe_stored);
        for (k = LATENCY - 1; k >= 0; k = k - 1)
            if (stage_valid[k]) begin
                assert(pipe[k*W +: W] == next_number);
                next_number = next_number + 1'b1;
            end
`endif
    end
end

always @(posedge clk)
    if (past_valid) begin
        // every credit spent, the FIFO at its most (DEPTH - 1: the output register holds one)
        cover(!rst && probe_outstanding == (ADDRESS_BITS + 1)'(DEPTH)
              && probe_stored == (ADDRESS_BITS + 1)'(DEPTH - 1));
        cover(rst && past_waiting_out && !past_rst);  // a reset while a response waits
        cover(rst && past_rst && m_axis_tvalid == 1'b0 && !m_axis_tready);  // a stall in reset
        cover(!rst && !past_rst && past_emitted && emitted && $past(past_waiting_out));
        cover(!rst && !past_rst && past_waiting_in && taken);  // refused for credit, then taken
    end

endmodule
