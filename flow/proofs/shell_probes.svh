// The probe wires of axis_pipeline_shell's state, included by each formal top that holds the
// shell (flow/formal.py connects them to the shell's signals after flattening) and read by
// shell_handshake.sv; probe_stored is the FIFO's count it gives back.
(* keep *) wire [ADDRESS_BITS:0]   probe_outstanding, probe_unfetched;
(* keep *) wire [2:0]              probe_placed;
(* keep *) wire [ADDRESS_BITS-1:0] probe_write_address, probe_fetch_address, probe_read_address;
(* keep *) wire [3:0]              probe_slot_valid;
(* keep *) wire                    probe_none_unfetched;
(* keep *) wire                    probe_fetched_valid, probe_landing_valid;
(* keep *) wire [1:0]              probe_fetched_slot, probe_landing_slot;
wire [ADDRESS_BITS:0] probe_stored;
