// The skid buffer, proven: its output keeps the AXI-Stream source rules given an input that
// keeps them, s_axis_tready is its own register (!skid_valid), and every beat taken leaves
// exactly once and in order. Each beat offered outside reset carries its sequence number since
// the last reset as its payload: the buffer never reads a payload, so numbers stand for any
// data (data independence), and a beat lost, repeated or reordered shows as a wrong number.
// A pass-through forwards its source's reset behaviour, so the source is assumed quiet after a
// reset cycle as well. Counting outside reset only: a beat passing through in the first reset
// cycle belongs to no sequence.
// The design's state is read through probe wires the job connects after flattening (Yosys'
// reader has no hierarchical names: flow/formal.py, Proof.probes).
`default_nettype none

module axis_skid_buffer_formal #(
    parameter integer WIDTH = 4  // sequence numbers modulo 2^WIDTH: more than the one beat held
) (
    input wire             clk,
    input wire             rst,
    input wire [WIDTH-1:0] s_axis_tdata,
    input wire             s_axis_tvalid,
    input wire             m_axis_tready
);

wire             s_axis_tready;
wire [WIDTH-1:0] m_axis_tdata;
wire             m_axis_tvalid;

axis_skid_buffer #(.WIDTH(WIDTH)) dut (
    .clk(clk), .rst(rst),
    .s_axis_tdata(s_axis_tdata), .s_axis_tvalid(s_axis_tvalid), .s_axis_tready(s_axis_tready),
    .m_axis_tdata(m_axis_tdata), .m_axis_tvalid(m_axis_tvalid), .m_axis_tready(m_axis_tready)
);

axis_source_rules #(.WIDTH(WIDTH), .ASSUME(1)) input_rules (
    .clk(clk), .rst(rst), .tvalid(s_axis_tvalid), .tready(s_axis_tready),
    .payload(s_axis_tdata));
axis_source_rules #(.WIDTH(WIDTH), .ASSUME(0)) output_rules (
    .clk(clk), .rst(rst), .tvalid(m_axis_tvalid), .tready(m_axis_tready),
    .payload(m_axis_tdata));

reg past_valid = 1'b0;
always @(posedge clk)
    past_valid <= 1'b1;
initial assume(rst);  // the first cycle is a reset cycle: registers start anywhere else
`ifdef OBSERVABLE_ONLY
// a counterexample to replay starts from a reset the sink is ready in, which clears whatever
// the registers powered up with: simulation cannot give them the solver's initial values
initial assume(m_axis_tready);
`endif
always @(posedge clk)
    if (past_valid && $past(rst))
        assume(!s_axis_tvalid);

(* keep *) wire             probe_skid_valid;
(* keep *) wire [WIDTH-1:0] probe_skid_data;

wire taken = s_axis_tvalid && s_axis_tready && !rst;
wire emitted = m_axis_tvalid && m_axis_tready && !rst;
reg [WIDTH-1:0] taken_count, emitted_count;
always @(posedge clk)
    if (rst) begin
        taken_count <= {WIDTH{1'b0}};
        emitted_count <= {WIDTH{1'b0}};
    end else begin
        taken_count <= taken_count + WIDTH'(taken);
        emitted_count <= emitted_count + WIDTH'(emitted);
    end

always @(*) begin
    if (s_axis_tvalid && !rst)
        assume(s_axis_tdata == taken_count);
    if (past_valid && !rst) begin
        // what the ports show: s_axis_tready low exactly while a beat taken has not left
        assert(s_axis_tready == (taken_count == emitted_count));
`ifndef OBSERVABLE_ONLY
        // what the buffer holds, for the induction to close (a counterexample to replay in
        // simulation leaves them out: it must fail at the ports)
        assert(s_axis_tready == !probe_skid_valid);
        assert(taken_count - emitted_count == WIDTH'(probe_skid_valid));  // one beat held at most
        if (probe_skid_valid)
            assert(probe_skid_data == emitted_count);
`endif
        if (emitted)
            assert(m_axis_tdata == emitted_count);  // once, in order
    end
end

always @(posedge clk)
    if (past_valid && !rst && !$past(rst)) begin
        cover($past(probe_skid_valid) && emitted);  // a held beat handed on after a stall
        cover($past(emitted) && emitted && $past(m_axis_tvalid && !m_axis_tready, 2));
    end

endmodule
