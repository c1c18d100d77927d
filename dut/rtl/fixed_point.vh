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
// up past the largest saturates there; callers' values never fall below the smallest. Whether it
// saturates is read off the value's own bits, beside the add, not by a compare after it: the
// value is at least 2^(bits - 1 + drop) - 2^(drop - 1) when a bit at 2^(bits - 1 + drop) or above
// is set or every bit from there down to the rounding bit 2^(drop - 1) is, so no compare's carry
// chain follows the add's (rule 2 of docs/design.md).
function signed [63:0] round_to_operand(input signed [63:0] value, input integer drop,
                                        input integer bits);
    reg signed [63:0] below_top, rounding_run;
    begin
        below_top = (64'sd1 <<< (bits - 1 + drop)) - 64'sd1;
        rounding_run = below_top & ~(half_up_bias(drop) - 64'sd1);
        if (drop >= 1 && !value[63]
            && ((value & ~below_top) != 64'sd0 || (value & rounding_run) == rounding_run))
            round_to_operand = (64'sd1 <<< (bits - 1)) - 64'sd1;
        else
            round_to_operand = round_half_up(value, drop);
    end
endfunction

// A variable shift split over two stages, by its amount's multiple of 8 and then by the rest: a
// 64-bit barrel shifter by all of an amount's bits in one cycle bound every block that had one
// (the amount fans out to 64 mux trees). Arithmetic to the right: two floor shifts are one.
function signed [63:0] shift_by_bytes(input signed [63:0] value, input left, input [3:0] bytes);
    shift_by_bytes = left ? value <<< {bytes, 3'd0} : value >>> {bytes, 3'd0};
endfunction

function signed [63:0] shift_by_rest(input signed [63:0] value, input left, input [2:0] rest);
    shift_by_rest = left ? value <<< rest : value >>> rest;
endfunction

// A leading-one search over 64 bits split over two stages, per byte and then from the highest
// byte holding a one (rule 2 of docs/design.md). What it finds is
// an entry of `entries`, 8 bits per leading-one position (a shift, say), so the search gives the
// entry itself with no subtract after it; the entries are a constant the caller builds.
function [7:0] byte_leading_entry(input [7:0] bits, input integer base, input [511:0] entries);
    integer j;
    begin
        byte_leading_entry = 8'd0;
        for (j = 0; j < 8; j = j + 1)
            if (bits[j])
                byte_leading_entry = entries[8 * (base + j) +: 8];
    end
endfunction

// the entry of the highest byte holding a one; `none` when no byte holds one
function [7:0] highest_byte_entry(input [63:0] byte_entries, input [7:0] byte_ones,
                                  input [7:0] none);
    integer g;
    begin
        highest_byte_entry = none;
        for (g = 0; g < 8; g = g + 1)
            if (byte_ones[g])
                highest_byte_entry = byte_entries[8 * g +: 8];
    end
endfunction
