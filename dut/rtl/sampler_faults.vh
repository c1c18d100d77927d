// Fault injection for the proofs that the environment's checkers fire (tests/test_faults.py).
// Only a build with SAMPLER_FAULTS defined has faults, never a synthesis: then every module that
// includes this header reads the fault to inject from the plusarg +sampler_fault=N at time 0,
// and `FAULT(N) is true at the sites of fault N. Without the define `FAULT(N) is 1'b0 and every
// site is the plain RTL. The numbers are those of dut/faults.py (tests/test_faults.py checks
// that the two agree). Included inside a module body.
`ifndef SAMPLER_FAULTS_VH
`define SAMPLER_FAULTS_VH
`ifdef SAMPLER_FAULTS
`define FAULT(n) (sampler_fault == (n))
`else
`define FAULT(n) 1'b0
`endif
`define FAULT_U_READ_AS_SIGNED 1
`define FAULT_SHIM_ONE_CYCLE_LATE 2
`define FAULT_READY_WITHOUT_CREDIT 3
`define FAULT_TVALID_FLICKER 4
`define FAULT_READY_EXTRA_STALL 5
`define FAULT_FIFO_KEPT_THROUGH_RESET 6
`define FAULT_BEAT_TAKEN_IN_RESET 7
`define FAULT_LATENCY_PLUS_ONE 8
`define FAULT_II_BUBBLE 9
`define FAULT_TLAST_DROPPED 10
`define FAULT_ERROR_FLIPPED 11
`define FAULT_HANG 12
`define FAULT_PAYLOAD_CHANGES_WHILE_HELD 13
`define FAULT_INVENTED_RESPONSE 14
`define FAULT_COMBINATIONAL_READY 15
`define FAULT_TVALID_X 16
`endif
`ifdef SAMPLER_FAULTS
integer sampler_fault;
initial if (!$value$plusargs("sampler_fault=%d", sampler_fault)) sampler_fault = 0;
`endif
