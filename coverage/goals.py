"""Coverage goals: the minimum hits of each bin, in one place. A bin name is the cocotb-coverage
path of its cover point plus the bin label; a goal on a cover point applies to all its bins.

The gate (tests/test_env.py) merges the coverage of its runs and fails on any bin below goal,
naming it; nox -s coverage does the same over a whole regression and writes the HTML report.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

# cover point (or "cover point/bin") -> minimum hits per bin
GOALS: dict[str, int] = {
    "sampler.u0.uniform": 20,
    "sampler.u1.uniform": 20,
    "sampler.u0.boundary": 1,
    "sampler.u1.boundary": 1,
    "sampler.alpha": 5,
    "sampler.view": 5,
    "sampler.error": 1,
    "sampler.handshake": 1,
    "sampler.reset.cycles": 1,
    "sampler.reset.situation": 1,
    "sampler.cross.reset": 1,
    "sampler.cross.u1_alpha": 1,
    "sampler.cross.u1_view": 1,
}


def goal_of(cover_point: str, bin_label: str) -> int:
    return GOALS.get(f"{cover_point}/{bin_label}", GOALS.get(cover_point, 0))


def unmet_goals(database: Mapping[str, Any]) -> list[str]:
    """'cover point/bin: hits < goal' for every bin below its goal, in a coverage database: the
    YAML export (a dict) or the live cocotb-coverage coverage_db."""
    missing = []
    for name in GOALS:
        if "/" in name:
            continue
        if name not in database:
            missing.append(f"{name}: never sampled")
            continue
        entry = database[name]
        hits = entry["bins:_hits"] if isinstance(entry, dict) else entry.detailed_coverage
        for label, count in hits.items():
            goal = goal_of(name, str(label))
            if count < goal:
                missing.append(f"{name}/{label}: {count} < {goal}")
    return missing
