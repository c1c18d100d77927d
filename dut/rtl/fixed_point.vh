// Bit helpers shared by the fixed-point blocks. Included inside module bodies.

function [6:0] bit_length64(input [63:0] value);
    // position of the leading one plus one; 0 for 0
    integer i;
    begin
        bit_length64 = 7'd0;
        for (i = 0; i < 64; i = i + 1)
            if (value[i])
                bit_length64 = i[6:0] + 7'd1;
    end
endfunction

function [31:0] reverse32(input [31:0] value);
    integer i;
    begin
        for (i = 0; i < 32; i = i + 1)
            reverse32[i] = value[31 - i];
    end
endfunction

// value / 2^drop rounded half up, floor(value / 2^drop + 1/2), drop >= 1. Every narrowed
// operand and result is rounded, not truncated: truncation biases each by half an LSB, and
// bias does not average out under Monte Carlo.
function signed [63:0] half_up_bias(input integer drop);
    // what round_half_up adds before its shift, 2^(drop - 1) (0 for drop = 0): a rounding by a
    // variable shift splits into two stages, the bias (an add) and the shift (a barrel
    // shifter), which chained bind the clock. Decoded from drop itself and halved (a logical
    // shift), not from drop - 1: a subtract before the decoder chains a carry into the add
    half_up_bias = (64'sd1 <<< drop) >> 1;
endfunction

function signed [63:0] round_half_up(input signed [63:0] value, input integer drop);
    round_half_up = (value + half_up_bias(drop)) >>> drop;
endfunction

// round_half_up into a signed operand of `bits` bits (a multiplier port): a value that rounds
// up past the largest saturates there; callers' values never fall below the smallest
function signed [63:0] round_to_operand(input signed [63:0] value, input integer drop,
                                        input integer bits);
    reg signed [63:0] rounded;
    begin
        rounded = round_half_up(value, drop);
        round_to_operand = (rounded > (64'sd1 <<< (bits - 1)) - 64'sd1)
                           ? (64'sd1 <<< (bits - 1)) - 64'sd1 : rounded;
    end
endfunction
