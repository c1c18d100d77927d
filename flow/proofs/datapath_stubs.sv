// The datapath modules of the AXI-Stream tops, abstracted for the tops' handshake proofs: the
// same ports and parameters, every output free in every cycle ($anyseq). A top's handshake
// must hold whatever its datapath computes (the shell never reads a payload), and the proof
// stays small: the datapath's own arithmetic is the simulations' and the model's business.
// (axis_ggx_vndf's proof of the same kind, its FIFO 64 entries of 260 bits, did not close:
// yices left its induction step unsolved after 8 minutes.)
`default_nettype none

module nested_uniform_scramble #(
    parameter integer AUX_WIDTH = 1
) (
    input  wire                 clk,
    input  wire                 ce,
    input  wire [31:0]          in_x,
    input  wire [31:0]          in_seed,
    input  wire [AUX_WIDTH-1:0] in_aux,
    output wire [31:0]          out_x,
    output wire [AUX_WIDTH-1:0] out_aux
);
assign {out_x, out_aux} = $anyseq;
endmodule
