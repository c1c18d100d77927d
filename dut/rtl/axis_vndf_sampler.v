// axis_vndf_sampler: the sampler top. Each request (pixel_id, sample_index, alpha, wi) becomes
// one GGX visible-normal sample, one per clock:
//   seeds     (seed_shuffle, seed_u0, seed_u1) = fmix32(pixel_id + offsets)
//   shuffle   i' = nested_uniform_scramble(sample_index, seed_shuffle)      (Burley 2020)
//   Sobol     (x0, x1) = sobol(i', 0..1), random access
//   scramble  u_d = nested_uniform_scramble(x_d, seed_ud)
//   GGX       m = ggx_vndf(u0, u1, alpha, wi)
// In: s_axis_tdata = {pixel_id, sample_index}, s_axis_tuser = {wi_z, wi_y, wi_x, alpha} (Q1.31),
// tlast. Out: m_axis_tdata = {32'd0, m_z, m_y, m_x} (Q1.31, unit length), m_axis_tuser =
// {error, pixel_id, sample_index}, tlast. Exactly one response per accepted request, in order.
// Error (m = (0, 0, 1)): alpha <= 0, |wi| < 0.5 (zero included), or alpha too small for a
// grazing wi to stretch into a direction; wi_z <= 0 is valid. The datapath runs free (no clock
// enable) and every sideband rides the aux path of the block it waits beside; responses wait in
// the shell's output FIFO, whose credits set s_axis_tready (a register: no combinational path
// from m_axis_tready), so backpressure loses nothing (axis_pipeline_shell). Latency LATENCY =
// vndf_sampler_latency(NR_ITERS, INTERP) + ggx_visible_guard_cycles(VISIBLE_GUARD) +
// SHELL_LATENCY cycles, II = 1.
// Synchronous active-high rst.
`resetall
`timescale 1ns / 1ps
`default_nettype none

module axis_vndf_sampler #(
    parameter integer LUT_BITS = 10,  // sin/cos ROM address bits
    parameter integer INTERP = 0,     // 1: interpolate sin/cos between ROM entries
    parameter integer NR_ITERS = 3,   // Newton-Raphson iterations of each inverse square root
    parameter integer MUL_WIDE = 25,  // signed width of a multiply's wide operand
    parameter integer MUL_NARROW = 18, // signed width of a multiply's narrow operand
    parameter integer CAP_WIDTH = 18, // signed width of the operands setting |ws| and s
    parameter integer VISIBLE_GUARD = 0, // 1: no answer behind the view (ggx_vndf.v)
    parameter integer MUL_SPLIT = 1   // pipelined_multiply SPLIT: 0 DSP48E1, 1 18x18 digits, 2 MULT18X18D
) (
    input  wire         clk,
    input  wire         rst,

    input  wire [63:0]  s_axis_tdata,
    input  wire [127:0] s_axis_tuser,
    input  wire         s_axis_tvalid,
    output wire         s_axis_tready,
    input  wire         s_axis_tlast,

    output wire [127:0] m_axis_tdata,
    output wire [64:0]  m_axis_tuser,
    output wire         m_axis_tvalid,
    input  wire         m_axis_tready,
    output wire         m_axis_tlast
);

`include "sampler_latency.vh"
`include "ggx_visible_guard.vh"
`include "sampler_shell.vh"
`include "sampler_ports.vh"

localparam integer CORE_LATENCY = vndf_sampler_latency(NR_ITERS, INTERP)
                                + ggx_visible_guard_cycles(VISIBLE_GUARD);
// s_axis to m_axis: the benches and the environment read it
/* verilator lint_off UNUSEDPARAM */
localparam integer LATENCY = CORE_LATENCY + SHELL_LATENCY;
/* verilator lint_on UNUSEDPARAM */
localparam integer FIFO_DEPTH = shell_fifo_depth(CORE_LATENCY);
// the request as the shell hands it over: {tlast, tuser, tdata}
localparam integer REQUEST_TUSER_LSB = 64;
localparam integer REQUEST_TLAST_BIT = REQUEST_TUSER_LSB + 128;
localparam integer REQUEST_WIDTH = REQUEST_TLAST_BIT + 1;
// the response as the output FIFO holds it: m_axis_tdata without its pad, m_axis_tuser, tlast
localparam integer RESPONSE_TUSER_LSB = RESP_PAD_LSB;
localparam integer RESPONSE_TLAST_BIT = RESPONSE_TUSER_LSB + RESP_ERROR_LSB + 1;
localparam integer RESPONSE_WIDTH = RESPONSE_TLAST_BIT + 1;

wire [RESPONSE_WIDTH-1:0] response, fifo_out;
wire fifo_out_valid;
wire [REQUEST_WIDTH-1:0] request;
wire [CORE_LATENCY-1:0] stage_valid;
// the beat in the stage of the scrambled point (the batch runner's u probe reads it), and at
// the core's output
wire point_valid /*verilator public_flat_rd*/ = stage_valid[SCRAMBLED_POINT_LATENCY-1];
wire pipeline_valid = stage_valid[CORE_LATENCY-1];

axis_pipeline_shell #(
    .WIDTH(REQUEST_WIDTH),
    .OUT_WIDTH(RESPONSE_WIDTH),
    .LATENCY(CORE_LATENCY),
    .DEPTH(FIFO_DEPTH)
) shell (
    .clk(clk),
    .rst(rst),
    .s_axis_tdata({s_axis_tlast, s_axis_tuser, s_axis_tdata}),
    .s_axis_tvalid(s_axis_tvalid),
    .s_axis_tready(s_axis_tready),
    .request(request),
    .stage_valid(stage_valid),
    .response(response),
    .response_valid(pipeline_valid),
    .m_axis_tdata(fifo_out),
    .m_axis_tvalid(fifo_out_valid),
    .m_axis_tready(m_axis_tready)
);

// ---- seeds -------------------------------------------------------------------------------
wire [31:0] seed_shuffle_sd, seed_u0_sd, seed_u1_sd;
wire [REQUEST_WIDTH-1:0] request_sd;

pixel_seed_hash #(.AUX_WIDTH(REQUEST_WIDTH)) seeds (
    .clk(clk),
    .ce(1'b1),
    .in_pixel_id(request[REQ_PIXEL_ID_LSB +: 32]),
    .in_aux(request),
    .out_seed_shuffle(seed_shuffle_sd),
    .out_seed_u0(seed_u0_sd),
    .out_seed_u1(seed_u1_sd),
    .out_aux(request_sd)
);

// ---- index shuffle -------------------------------------------------------------------------
wire [31:0] shuffled_index;
wire [31:0] seed_u0_sh, seed_u1_sh;
wire [REQUEST_WIDTH-1:0] request_sh;

nested_uniform_scramble #(.AUX_WIDTH(REQUEST_WIDTH + 64)) shuffle (
    .clk(clk),
    .ce(1'b1),
    .in_x(request_sd[REQ_SAMPLE_INDEX_LSB +: 32]),
    .in_seed(seed_shuffle_sd),
    .in_aux({seed_u1_sd, seed_u0_sd, request_sd}),
    .out_x(shuffled_index),
    .out_aux({seed_u1_sh, seed_u0_sh, request_sh})
);

// ---- Sobol point -----------------------------------------------------------------------------
wire [31:0] sobol_x0, sobol_x1;
wire [31:0] seed_u0_sb, seed_u1_sb;
wire [REQUEST_WIDTH-1:0] request_sb;

sobol #(.AUX_WIDTH(REQUEST_WIDTH + 64)) point (
    .clk(clk),
    .ce(1'b1),
    .in_index(shuffled_index),
    .in_aux({seed_u1_sh, seed_u0_sh, request_sh}),
    .out_x0(sobol_x0),
    .out_x1(sobol_x1),
    .out_aux({seed_u1_sb, seed_u0_sb, request_sb})
);

// ---- per-dimension scrambling: two identical blocks side by side, so aligned -------------------
wire [31:0] u0 /*verilator public_flat_rd*/, u1 /*verilator public_flat_rd*/;
wire [REQUEST_WIDTH-1:0] request_u;
wire unused_u1_aux;

nested_uniform_scramble #(.AUX_WIDTH(REQUEST_WIDTH)) scramble_u0 (
    .clk(clk),
    .ce(1'b1),
    .in_x(sobol_x0),
    .in_seed(seed_u0_sb),
    .in_aux(request_sb),
    .out_x(u0),
    .out_aux(request_u)
);

nested_uniform_scramble #(.AUX_WIDTH(1)) scramble_u1 (
    .clk(clk),
    .ce(1'b1),
    .in_x(sobol_x1),
    .in_seed(seed_u1_sb),
    .in_aux(1'b0),
    .out_x(u1),
    .out_aux(unused_u1_aux)
);

// ---- GGX core ------------------------------------------------------------------------------
wire [127:0] sideband = request_u[REQUEST_TUSER_LSB +: 128];  // alpha and wi
wire signed [31:0] m_x, m_y, m_z;
wire error;
wire [64:0] ids_last;  // {tlast, pixel_id, sample_index}

ggx_vndf #(
    .LUT_BITS(LUT_BITS),
    .INTERP(INTERP),
    .NR_ITERS(NR_ITERS),
    .MUL_WIDE(MUL_WIDE),
    .MUL_NARROW(MUL_NARROW),
    .CAP_WIDTH(CAP_WIDTH),
    .VISIBLE_GUARD(VISIBLE_GUARD),
    .MUL_SPLIT(MUL_SPLIT),
    .AUX_WIDTH(65)
) core (
    .clk(clk),
    .ce(1'b1),
    .in_u0(u0),
    .in_u1(u1),
    .in_alpha(sideband[REQ_ALPHA_LSB +: 32]),
    .in_wi_x(sideband[REQ_WI_X_LSB +: 32]),
    .in_wi_y(sideband[REQ_WI_Y_LSB +: 32]),
    .in_wi_z(sideband[REQ_WI_Z_LSB +: 32]),
    .in_aux({request_u[REQUEST_TLAST_BIT], request_u[REQ_PIXEL_ID_LSB +: 32],
             request_u[REQ_SAMPLE_INDEX_LSB +: 32]}),
    .out_m_x(m_x),
    .out_m_y(m_y),
    .out_m_z(m_z),
    .out_error(error),
    .out_aux(ids_last)
);

// ---- output ------------------------------------------------------------------------------
assign response[RESP_M_X_LSB +: 32] = m_x;
assign response[RESP_M_Y_LSB +: 32] = m_y;
assign response[RESP_M_Z_LSB +: 32] = m_z;
assign response[RESPONSE_TUSER_LSB +: 64] = ids_last[63:0];  // sample_index, pixel_id
assign response[RESPONSE_TUSER_LSB + RESP_ERROR_LSB] = error;
assign response[RESPONSE_TLAST_BIT] = ids_last[64];

assign m_axis_tvalid = fifo_out_valid;
assign m_axis_tdata = {32'd0, fifo_out[RESP_PAD_LSB-1:0]};
assign m_axis_tuser = fifo_out[RESPONSE_TUSER_LSB +: RESP_ERROR_LSB + 1];
assign m_axis_tlast = fifo_out[RESPONSE_TLAST_BIT];

wire unused = &{1'b0, unused_u1_aux};

endmodule

`resetall
