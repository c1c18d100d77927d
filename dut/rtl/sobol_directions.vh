// Joe-Kuo direction numbers of the first two Sobol dimensions (ALGORITHMS.md section 1), as a
// constant function: dim 0 is v_k = 2^(31 - k) (van der Corput), dim 1 is v_0 = 2^31,
// v_k = v_(k-1) ^ (v_(k-1) >> 1). Included inside module bodies.

function [31:0] sobol_direction(input integer dim, input integer k);
    integer i;
    begin
        sobol_direction = 32'h80000000;
        for (i = 0; i < k; i = i + 1)
            sobol_direction = (dim == 0) ? (sobol_direction >> 1)
                                         : (sobol_direction ^ (sobol_direction >> 1));
    end
endfunction

// Eq. 2 of the paper: XOR of the direction numbers selected by the set bits of index.
function [31:0] sobol_point(input integer dim, input [31:0] index);
    integer k;
    begin
        sobol_point = 32'd0;
        for (k = 0; k < 32; k = k + 1)
            if (index[k])
                sobol_point = sobol_point ^ sobol_direction(dim, k);
    end
endfunction
