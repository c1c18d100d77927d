// MULT18X18D, simulation model: the part of Lattice's ECP5 sysDSP 18 x 18 multiplier that
// pipelined_multiply instantiates (SPLIT = 2), written from the ECP5 sysDSP usage guide
// (FPGA-TN-02205, formerly TN1267) for the simulators; Yosys ships the cell as a black box
// (cells_bb.v) and synthesis never reads this file. P = A * B, 36 bits, each operand two's
// complement when its SIGNEDx input is high, else unsigned. The input registers
// (REG_INPUTA_CLK, REG_INPUTB_CLK, each holding its operand and its SIGNEDx) and the output
// register (REG_OUTPUT_CLK) are either "NONE" or "CLK0": clocked by CLK0, enabled by CE0,
// cleared synchronously by RST0. Not modelled, and stopping the simulation if asked for: the
// pipeline register, the other clocks, enables and resets, asynchronous reset, the shift chains
// (SOURCEA or SOURCEB high). The C input, the shift outputs and SIGNEDP are not ports here
// (multiply mode does not use them).
`resetall
`timescale 1ns / 1ps
`default_nettype none

module MULT18X18D #(
    parameter REG_INPUTA_CLK = "NONE",    // "NONE": A combinational; "CLK0": registered
    parameter REG_INPUTA_CE = "CE0",      // the input register A's enable (only CE0 modelled)
    parameter REG_INPUTA_RST = "RST0",    // its reset (only RST0 modelled)
    parameter REG_INPUTB_CLK = "NONE",    // as REG_INPUTA_CLK, for B
    parameter REG_INPUTB_CE = "CE0",      // as REG_INPUTA_CE, for B
    parameter REG_INPUTB_RST = "RST0",    // as REG_INPUTA_RST, for B
    parameter REG_PIPELINE_CLK = "NONE",  // the pipeline register (only "NONE" modelled)
    parameter REG_OUTPUT_CLK = "NONE",    // "NONE": P combinational; "CLK0": registered
    parameter REG_OUTPUT_CE = "CE0",      // the output register's enable (only CE0 modelled)
    parameter REG_OUTPUT_RST = "RST0",    // its reset (only RST0 modelled)
    parameter GSR = "ENABLED",            // global set/reset: no effect in simulation
    parameter RESETMODE = "SYNC"          // only "SYNC" modelled
) (
    input  wire A0, A1, A2, A3, A4, A5, A6, A7, A8, A9, A10, A11, A12, A13, A14, A15, A16, A17,
    input  wire B0, B1, B2, B3, B4, B5, B6, B7, B8, B9, B10, B11, B12, B13, B14, B15, B16, B17,
    input  wire SIGNEDA, SIGNEDB, SOURCEA, SOURCEB,
    input  wire CLK0, CE0, RST0,
    output wire P0, P1, P2, P3, P4, P5, P6, P7, P8, P9, P10, P11, P12, P13, P14, P15, P16, P17,
                P18, P19, P20, P21, P22, P23, P24, P25, P26, P27, P28, P29, P30, P31, P32, P33,
                P34, P35
);

initial begin
    if (REG_INPUTA_CLK != "NONE" && REG_INPUTA_CLK != "CLK0" || REG_INPUTA_CE != "CE0"
            || REG_INPUTA_RST != "RST0" || REG_INPUTB_CLK != "NONE" && REG_INPUTB_CLK != "CLK0"
            || REG_INPUTB_CE != "CE0" || REG_INPUTB_RST != "RST0" || REG_PIPELINE_CLK != "NONE"
            || REG_OUTPUT_CLK != "NONE" && REG_OUTPUT_CLK != "CLK0" || REG_OUTPUT_CE != "CE0"
            || REG_OUTPUT_RST != "RST0" || RESETMODE != "SYNC")
        $fatal(1, "MULT18X18D model: %m asks for a register setting the model does not have");
end

wire [17:0] a_in = {A17, A16, A15, A14, A13, A12, A11, A10, A9,
                    A8, A7, A6, A5, A4, A3, A2, A1, A0};
wire [17:0] b_in = {B17, B16, B15, B14, B13, B12, B11, B10, B9,
                    B8, B7, B6, B5, B4, B3, B2, B1, B0};
reg  [17:0] a_reg, b_reg;
reg         signed_a_reg, signed_b_reg;
reg  [35:0] p_reg;

always @(posedge CLK0) begin
    if (SOURCEA || SOURCEB)
        $fatal(1, "MULT18X18D model: %m reads a shift chain, which the model does not have");
    if (RST0) begin
        a_reg <= 18'd0;
        b_reg <= 18'd0;
        signed_a_reg <= 1'b0;
        signed_b_reg <= 1'b0;
    end else if (CE0) begin
        a_reg <= a_in;
        b_reg <= b_in;
        signed_a_reg <= SIGNEDA;
        signed_b_reg <= SIGNEDB;
    end
end

wire        in_a_registered = REG_INPUTA_CLK == "CLK0";
wire        in_b_registered = REG_INPUTB_CLK == "CLK0";
wire [17:0] a = in_a_registered ? a_reg : a_in;
wire [17:0] b = in_b_registered ? b_reg : b_in;
wire        signed_a = in_a_registered ? signed_a_reg : SIGNEDA;
wire        signed_b = in_b_registered ? signed_b_reg : SIGNEDB;
// each operand one bit wider, its top bit its sign when signed: the 38-bit product is exact and
// its low 36 bits are P
wire signed [37:0] product = $signed({signed_a && a[17], a}) * $signed({signed_b && b[17], b});

always @(posedge CLK0) begin
    if (RST0)
        p_reg <= 36'd0;
    else if (CE0)
        p_reg <= product[35:0];
end

wire [35:0] p = (REG_OUTPUT_CLK == "CLK0") ? p_reg : product[35:0];

assign {P35, P34, P33, P32, P31, P30, P29, P28, P27, P26, P25, P24, P23, P22, P21, P20, P19, P18,
        P17, P16, P15, P14, P13, P12, P11, P10, P9, P8, P7, P6, P5, P4, P3, P2, P1, P0} = p;

wire unused = &{1'b0, GSR, product[37:36]};

endmodule

`resetall
