"""Functional coverage of the sampler."""
