"""Coverage goals: each bin's minimum hits, read from its cover point (coverage/points.py), and
the bins of a coverage database below them, as values the coverage-driven sequence can steer.

The gate (tests/test_env.py) merges the coverage of its runs and fails on any bin below goal,
naming it; nox -s coverage does the same over a whole regression and writes the HTML report.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from sampler_uvm.coverage.points import ALL_POINTS, Bin, Point


def goal_of(cover_point: str) -> int:
    point = ALL_POINTS.get(cover_point)
    return point.goal if point else 0


@dataclass(frozen=True)
class Gap:
    """A bin below its goal (bin None: the point was never sampled)."""

    point: Point
    bin: Bin | None
    label: object
    hits: int

    def __str__(self) -> str:
        if self.bin is None:
            return f"{self.point.name}: never sampled"
        return f"{self.point.name}/{self.label}: {self.hits} < {self.point.goal}"


def unmet_bins(database: Mapping[str, Any]) -> list[Gap]:
    """Every bin below its goal in a coverage database: the YAML export (a dict) or the live
    cocotb-coverage coverage_db."""
    gaps = []
    for point in ALL_POINTS.values():
        if point.name not in database:
            gaps.append(Gap(point, None, None, 0))
            continue
        entry = database[point.name]
        hits = entry["bins:_hits"] if isinstance(entry, dict) else entry.detailed_coverage
        for label, count in hits.items():
            if count < point.goal:
                gaps.append(Gap(point, point.bin(label), label, count))
    return gaps


def unmet_goals(database: Mapping[str, Any]) -> list[str]:
    """'cover point/bin: hits < goal' for every bin below its goal."""
    return [str(gap) for gap in unmet_bins(database)]
