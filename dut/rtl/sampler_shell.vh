// The AXI-Stream shell's sizes (axis_pipeline_shell): after the datapath, the output FIFO's
// write (into its head's slot), then the output register; the FIFO holds every beat outstanding
// (datapath + SHELL_LATENCY cycles each under a ready sink) and one more, so that
// s_axis_tready stays high at II = 1, rounded up to a power of two (its addresses wrap).
// Included inside the body of each wrapper that instantiates the shell.

localparam integer SHELL_LATENCY = 2;

function integer shell_fifo_depth(input integer pipeline_latency);
    shell_fifo_depth = 1 << $clog2(pipeline_latency + SHELL_LATENCY + 1);
endfunction
