"""The environment's checkers: in-order bit-exact scoreboard, accuracy against float64, latency."""
