"""Functional coverage of the sampler (issue 3)."""
