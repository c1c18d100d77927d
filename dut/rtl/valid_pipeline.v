// valid_pipeline: the valid bits of a clock-enabled datapath DEPTH stages deep. The only reset
// state of a block: datapath registers carry no reset, the valid bit says which hold a beat.
// Latency DEPTH cycles of ce.
`resetall
`timescale 1ns / 1ps
`default_nettype none

module valid_pipeline #(
    parameter integer DEPTH = 1  // stages, the datapath's LATENCY
) (
    input  wire clk,
    input  wire rst,
    input  wire ce,
    input  wire in_valid,
    output wire out_valid
);

`include "sampler_faults.vh"

reg [DEPTH-1:0] valid_q;
// the fault lets reset act only on an enabled cycle: a stalled pipeline keeps its valid bits
wire clear = rst && !(`FAULT(`FAULT_VALID_RESET_GATED_BY_CE) && !ce);

generate
    if (DEPTH == 1) begin : single
        always @(posedge clk) begin
            if (clear)
                valid_q <= 1'b0;
            else if (ce)
                valid_q <= in_valid;
        end
    end else begin : shift
        always @(posedge clk) begin
            if (clear)
                valid_q <= {DEPTH{1'b0}};
            else if (ce)
                valid_q <= {valid_q[DEPTH-2:0], in_valid};
        end
    end
endgenerate

assign out_valid = valid_q[DEPTH-1];

endmodule

`resetall
