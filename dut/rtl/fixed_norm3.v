// fixed_norm3: out = v / |v| in Q1.31 for a vector of signed IN_WIDTH-bit integers (any common
// scale: normalisation is scale-invariant). The three components are shifted together until the
// largest has its leading one at bit 30, so short vectors (down to one LSB) lose no precision;
// this is what keeps h = c + ws accurate where it cancels as u1 -> 1. Each component is then
// rounded half up to a MUL_WIDE and a LENGTH_WIDTH signed operand: the squares x_wide x_length
// and the scaling x_wide times the inverse square root's mantissa at LENGTH_WIDTH bits are one
// multiply each (one DSP at LENGTH_WIDTH = MUL_NARROW). The wide operand alone sets the
// direction (2^-(W-1) of the largest component); the length operand only the length (|out| - 1
// about 2^-(L-1)), a common factor that leaves the direction alone. Outputs are rounded half
// up and saturated to +-(1 - 2^-31). The most negative input is read as its negation plus
// one; v = 0 gives (0, 0, 1).
// Latency norm3_latency(NR_ITERS) = 11 + 2 MULTIPLY_LATENCY + inv_sqrt_latency(NR_ITERS) cycles
// of ce.
`resetall
`timescale 1ns / 1ps
`default_nettype none

module fixed_norm3 #(
    parameter integer IN_WIDTH = 32,  // input component width, 32..64
    parameter integer NR_ITERS = 3,   // Newton-Raphson iterations of the inverse square root
    parameter integer MUL_WIDE = 25,  // signed width of a multiply's wide operand
    parameter integer MUL_NARROW = 18, // signed width of a multiply's narrow operand
    parameter integer LENGTH_WIDTH = MUL_NARROW, // signed width of the length-setting operand
    parameter integer MUL_SPLIT = 1,  // pipelined_multiply SPLIT: 0 DSP48E1, 1 18x18 digits, 2 MULT18X18D
    parameter integer AUX_WIDTH = 1   // sideband bits delayed with the data
) (
    input  wire                        clk,
    input  wire                        ce,
    input  wire signed [IN_WIDTH-1:0]  in_x,
    input  wire signed [IN_WIDTH-1:0]  in_y,
    input  wire signed [IN_WIDTH-1:0]  in_z,
    input  wire [AUX_WIDTH-1:0]        in_aux,
    output reg  signed [31:0]          out_x,
    output reg  signed [31:0]          out_y,
    output reg  signed [31:0]          out_z,
    output wire [AUX_WIDTH-1:0]        out_aux
);

`include "sampler_latency.vh"
`include "fixed_point.vh"
`include "sampler_constants.vh"

