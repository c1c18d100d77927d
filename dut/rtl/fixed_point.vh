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
