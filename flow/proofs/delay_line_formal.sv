// The delay line, proven in both its forms: whatever enters on a cycle of ce leaves exactly
// DEPTH cycles of ce later, ce free in every cycle. The input on each cycle of ce is the number
// of cycles of ce before it: the line never reads its data, so numbers stand for any data (data
// independence), and a value early, late, lost or repeated shows as a wrong number. No reset:
// the line starts as the FPGA powers it up (its registers anything, the buffer's addresses
// their initial values), and the output is checked once DEPTH cycles of ce have filled it.
// Proven by k-induction with the invariants of its state, per form, read through probe wires
// (flow/formal.py connects them after flattening).
`default_nettype none

module delay_line_formal #(
    parameter integer DEPTH = 5,
    parameter integer RAM_MIN_DEPTH = 8
) (
    input wire clk,
    input wire ce
);

localparam integer W = $clog2(DEPTH + 1) + 2;  // numbers modulo 2^W: more than DEPTH apart
localparam integer ADDRESS_BITS = DEPTH >= RAM_MIN_DEPTH ? $clog2(DEPTH) : 1;
localparam integer ENTRIES = 1 << ADDRESS_BITS;

reg [W-1:0] cycles = {W{1'b0}};  // cycles of ce so far, modulo 2^W
reg [W-1:0] filled = {W{1'b0}};  // the same, saturated at DEPTH
always @(posedge clk)
    if (ce) begin
        cycles <= cycles + 1'b1;
        if (filled < W'(DEPTH))
            filled <= filled + 1'b1;
    end

wire [W-1:0] out_data;
delay_line #(.WIDTH(W), .DEPTH(DEPTH), .RAM_MIN_DEPTH(RAM_MIN_DEPTH)) dut (
    .clk(clk), .ce(ce), .in_data(cycles), .out_data(out_data));

(* keep *) wire [DEPTH*W-1:0]      probe_stages;   // shift form: stage k at [k*W +: W]
(* keep *) wire [ENTRIES*W-1:0]    probe_buffer;   // circular form: entry k at [k*W +: W]
(* keep *) wire [ADDRESS_BITS-1:0] probe_write_address, probe_read_address;
(* keep *) wire [4*W-1:0]          probe_reads;    // read_q, landing_q, relay_q, out_q

always @(*)
    if (filled == W'(DEPTH))
        assert(out_data == cycles - W'(DEPTH));

`ifndef OBSERVABLE_ONLY
// what the line holds, for the induction to close (a counterexample to replay in simulation
// leaves it out: it must fail at the output)
integer k;
generate
    if (DEPTH >= RAM_MIN_DEPTH) begin : circular
        // written at write_address, read DEPTH - 4 entries behind it, then four registers
        wire [ADDRESS_BITS-1:0] apart = probe_write_address - probe_read_address;
        always @(*) begin
            assert(apart == ADDRESS_BITS'(DEPTH - 4));
            for (k = 0; k < DEPTH - 4; k = k + 1)
                if (filled > W'(k))
                    assert(probe_buffer[ADDRESS_BITS'(probe_write_address - ADDRESS_BITS'(k + 1)) * W +: W]
                           == cycles - W'(k + 1));
            for (k = 0; k < 4; k = k + 1)
                if (filled >= W'(DEPTH - 3 + k))
                    assert(probe_reads[k*W +: W] == cycles - W'(DEPTH - 3 + k));
        end
    end else begin : shift
        always @(*)
            for (k = 0; k < DEPTH; k = k + 1)
                if (filled > W'(k))
                    assert(probe_stages[k*W +: W] == cycles - W'(k + 1));
    end
endgenerate
`endif

reg past_ce = 1'b0;
always @(posedge clk)
    past_ce <= ce;
always @(*) begin
    cover(filled == W'(DEPTH) && cycles == W'(DEPTH + 2));  // full, and moving on
    cover(filled == W'(DEPTH) && !ce && past_ce);  // ce held low with the line full
end

endmodule
