// delay_line: WIDTH bits of sideband delayed by DEPTH cycles of ce, the pass-through bundle
// (vector components, exponents, flags, aux) that rides beside a datapath's arithmetic stages
// (ZipCPU cordic.v's aux shift register). Its depth comes from the latency header, so the data
// arrives aligned by construction. No reset: a delay line holds data, the valid bits say
// which of it is a beat. Latency DEPTH cycles of ce (DEPTH = 0: a wire).
`resetall
`timescale 1ns / 1ps
`default_nettype none

module delay_line #(
    parameter integer WIDTH = 1,  // bits delayed
    parameter integer DEPTH = 1   // cycles of ce, >= 0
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
