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
// (the FIFO's write, then its read into the output register).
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
reg [OUT_WIDTH-1:0] entries [0:DEPTH-1];
reg [ADDRESS_BITS-1:0] write_address, read_address;
reg [ADDRESS_BITS:0] stored;
reg [OUT_WIDTH-1:0] out_q;
reg out_valid;
// the head moves into the output register when that is empty or handed over this cycle
wire load = (stored != {(ADDRESS_BITS + 1){1'b0}}) && (!out_valid || m_axis_tready);

// the entries and the output register need no reset: the count and out_valid say which hold a
// beat (a registered read on load: block RAM)
always @(posedge clk) begin
    if (response_valid)
        entries[write_address] <= response;
    if (load)
        out_q <= entries[read_address];
end

always @(posedge clk) begin
    if (rst) begin  // the FIFO's beats leave with the datapath's
        write_address <= {ADDRESS_BITS{1'b0}};
        read_address <= {ADDRESS_BITS{1'b0}};
        stored <= {(ADDRESS_BITS + 1){1'b0}};
        out_valid <= 1'b0;
    end else begin
        write_address <= write_address + {{(ADDRESS_BITS - 1){1'b0}}, response_valid};
        read_address <= read_address + {{(ADDRESS_BITS - 1){1'b0}}, load};
        stored <= stored + {{ADDRESS_BITS{1'b0}}, response_valid}
                  - {{ADDRESS_BITS{1'b0}}, load};
        out_valid <= load || (out_valid && !m_axis_tready);
    end
end

assign m_axis_tvalid = out_valid;
assign m_axis_tdata = out_q;

endmodule

`resetall
