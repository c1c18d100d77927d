// The visible guard's cycles (ggx_vndf.v, VISIBLE_GUARD): the floors' products, their sum, the
// test; none without it. Included inside module bodies after sampler_latency.vh (for
// MULTIPLY_LATENCY) by the modules that hold the guard, so the blocks without one keep their
// text (and their recorded rows) as synthesis reads it.
function integer ggx_visible_guard_cycles(input integer visible_guard);
    ggx_visible_guard_cycles = (visible_guard != 0) ? MULTIPLY_LATENCY + 2 : 0;
endfunction
