// axis_pipeline_shell: the handshake of a free-running datapath LATENCY stages deep, shared by
// every AXI-Stream wrapper (house style rule 4, its second scheme). The datapath never stalls:
// its registers, DSPs and RAMs load every cycle, so no enable fans out to all of them (rule 3 of
// docs/design.md). Every
// response it makes enters an output FIFO of DEPTH entries, and s_axis_tready is a credit: a
// request is taken only while fewer than DEPTH are outstanding (taken, not yet handed over), so
// the FIFO never overflows and backpressure loses and reorders nothing (verilog-axis'
// axis_pipeline_fifo is the same idea). A beat is outstanding LATENCY + 2 cycles under a ready
// sink, so DEPTH >= LATENCY + 3 (shell_fifo_depth) keeps II = 1. s_axis_tready is a register:
// no combinational path runs from m_axis_tready back upstream. Reset state: the valid bits,
// the credit count, the FIFO's addresses and count and the output valid; the FIFO's entries and
// the datapath carry none (a valid bit or the count says which hold a beat).
// The wrapper puts its datapath between request and response and hands back response_valid
// (stage_valid[LATENCY-1]); stage k + 1 of the datapath holds a beat
// when stage_valid[k] is set. Latency from s_axis to m_axis: LATENCY + SHELL_LATENCY cycles
// (the FIFO's write into a slot, then the output register).
`resetall
`timescale 1ns / 1ps
`default_nettype none

module axis_pipeline_shell #(
    parameter integer WIDTH = 64,      // request bits (tdata with any tuser and tlast packed in)
    parameter integer OUT_WIDTH = 64,  // response bits, likewise
    parameter integer LATENCY = 1,     // the datapath's stages
    parameter integer DEPTH = 4        // output FIFO entries: a power of two >= LATENCY + 3
) (
    input  wire                 clk,
    input  wire                 rst,

    input  wire [WIDTH-1:0]     s_axis_tdata,
    input  wire                 s_axis_tvalid,
    output wire                 s_axis_tready,

    output wire [WIDTH-1:0]     request,
    output wire [LATENCY-1:0]   stage_valid,
    input  wire [OUT_WIDTH-1:0] response,
    input  wire                 response_valid,

    output wire [OUT_WIDTH-1:0] m_axis_tdata,
    output wire                 m_axis_tvalid,
    input  wire                 m_axis_tready
);

localparam integer ADDRESS_BITS = $clog2(DEPTH);  // >= 2: DEPTH >= LATENCY + 3 >= 4
localparam [ADDRESS_BITS:0] CAPACITY = {1'b1, {ADDRESS_BITS{1'b0}}};  // DEPTH

reg credit;  // fewer than DEPTH beats outstanding

assign s_axis_tready = credit;
assign request = s_axis_tdata;

wire taken = s_axis_tvalid && s_axis_tready;
wire handed_over = m_axis_tvalid && m_axis_tready;

// ---- credits -------------------------------------------------------------------------------
reg [ADDRESS_BITS:0] outstanding;
wire [ADDRESS_BITS:0] outstanding_next = outstanding + {{ADDRESS_BITS{1'b0}}, taken}
                                         - {{ADDRESS_BITS{1'b0}}, handed_over};

always @(posedge clk) begin
    if (rst) begin
        outstanding <= {(ADDRESS_BITS + 1){1'b0}};
        credit <= 1'b1;
    end else begin
        outstanding <= outstanding_next;
        credit <= outstanding_next < CAPACITY;
    end
end

// ---- the datapath's valid bits ---------------------------------------------------------------
reg [LATENCY-1:0] valid_q;
// a beat offered in reset is dropped: reset clears the stages and lets nothing in
wire enters = taken && !rst;

generate
    if (LATENCY == 1) begin : single
        always @(posedge clk)
            valid_q <= enters;
    end else begin : shift
        always @(posedge clk)
            valid_q <= {valid_q[LATENCY-2:0] & {(LATENCY - 1){!rst}}, enters};
    end
endgenerate

assign stage_valid = valid_q;

// ---- output FIFO -----------------------------------------------------------------------------
// Every response is written to the RAM in order; the queue's first HEAD_SLOTS entries are held
// in fabric slots too (entry i in slot i mod HEAD_SLOTS), from which the output register loads.
// Only registers drive the RAM's pins (rule 4 of docs/design.md): its write port takes the
// datapath's registered response, its read port reads at fetch_address every cycle (no enable),
// and the read lands in a register of its own before it enters a slot. A response that finds the
// queue's unread part empty and a slot free enters its slot directly (bypassing the RAM); a later
// one waits in the RAM until a slot is free, and is fetched: the decision at cycle t (registers
// only) reaches its slot at t + 3, so four slots hold enough ahead for the output register to
// load whenever a FIFO of the same depth read straight into it would: the ports' behaviour is
// that FIFO's, cycle for cycle (a response written at t leaves at t + 2 at the earliest).
localparam integer HEAD_SLOTS = 4;
localparam integer SLOT_BITS = 2;

(* no_rw_check *) reg [OUT_WIDTH-1:0] entries [0:DEPTH-1];  // a read beside a write is unused
reg [ADDRESS_BITS-1:0] write_address, read_address, fetch_address;
// the queue: read_address (its head) .. fetch_address (placed: in a slot or on its way to one)
// .. write_address (unfetched: only in the RAM)
reg [ADDRESS_BITS:0] unfetched;
reg none_unfetched;  // unfetched == 0, registered: the slots' write enables come from registers
// it powers up as reset leaves it, as the FIFO's other registers do at zero (the FPGA's initial
// values): a FIFO never reset is an empty one, not one that fetches what it never held
initial none_unfetched = 1'b1;
reg [SLOT_BITS:0] placed;
reg [OUT_WIDTH-1:0] slots [0:HEAD_SLOTS-1];
reg [HEAD_SLOTS-1:0] slot_valid;
reg [OUT_WIDTH-1:0] fetched_q, landing_q;  // the RAM's read, then the register beside it
reg fetched_valid, landing_valid;
reg [SLOT_BITS-1:0] fetched_slot, landing_slot;
reg [OUT_WIDTH-1:0] out_q;
reg out_valid;

// a slot's valid bit; the landing slot is a data register without reset, so no shift by it
// runs while it may be unknown
function [HEAD_SLOTS-1:0] slot_bit(input [SLOT_BITS-1:0] slot);
    slot_bit = {{(HEAD_SLOTS - 1){1'b0}}, 1'b1} << slot;
endfunction

wire [SLOT_BITS-1:0] head_slot = read_address[SLOT_BITS-1:0];
wire [SLOT_BITS-1:0] write_slot = write_address[SLOT_BITS-1:0];
wire slot_free = !placed[SLOT_BITS];  // placed < HEAD_SLOTS: it never exceeds HEAD_SLOTS
wire bypass = response_valid && none_unfetched && slot_free;
wire fetch = !none_unfetched && slot_free;
wire [ADDRESS_BITS:0] unfetched_next = unfetched + {{ADDRESS_BITS{1'b0}}, response_valid}
                                       - {{ADDRESS_BITS{1'b0}}, bypass || fetch};
// the head moves into the output register when that is empty or handed over this cycle
wire load = slot_valid[head_slot] && (!out_valid || m_axis_tready);

// the entries, slots and registers of data need no reset: the counts and valid bits say which
// hold a beat
always @(posedge clk) begin
    if (response_valid)
        entries[write_address] <= response;
    fetched_q <= entries[fetch_address];
    landing_q <= fetched_q;
    if (bypass)
        slots[write_slot] <= response;
    if (landing_valid)  // never the bypass's slot: the two entries are less than HEAD_SLOTS apart
        slots[landing_slot] <= landing_q;
    if (load)
        out_q <= slots[head_slot];
    fetched_slot <= fetch_address[SLOT_BITS-1:0];
    landing_slot <= fetched_slot;
end

always @(posedge clk) begin
    if (rst) begin  // the FIFO's beats leave with the datapath's
        write_address <= {ADDRESS_BITS{1'b0}};
        read_address <= {ADDRESS_BITS{1'b0}};
        fetch_address <= {ADDRESS_BITS{1'b0}};
        unfetched <= {(ADDRESS_BITS + 1){1'b0}};
        none_unfetched <= 1'b1;
        placed <= {(SLOT_BITS + 1){1'b0}};
        slot_valid <= {HEAD_SLOTS{1'b0}};
        fetched_valid <= 1'b0;
        landing_valid <= 1'b0;
        out_valid <= 1'b0;
    end else begin
        write_address <= write_address + {{(ADDRESS_BITS - 1){1'b0}}, response_valid};
        read_address <= read_address + {{(ADDRESS_BITS - 1){1'b0}}, load};
        fetch_address <= fetch_address + {{(ADDRESS_BITS - 1){1'b0}}, bypass || fetch};
        unfetched <= unfetched_next;
        none_unfetched <= unfetched_next == {(ADDRESS_BITS + 1){1'b0}};
        placed <= placed + {{SLOT_BITS{1'b0}}, bypass || fetch} - {{SLOT_BITS{1'b0}}, load};
        slot_valid <= (slot_valid & ~(load ? slot_bit(head_slot) : {HEAD_SLOTS{1'b0}}))
                      | (bypass ? slot_bit(write_slot) : {HEAD_SLOTS{1'b0}})
                      | (landing_valid ? slot_bit(landing_slot) : {HEAD_SLOTS{1'b0}});
        fetched_valid <= fetch;
        landing_valid <= fetched_valid;
        out_valid <= load || (out_valid && !m_axis_tready);
    end
end

assign m_axis_tvalid = out_valid;
assign m_axis_tdata = out_q;

endmodule

`resetall