localparam integer LATENCY = norm3_latency(NR_ITERS);
localparam signed [IN_WIDTH-1:0] IN_LIMIT = {1'b0, {(IN_WIDTH - 1){1'b1}}};
localparam signed [IN_WIDTH-1:0] MOST_NEGATIVE = {1'b1, {(IN_WIDTH - 1){1'b0}}};
localparam signed [31:0] ONE = `Q31_ONE;

// stage 1: the inputs registered (their source may sit anywhere, and the magnitudes' carry
// chains must not follow that route); stage 2: saturate the most negative value,
// each component's magnitude; stages 3 and 4: the common shift bringing the largest magnitude's
// leading bit to position 30 (left for short vectors, right, truncating, for wide inputs), per
// byte of the magnitudes' OR and then from its highest byte holding a one (rule 2 of
// docs/design.md: no search in one stage, no OR after the negations' carry chains)
localparam integer BYTES = (IN_WIDTH + 7) / 8;

// the most negative value is the only one below -IN_LIMIT: an equality test, a tree of LUTs,
// not a 64-bit compare's carry chain, and split over two stages: each nibble of the input
// against the constant's at stage 1 (one LUT beside the input register), their AND at stage 2
// (two LUT levels before the selects; the whole tree in stage 2 was five, with a route between
// each, the paper top's binder on one placement seed)
localparam integer NIBBLES = (IN_WIDTH + 3) / 4;

function [NIBBLES-1:0] most_negative_nibbles(input [IN_WIDTH-1:0] value);
    integer i, b;
    begin
        for (i = 0; i < NIBBLES; i = i + 1) begin
            most_negative_nibbles[i] = 1'b1;
            for (b = 4 * i; b < 4 * i + 4 && b < IN_WIDTH; b = b + 1)
                if (value[b] != MOST_NEGATIVE[b])
                    most_negative_nibbles[i] = 1'b0;
        end
    end
endfunction

function signed [IN_WIDTH-1:0] saturate(input signed [IN_WIDTH-1:0] value,
                                        input most_negative);
    saturate = most_negative ? -IN_LIMIT : value;
endfunction

// |saturate(value)|, the negation beside the test for the most negative value, not after it
function [IN_WIDTH-1:0] saturated_magnitude(input signed [IN_WIDTH-1:0] value,
                                            input most_negative);
    if (most_negative)
        saturated_magnitude = IN_LIMIT;
    else
        saturated_magnitude = value[IN_WIDTH-1] ? -value : value;
endfunction

// {left, amount} for a leading one at bit i: left by 30 - i, or right by i - 30
function [511:0] align_shifts(input integer leading_bit);
    integer i;
    begin
        for (i = 0; i < 64; i = i + 1)
            align_shifts[8 * i +: 8] = (i <= leading_bit) ? {1'b1, 7'(leading_bit - i)}
                                                          : {1'b0, 7'(i - leading_bit)};
    end
endfunction

localparam [511:0] ALIGN_SHIFTS = align_shifts(30);

reg signed [IN_WIDTH-1:0] x_q1, y_q1, z_q1, x_q2, y_q2, z_q2;
reg [NIBBLES-1:0] x_nibbles_q1, y_nibbles_q1, z_nibbles_q1;  // most_negative_nibbles
wire signed [IN_WIDTH-1:0] x_q4, y_q4, z_q4;
reg [IN_WIDTH-1:0] x_magnitude_q2, y_magnitude_q2, z_magnitude_q2;
wire [BYTES*8-1:0] magnitude_bytes = (BYTES * 8)'(x_magnitude_q2 | y_magnitude_q2
                                                  | z_magnitude_q2);
reg [BYTES*8-1:0] byte_shifts_q3;
reg [BYTES-1:0] byte_ones_q3;
reg shift_left_q4;
reg [6:0] shift_amount_q4;
reg zero_q4;

always @(posedge clk) begin
    if (ce) begin
        x_q1 <= in_x;
        y_q1 <= in_y;
        z_q1 <= in_z;
        x_nibbles_q1 <= most_negative_nibbles(in_x);
        y_nibbles_q1 <= most_negative_nibbles(in_y);
        z_nibbles_q1 <= most_negative_nibbles(in_z);
        x_q2 <= saturate(x_q1, &x_nibbles_q1);
        y_q2 <= saturate(y_q1, &y_nibbles_q1);
        z_q2 <= saturate(z_q1, &z_nibbles_q1);
        x_magnitude_q2 <= saturated_magnitude(x_q1, &x_nibbles_q1);
        y_magnitude_q2 <= saturated_magnitude(y_q1, &y_nibbles_q1);
        z_magnitude_q2 <= saturated_magnitude(z_q1, &z_nibbles_q1);
        // zero: any shift of zeros is zero
        {shift_left_q4, shift_amount_q4} <= highest_byte_entry(64'(byte_shifts_q3),
                                                                8'(byte_ones_q3), {1'b1, 7'd31});
        zero_q4 <= (byte_ones_q3 == {BYTES{1'b0}});
    end
end

// the components wait beside the shift's search (stages 3 and 4)
delay_line #(.WIDTH(3 * IN_WIDTH), .DEPTH(2)) saturated_delay (
    .clk(clk),
    .ce(ce),
    .in_data({z_q2, y_q2, x_q2}),
    .out_data({z_q4, y_q4, x_q4})
);

genvar g;
generate
    for (g = 0; g < BYTES; g = g + 1) begin : magnitude_byte
        always @(posedge clk) begin
            if (ce) begin
                byte_shifts_q3[8 * g +: 8] <=
                    byte_leading_entry(magnitude_bytes[8 * g +: 8], 8 * g, ALIGN_SHIFTS);
                byte_ones_q3[g] <= |magnitude_bytes[8 * g +: 8];
            end
        end
    end
endgenerate

// stages 5 and 6: the shift, by whole bytes and then by the rest (fixed_point.vh)
reg signed [63:0] x_wide_shift_q5, y_wide_shift_q5, z_wide_shift_q5;
reg shift_left_q5;
reg [2:0] fine_amount_q5;
reg zero_q5;
reg signed [31:0] x_q6, y_q6, z_q6;

always @(posedge clk) begin
    if (ce) begin
        x_wide_shift_q5 <= shift_by_bytes(64'(x_q4), shift_left_q4, shift_amount_q4[6:3]);
        y_wide_shift_q5 <= shift_by_bytes(64'(y_q4), shift_left_q4, shift_amount_q4[6:3]);
        z_wide_shift_q5 <= shift_by_bytes(64'(z_q4), shift_left_q4, shift_amount_q4[6:3]);
        shift_left_q5 <= shift_left_q4;
        fine_amount_q5 <= shift_amount_q4[2:0];
        zero_q5 <= zero_q4;
        x_q6 <= 32'(shift_by_rest(x_wide_shift_q5, shift_left_q5, fine_amount_q5));
        y_q6 <= 32'(shift_by_rest(y_wide_shift_q5, shift_left_q5, fine_amount_q5));
        z_q6 <= 32'(shift_by_rest(z_wide_shift_q5, shift_left_q5, fine_amount_q5));
    end
end

// stage 7: each component rounded half up to a wide (MUL_WIDE) and a length (LENGTH_WIDTH)
// signed operand; only 2^31 - 1 rounds up past the range and saturates. Rounding, not
// truncation: a truncated operand biases every product, and bias survives Monte Carlo.
localparam integer SQUARE_WIDTH = MUL_WIDE + LENGTH_WIDTH - 1;  // |x_wide x_length| <= 2^(W+L-2)
localparam integer SUM_WIDTH = MUL_WIDE + LENGTH_WIDTH;         // three squares < 2^(W+L)

reg signed [MUL_WIDE-1:0] x_wide_q7, y_wide_q7, z_wide_q7;
reg signed [LENGTH_WIDTH-1:0] x_length_q7, y_length_q7, z_length_q7;

always @(posedge clk) begin
    if (ce) begin
        x_wide_q7 <= MUL_WIDE'(round_to_operand(64'(x_q6), 32 - MUL_WIDE, MUL_WIDE));
        y_wide_q7 <= MUL_WIDE'(round_to_operand(64'(y_q6), 32 - MUL_WIDE, MUL_WIDE));
        z_wide_q7 <= MUL_WIDE'(round_to_operand(64'(z_q6), 32 - MUL_WIDE, MUL_WIDE));
        x_length_q7 <= LENGTH_WIDTH'(round_to_operand(64'(x_q6), 32 - LENGTH_WIDTH,
                                                      LENGTH_WIDTH));
        y_length_q7 <= LENGTH_WIDTH'(round_to_operand(64'(y_q6), 32 - LENGTH_WIDTH,
                                                      LENGTH_WIDTH));
        z_length_q7 <= LENGTH_WIDTH'(round_to_operand(64'(z_q6), 32 - LENGTH_WIDTH,
                                                      LENGTH_WIDTH));
    end
end

// stages 8 to 10: the squares, one DSP each: x_wide x x_length = x^2 to the narrow operand's
// rounding, never negative (both roundings keep the sign or give 0)
wire [SUM_WIDTH-1:0] x_sq_q10, y_sq_q10, z_sq_q10;

pipelined_multiply #(.A_WIDTH(MUL_WIDE), .B_WIDTH(LENGTH_WIDTH), .SPLIT(MUL_SPLIT)) x_square (
    .clk(clk), .ce(ce), .in_a(x_wide_q7), .in_b(x_length_q7), .out_product(x_sq_q10)
);
pipelined_multiply #(.A_WIDTH(MUL_WIDE), .B_WIDTH(LENGTH_WIDTH), .SPLIT(MUL_SPLIT)) y_square (
    .clk(clk), .ce(ce), .in_a(y_wide_q7), .in_b(y_length_q7), .out_product(y_sq_q10)
);
pipelined_multiply #(.A_WIDTH(MUL_WIDE), .B_WIDTH(LENGTH_WIDTH), .SPLIT(MUL_SPLIT)) z_square (
    .clk(clk), .ce(ce), .in_a(z_wide_q7), .in_b(z_length_q7), .out_product(z_sq_q10)
);

// stage 11: their sum, at least 2^(W+L-4) since the largest |x| >= 2^30
reg [SUM_WIDTH-1:0] sum_sq_q11;

always @(posedge clk) begin
    if (ce)
        sum_sq_q11 <= SUM_WIDTH'(x_sq_q10[SQUARE_WIDTH-1:0])
                      + SUM_WIDTH'(y_sq_q10[SQUARE_WIDTH-1:0])
                      + SUM_WIDTH'(z_sq_q10[SQUARE_WIDTH-1:0]);
end

// 1/sqrt of the sum's top 31 bits (Q1.31, in [2^27, 3 2^29]), ready at INV_SQRT_CYCLE, then
// stages past it, _pN at cycle INV_SQRT_CYCLE + N: the mantissa rounded to a narrow operand,
// the products, their rounding, the saturation.
localparam integer INV_SQRT_CYCLE = 8 + MULTIPLY_LATENCY + inv_sqrt_latency(NR_ITERS);
wire [31:0] inv_mant;
wire [3:0] inv_exp;
wire inv_sqrt_aux_unused;

fixed_inv_sqrt_newton #(
    .NR_ITERS(NR_ITERS),
    .MUL_WIDE(MUL_WIDE),
    .MUL_NARROW(MUL_NARROW),
    .MUL_SPLIT(MUL_SPLIT),
    .AUX_WIDTH(1)
) inv_sqrt (
    .clk(clk),
    .ce(ce),
    .in_x({1'b0, sum_sq_q11[SUM_WIDTH-1 -: 31]}),
    .in_aux(1'b0),
    .out_mant(inv_mant),
    .out_exp(inv_exp),
    .out_aux(inv_sqrt_aux_unused)
);

// the wide components wait for the rounded mantissa (stage p1), the zero flag for the rounded
// products (stage p5), beside which it enters the output register; aux waits beside the whole
// block
localparam integer COMPONENTS_WIDTH = 3 * MUL_WIDE;
wire [COMPONENTS_WIDTH-1:0] components_p1;
wire zero_p5;

delay_line #(.WIDTH(COMPONENTS_WIDTH), .DEPTH(INV_SQRT_CYCLE + 1 - 7)) components_delay (
    .clk(clk),
    .ce(ce),
    .in_data({x_wide_q7, y_wide_q7, z_wide_q7}),
    .out_data(components_p1)
);

delay_line #(.WIDTH(1), .DEPTH(INV_SQRT_CYCLE + 2 + MULTIPLY_LATENCY - 5)) zero_delay (
    .clk(clk),
    .ce(ce),
    .in_data(zero_q5),
    .out_data(zero_p5)
);

delay_line #(.WIDTH(AUX_WIDTH), .DEPTH(LATENCY)) aux_delay (
    .clk(clk),
    .ce(ce),
    .in_data(in_aux),
    .out_data(out_aux)
);

// stage p1: the mantissa (Q2.30, in (1, 2]) rounded half up to an unsigned LENGTH_WIDTH - 1 bits
// at 2^-(L-2); 2 exactly saturates one LSB below
reg [LENGTH_WIDTH-2:0] mant_length_p1;
reg [3:0] exp_p1;

always @(posedge clk) begin
    if (ce) begin
        mant_length_p1 <= (LENGTH_WIDTH - 1)'(round_to_operand(64'(inv_mant),
                                                               32 - LENGTH_WIDTH, LENGTH_WIDTH));
        exp_p1 <= inv_exp;
    end
end

// stages p2 to p4: each wide component times the narrow mantissa, one DSP each; the exponent
// waits beside them
localparam integer PRODUCT_WIDTH = MUL_WIDE + LENGTH_WIDTH;
wire signed [MUL_WIDE-1:0] x_wide_p1 = components_p1[2 * MUL_WIDE +: MUL_WIDE];
wire signed [MUL_WIDE-1:0] y_wide_p1 = components_p1[MUL_WIDE +: MUL_WIDE];
wire signed [MUL_WIDE-1:0] z_wide_p1 = components_p1[0 +: MUL_WIDE];
wire signed [LENGTH_WIDTH-1:0] mant_signed_p1 = $signed({1'b0, mant_length_p1});
wire signed [PRODUCT_WIDTH-1:0] x_scaled_p4, y_scaled_p4, z_scaled_p4;
wire [3:0] exp_p4;

pipelined_multiply #(.A_WIDTH(MUL_WIDE), .B_WIDTH(LENGTH_WIDTH), .SPLIT(MUL_SPLIT)) x_scale (
    .clk(clk), .ce(ce), .in_a(x_wide_p1), .in_b(mant_signed_p1), .out_product(x_scaled_p4)
);
pipelined_multiply #(.A_WIDTH(MUL_WIDE), .B_WIDTH(LENGTH_WIDTH), .SPLIT(MUL_SPLIT)) y_scale (
    .clk(clk), .ce(ce), .in_a(y_wide_p1), .in_b(mant_signed_p1), .out_product(y_scaled_p4)
);
pipelined_multiply #(.A_WIDTH(MUL_WIDE), .B_WIDTH(LENGTH_WIDTH), .SPLIT(MUL_SPLIT)) z_scale (
    .clk(clk), .ce(ce), .in_a(z_wide_p1), .in_b(mant_signed_p1), .out_product(z_scaled_p4)
);

delay_line #(.WIDTH(4), .DEPTH(MULTIPLY_LATENCY)) exponent_delay (
    .clk(clk),
    .ce(ce),
    .in_data(exp_p1),
    .out_data(exp_p4)
);

// stage p5: out = x_wide 2^-(W-1) mant_length 2^-(L-2) 2^exp in Q1.31, rounded half up. The
// sum of squares is at least 2^27, so exp is 0 or 1 and the rounding shift W + L - 33 - exp one
// of two: a mux and a short add (round half up is (p >> (d - 1) + 1) >> 1), not a barrel shift
// and a 64-bit add
localparam integer OUT_SHIFT = PRODUCT_WIDTH - 33;  // exp = 0; at least 4 since W + L >= 37
localparam integer HALVES_WIDTH = PRODUCT_WIDTH - OUT_SHIFT + 2;  // 35 bits, signed

function signed [HALVES_WIDTH-1:0] round_scaled(input signed [PRODUCT_WIDTH-1:0] product,
                                                input exp_is_one);
    reg signed [HALVES_WIDTH-1:0] halves;
    begin
        halves = exp_is_one ? HALVES_WIDTH'(product >>> (OUT_SHIFT - 2))
                            : HALVES_WIDTH'(product >>> (OUT_SHIFT - 1));
        round_scaled = (halves + 1) >>> 1;
    end
endfunction

reg signed [HALVES_WIDTH-1:0] x_rounded_p5, y_rounded_p5, z_rounded_p5;

always @(posedge clk) begin
    if (ce) begin
        x_rounded_p5 <= round_scaled(x_scaled_p4, exp_p4[0]);
        y_rounded_p5 <= round_scaled(y_scaled_p4, exp_p4[0]);
        z_rounded_p5 <= round_scaled(z_scaled_p4, exp_p4[0]);
    end
end

// stage p6, the output register: saturated to +-(1 - 2^-31) by bit tests, not compares, which
// would chain into the rounding's carry chain (rule 2 of docs/design.md); v = 0 gives (0, 0, 1).
// Above ONE or below -2^31 the bits above 31 are not all equal to the sign; exactly -2^31
// becomes -ONE, which differs from rounded[31:0] in bit 0 alone, so the 31-bit zero test
// decides that bit and nothing else (it set every bit's select, six LUT levels with their
// routes into the output register, a paper-top binder)
function signed [31:0] saturate_q31(input signed [HALVES_WIDTH-1:0] rounded);
    if (!rounded[HALVES_WIDTH-1] && |rounded[HALVES_WIDTH-2:31])
        saturate_q31 = ONE;
    else if (rounded[HALVES_WIDTH-1] && !(&rounded[HALVES_WIDTH-2:31]))
        saturate_q31 = -ONE;
    else
        saturate_q31 = {rounded[31:1],
                        rounded[0] | (rounded[HALVES_WIDTH-1] && rounded[30:0] == 31'd0)};
endfunction

always @(posedge clk) begin
    if (ce) begin
        out_x <= zero_p5 ? 32'sd0 : saturate_q31(x_rounded_p5);
        out_y <= zero_p5 ? 32'sd0 : saturate_q31(y_rounded_p5);
        out_z <= zero_p5 ? ONE : saturate_q31(z_rounded_p5);
    end
end

wire unused = &{1'b0, sum_sq_q11[SUM_WIDTH-32:0], inv_sqrt_aux_unused, exp_p4[3:1],
                x_sq_q10[SUM_WIDTH-1:SQUARE_WIDTH], y_sq_q10[SUM_WIDTH-1:SQUARE_WIDTH],
                z_sq_q10[SUM_WIDTH-1:SQUARE_WIDTH]};

endmodule

`resetall
