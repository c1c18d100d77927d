// The probe wires of axis_pipeline_shell's state, included by each formal top that holds the
// shell (flow/formal.py connects them to the shell's signals after flattening), and their
// connections to shell_handshake.sv's ports (SHELL_PROBE_PORTS, in its instance); probe_stored
// is the FIFO's count it gives back.
(* keep *) wire [ADDRESS_BITS:0]   probe_outstanding, probe_unfetched;
(* keep *) wire [2:0]              probe_placed;
(* keep *) wire [ADDRESS_BITS-1:0] probe_write_address, probe_fetch_address, probe_read_address;
(* keep *) wire [3:0]              probe_slot_valid;
(* keep *) wire                    probe_none_unfetched;
(* keep *) wire                    probe_fetched_valid, probe_landing_valid;
(* keep *) wire [1:0]              probe_fetched_slot, probe_landing_slot;
wire [ADDRESS_BITS:0] probe_stored;
`define SHELL_PROBE_PORTS \
    .outstanding(probe_outstanding), .stored(probe_stored), .unfetched(probe_unfetched), \
    .none_unfetched(probe_none_unfetched), .placed(probe_placed), \
    .write_address(probe_write_address), .fetch_address(probe_fetch_address), \
    .read_address(probe_read_address), .slot_valid(probe_slot_valid), \
    .fetched_valid(probe_fetched_valid), .fetched_slot(probe_fetched_slot), \
    .landing_valid(probe_landing_valid), .landing_slot(probe_landing_slot),
