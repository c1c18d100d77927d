"""Benchmarks: each prints its figures beside its baseline, as a ratio, in one run."""
