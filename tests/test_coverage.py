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


def test_every_request_bin_steers_a_request_into_itself(sampler_seed):
    """Each bin of coverage/points.py rewrites a random request so that the coverage model's own
    labelling puts it in that bin, at both port levels (at the top through the inverted chain):
    the coverage-driven sequence asks bins, and a bin's range that disagreed with the labels
    would leave its goal unreachable."""
    from sampler_uvm.coverage import points
    from sampler_uvm.coverage import sampler_coverage as cov
    from sampler_uvm.coverage.bins import u_labels
    from sampler_uvm.dut import model, ports
    from sampler_uvm.sequences import stimulus

    rng = np.random.default_rng(sampler_seed)
    for level in (ports.TOP, ports.GGX_BLOCK):
        for point in [*points.REQUEST_POINTS, points.CROSSES["sampler.cross.u1_alpha"],
                      points.CROSSES["sampler.cross.u1_view"]]:
            for bin_ in point.bins:
                arrays = stimulus.random_requests(level, rng, 4)
                assert bin_.steer(arrays, 2, rng, level), f"{point.name}/{bin_.label}"
                row = {k: v[2:3] for k, v in arrays.items()}
                if level.u_given:
                    u0, u1 = row["u0"], row["u1"]
                else:
                    u0, u1 = model.scrambled_sobol(row["sample_index"], row["pixel_id"])
                uniform0, boundary0 = u_labels(u0)
                uniform1, boundary1 = u_labels(u1)
                seen = {"sampler.u0.uniform": uniform0[0], "sampler.u0.boundary": boundary0[0],
                        "sampler.u1.uniform": uniform1[0], "sampler.u1.boundary": boundary1[0],
                        "sampler.alpha": cov.alpha_labels(row["alpha"])[0],
                        "sampler.view": cov.view_labels(row["wi"])[0],
                        "sampler.error": cov.error_labels(row["alpha"], row["wi"])[0]}
                wanted = (dict(zip(point.crossed, point.labels[point.bins.index(bin_)],
                                   strict=True)) if point.crossed
                          else {point.name: bin_.label})
                for name, label in wanted.items():
                    assert seen[name] == label, (
                        f"{level.name}: {point.name}/{bin_.label} steered a request into "
                        f"{name} {seen[name]!r}, expected {label!r}; seed {sampler_seed}")
