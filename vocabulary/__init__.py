"""The environment's vocabulary: what its components say to each other (the run's configuration,
the traffic profiles, the checkers a run connects, the monitors' messages)."""
