// The datapath modules of the AXI-Stream tops, abstracted for the tops' handshake proofs: the
// same ports and parameters, every output free in every cycle ($anyseq). A top's handshake
// must hold whatever its datapath computes (the shell never reads a payload), and the proof
// stays small: the datapath's own arithmetic is the simulations' and the model's business.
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

module pixel_seed_hash #(
    parameter integer AUX_WIDTH = 1
) (
    input  wire                 clk,
    input  wire                 ce,
    input  wire [31:0]          in_pixel_id,
    input  wire [AUX_WIDTH-1:0] in_aux,
    output wire [31:0]          out_seed_shuffle,
    output wire [31:0]          out_seed_u0,
    output wire [31:0]          out_seed_u1,
    output wire [AUX_WIDTH-1:0] out_aux
);
assign {out_seed_shuffle, out_seed_u0, out_seed_u1, out_aux} = $anyseq;
endmodule

module sobol #(
    parameter integer AUX_WIDTH = 1
) (
    input  wire                 clk,
    input  wire                 ce,
    input  wire [31:0]          in_index,
    input  wire [AUX_WIDTH-1:0] in_aux,
    output wire [31:0]          out_x0,
    output wire [31:0]          out_x1,
    output wire [AUX_WIDTH-1:0] out_aux
);
assign {out_x0, out_x1, out_aux} = $anyseq;
endmodule

module ggx_vndf #(
    parameter integer LUT_BITS = 10,
    parameter integer INTERP = 0,
    parameter integer NR_ITERS = 3,
    parameter integer MUL_WIDE = 25,
    parameter integer MUL_NARROW = 18,
    parameter integer CAP_WIDTH = 18,
    parameter integer VISIBLE_GUARD = 0,
    parameter integer MUL_SPLIT = 1,
    parameter integer AUX_WIDTH = 1
) (
    input  wire                 clk,
    input  wire                 ce,
    input  wire [31:0]          in_u0,
    input  wire [31:0]          in_u1,
    input  wire signed [31:0]   in_alpha,
    input  wire signed [31:0]   in_wi_x,
    input  wire signed [31:0]   in_wi_y,
    input  wire signed [31:0]   in_wi_z,
    input  wire [AUX_WIDTH-1:0] in_aux,
    output wire signed [31:0]   out_m_x,
    output wire signed [31:0]   out_m_y,
    output wire signed [31:0]   out_m_z,
    output wire                 out_error,
    output wire [AUX_WIDTH-1:0] out_aux
);
assign {out_m_x, out_m_y, out_m_z, out_error, out_aux} = $anyseq;
endmodule
