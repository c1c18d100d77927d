"""UVM-lite components: AXI-Stream agents, protocol checkers, config and base tests (issue 3)."""
