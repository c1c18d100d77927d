// Field offsets of the AXI-Stream ports of axis_vndf_sampler (top) and axis_ggx_vndf (block):
// the layout dut/ports.py describes for every packer and unpacker; tests/test_ports.py checks
// that the two agree. Included inside a module body, so the names are local to it; each level
// uses only its own fields, hence the lint waiver for the others.
/* verilator lint_off UNUSEDPARAM */
// Every field is 32 bits wide except the block's tag (AUX_WIDTH, 64 by default) and the error.

// requests: s_axis_tdata
localparam integer REQ_SAMPLE_INDEX_LSB = 0;  // top
localparam integer REQ_PIXEL_ID_LSB = 32;     // top
localparam integer REQ_U0_LSB = 0;            // block
localparam integer REQ_U1_LSB = 32;           // block
// requests: s_axis_tuser, both levels
localparam integer REQ_ALPHA_LSB = 0;
localparam integer REQ_WI_X_LSB = 32;
localparam integer REQ_WI_Y_LSB = 64;
localparam integer REQ_WI_Z_LSB = 96;
localparam integer REQ_TAG_LSB = 128;         // block
// responses: m_axis_tdata, both levels
localparam integer RESP_M_X_LSB = 0;
localparam integer RESP_M_Y_LSB = 32;
localparam integer RESP_M_Z_LSB = 64;
localparam integer RESP_PAD_LSB = 96;
// responses: m_axis_tuser
localparam integer RESP_SAMPLE_INDEX_LSB = 0;  // top
localparam integer RESP_PIXEL_ID_LSB = 32;     // top
localparam integer RESP_TAG_LSB = 0;           // block
localparam integer RESP_ERROR_LSB = 64;        // both levels
/* verilator lint_on UNUSEDPARAM */
