"""Batch coverage counting (coverage/bins.py add_hits) against cocotb-coverage's own
one-call-per-sample sampling of the same labels."""

from __future__ import annotations

import numpy as np
from cocotb_coverage.coverage import CoverCross, CoverPoint, coverage_db

from sampler_uvm.coverage.bins import add_hits

BINS_A = ["a0", "a1", "a2"]
BINS_B = ["b0", "b1"]


def _items(prefix: str):
    return (CoverPoint(f"{prefix}.a", bins=BINS_A), CoverPoint(f"{prefix}.b", bins=BINS_B),
            CoverCross(f"{prefix}.cross", items=[f"{prefix}.a", f"{prefix}.b"]))


def test_add_hits_equals_per_sample_sampling(sampler_seed):
    rng = np.random.default_rng(sampler_seed)
    labels_a = [BINS_A[k] if k < 3 else None for k in rng.integers(0, 4, 500)]
    labels_b = [BINS_B[k] if k < 2 else "not a bin" for k in rng.integers(0, 3, 500)]

    @CoverPoint("per_sample.a", xf=lambda a, b: a, bins=BINS_A)
    @CoverPoint("per_sample.b", xf=lambda a, b: b, bins=BINS_B)
    @CoverCross("per_sample.cross", items=["per_sample.a", "per_sample.b"])
    def sample(a, b):
        """One sample of both points and their cross, the library's way."""

    for a, b in zip(labels_a, labels_b, strict=True):
        sample(a, b)
    point_a, point_b, cross = _items("batched")
    add_hits(point_a, labels_a)
    add_hits(point_b, labels_b)
    add_hits(cross, list(zip(labels_a, labels_b, strict=True)))
    for name in ("a", "b", "cross"):
        expected, actual = coverage_db[f"per_sample.{name}"], coverage_db[f"batched.{name}"]
        assert dict(actual.detailed_coverage) == dict(expected.detailed_coverage), name
        assert actual.coverage == expected.coverage, name
    assert coverage_db["batched"].coverage == coverage_db["per_sample"].coverage
