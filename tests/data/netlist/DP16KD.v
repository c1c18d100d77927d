// DP16KD for tests/test_output_registers.py: the primitive's registers as the ECP5 sysMEM usage
// guide (FPGA-TN-02204) gives them, around a stand-in for its array. Each port's read register
// loads on its clock while CE is high; REGMODE "OUTREG" adds the output register behind it,
// loaded while OCE is high, and the port's DO is that register instead of the read register.
// The array is not modelled: the read register takes a mix of the port's address and write
// data (for the 36-bit read, of both ports') and of the write enables and chip selects, which
// tell apart the primitives of a table deeper than one (they see the same address bits and
// data); that is all the comparison of a netlist before and after flow/output_registers.py
// needs, since the pass rewires what follows the read register and never the array.
`timescale 1ns / 1ps
module DP16KD #(
    parameter DATA_WIDTH_A = 18,
    parameter DATA_WIDTH_B = 18,
    parameter REGMODE_A = "NOREG",
    parameter REGMODE_B = "NOREG"
) (
    input DIA17, DIA16, DIA15, DIA14, DIA13, DIA12, DIA11, DIA10, DIA9, DIA8, DIA7, DIA6, DIA5,
          DIA4, DIA3, DIA2, DIA1, DIA0,
    input ADA13, ADA12, ADA11, ADA10, ADA9, ADA8, ADA7, ADA6, ADA5, ADA4, ADA3, ADA2, ADA1, ADA0,
    input CEA, OCEA, CLKA, WEA, RSTA, CSA2, CSA1, CSA0,
    output DOA17, DOA16, DOA15, DOA14, DOA13, DOA12, DOA11, DOA10, DOA9, DOA8, DOA7, DOA6, DOA5,
           DOA4, DOA3, DOA2, DOA1, DOA0,
    input DIB17, DIB16, DIB15, DIB14, DIB13, DIB12, DIB11, DIB10, DIB9, DIB8, DIB7, DIB6, DIB5,
          DIB4, DIB3, DIB2, DIB1, DIB0,
    input ADB13, ADB12, ADB11, ADB10, ADB9, ADB8, ADB7, ADB6, ADB5, ADB4, ADB3, ADB2, ADB1, ADB0,
    input CEB, OCEB, CLKB, WEB, RSTB, CSB2, CSB1, CSB0,
    output DOB17, DOB16, DOB15, DOB14, DOB13, DOB12, DOB11, DOB10, DOB9, DOB8, DOB7, DOB6, DOB5,
           DOB4, DOB3, DOB2, DOB1, DOB0
);
wire [17:0] di_a = {DIA17, DIA16, DIA15, DIA14, DIA13, DIA12, DIA11, DIA10, DIA9, DIA8, DIA7,
                    DIA6, DIA5, DIA4, DIA3, DIA2, DIA1, DIA0};
wire [17:0] di_b = {DIB17, DIB16, DIB15, DIB14, DIB13, DIB12, DIB11, DIB10, DIB9, DIB8, DIB7,
                    DIB6, DIB5, DIB4, DIB3, DIB2, DIB1, DIB0};
wire [13:0] ad_a = {ADA13, ADA12, ADA11, ADA10, ADA9, ADA8, ADA7, ADA6, ADA5, ADA4, ADA3, ADA2,
                    ADA1, ADA0};
wire [13:0] ad_b = {ADB13, ADB12, ADB11, ADB10, ADB9, ADB8, ADB7, ADB6, ADB5, ADB4, ADB3, ADB2,
                    ADB1, ADB0};
wire wide = DATA_WIDTH_B == 36;  // port B reads DOA and DOB on its clock
reg [17:0] read_a = 18'd0, read_b = 18'd0, out_a = 18'd0, out_b = 18'd0;
wire [17:0] selects = {10'd0, WEA, CSA2, CSA1, CSA0, WEB, CSB2, CSB1, CSB0};
always @(posedge (wide ? CLKB : CLKA))
    if (wide ? CEB : CEA) read_a <= di_a ^ {4'd0, ad_b ^ ad_a} ^ {selects[7:0], 10'd0};
always @(posedge CLKB) if (CEB) read_b <= di_b ^ {ad_b, 4'd0} ^ {4'd0, ad_a} ^ selects;
always @(posedge (wide ? CLKB : CLKA)) if (wide ? OCEB : OCEA) out_a <= read_a;
always @(posedge CLKB) if (OCEB) out_b <= read_b;
wire [17:0] do_a = REGMODE_A == "OUTREG" ? out_a : read_a;
wire [17:0] do_b = REGMODE_B == "OUTREG" ? out_b : read_b;
assign {DOA17, DOA16, DOA15, DOA14, DOA13, DOA12, DOA11, DOA10, DOA9, DOA8, DOA7, DOA6, DOA5,
        DOA4, DOA3, DOA2, DOA1, DOA0} = do_a;
assign {DOB17, DOB16, DOB15, DOB14, DOB13, DOB12, DOB11, DOB10, DOB9, DOB8, DOB7, DOB6, DOB5,
        DOB4, DOB3, DOB2, DOB1, DOB0} = do_b;
endmodule
