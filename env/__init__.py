"""UVM-lite environment: AXI-Stream agents, the environment and its tests, runner, regression."""
