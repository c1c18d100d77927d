"""The flow: how the design in dut/ is built, simulated in batch, synthesised, linted, mutated and
proven (toolchain, batch and its harness, synth, lint, mutate, formal and its proofs,
equivalence). One layer above the design and below the statistics that run it."""
