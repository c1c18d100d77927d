// delay_line: WIDTH bits of sideband delayed by DEPTH cycles of ce, the pass-through bundle
// (vector components, exponents, flags, aux) that rides beside a datapath's arithmetic stages
// (ZipCPU cordic.v's aux shift register). Its depth comes from the latency header, so the data
// arrives aligned by construction. A short line is a shift register; from RAM_MIN_DEPTH on it
// is a circular buffer in RAM (block or distributed, as synthesis maps it) read through four
// registers: the sampler's sideband would otherwise be most of its flip-flops (55k of the
// top's on ECP5), each a load on the clock enable's net. No reset: a delay line holds data,
// the valid bits say which of it is a beat; the buffer's addresses start at their initial
// values. Latency DEPTH cycles of ce (DEPTH = 0: a wire).
`resetall
`timescale 1ns / 1ps
`default_nettype none

module delay_line #(
    parameter integer WIDTH = 1,  // bits delayed
    parameter integer DEPTH = 1,  // cycles of ce, >= 0
    parameter integer RAM_MIN_DEPTH = 8  // from this depth on, a circular buffer in RAM (>= 5)
) (
    input  wire             clk,
    input  wire             ce,
    input  wire [WIDTH-1:0] in_data,
    output wire [WIDTH-1:0] out_data
);

generate
    if (DEPTH == 0) begin : wire_through
        assign out_data = in_data;
        wire unused = &{1'b0, clk, ce};
    end else if (DEPTH >= RAM_MIN_DEPTH) begin : circular
        // written at write_address, read DEPTH - 4 entries behind it into read_q (the RAM's
        // synchronous read), which landing_q, relay_q and out_q register again: the RAM's
        // clock-to-out, most of a cycle, then has a stage to itself, and the way to the readers
        // is three routes, so placement keeps landing_q near the RAM (rule 4 of
        // docs/design.md; with two registers, the first sat halfway to the readers). The two
        // addresses never meet (1 <= DEPTH - 4 < ENTRIES), so no_rw_check tells Yosys not to
        // build its collision bypass (a registered copy of in_data, an address compare and a
        // mux between the RAM's output and out_q, which would put logic after the RAM again)
        localparam integer ADDRESS_BITS = $clog2(DEPTH);
        localparam integer ENTRIES = 1 << ADDRESS_BITS;
        (* no_rw_check *) reg [WIDTH-1:0] buffer [0:ENTRIES-1];
        reg [ADDRESS_BITS-1:0] write_address, read_address;
        reg [WIDTH-1:0] read_q, landing_q, relay_q, out_q;
        initial begin  // the FPGA's power-up values
            write_address = {ADDRESS_BITS{1'b0}};
            read_address = ADDRESS_BITS'(ENTRIES - (DEPTH - 4));
        end
        always @(posedge clk) begin
            if (ce) begin
                buffer[write_address] <= in_data;
                read_q <= buffer[read_address];
                landing_q <= read_q;
                relay_q <= landing_q;
                out_q <= relay_q;
                write_address <= write_address + 1'b1;
                read_address <= read_address + 1'b1;
            end
        end
        assign out_data = out_q;
    end else begin : shift
        reg [WIDTH-1:0] stage [0:DEPTH-1];
        integer i;
        always @(posedge clk) begin
            if (ce) begin
                stage[0] <= in_data;
                for (i = 1; i < DEPTH; i = i + 1)
                    stage[i] <= stage[i - 1];
            end
        end
        assign out_data = stage[DEPTH-1];
    end
endgenerate

endmodule

`resetall
