"""Tests ranked by what they add: from a regression's per-run coverage databases, each run's unique
contribution (the bins at goal with every run that are below it without this one), and a greedy
smallest set of (case, seed) runs whose summed hits reach every bin the whole regression reaches.

    python -m sampler_uvm.env.rank [--out build/env]        # nox -s rank

It reads OUT/regression.json (each run's row names its coverage database), prints the ranking
and writes OUT/rank.json, the quick plan that `python -m sampler_uvm.env.regression --quick`
runs. A bin counts as reached when the summed hits meet its point's goal, as the coverage goals
judge it, so a set that reaches the same bins closes the same goals.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import yaml

from sampler_uvm.coverage.points import ALL_POINTS

RANK_FILE = "rank.json"
Bin = tuple[str, str]  # (cover point, bin label)


@dataclass(frozen=True)
class Run:
    case: str
    seed: int
    rtl: str
    seconds: float
    hits: dict[Bin, int]

    @property
    def name(self) -> str:
        return f"{self.case} seed {self.seed} ({self.rtl})"


def hits_of(database: dict) -> dict[Bin, int]:
    found = {}
    for point in ALL_POINTS.values():
        entry = database.get(point.name)
        if entry is not None:
            for label, count in entry["bins:_hits"].items():
                found[(point.name, str(label))] = int(count)
    return found


def reached(runs: list[Run]) -> set[Bin]:
    """The bins whose summed hits over runs meet their point's goal."""
    total: Counter[Bin] = Counter()
    for run in runs:
        total.update(run.hits)
    return {b for b, count in total.items() if count >= ALL_POINTS[b[0]].goal}


def unique_contribution(runs: list[Run]) -> dict[str, set[Bin]]:
    every = reached(runs)
    return {run.name: every - reached([r for r in runs if r is not run]) for run in runs}


def greedy_set(runs: list[Run]) -> list[Run]:
    """Runs added one at a time, each the one that reaches the most bins not yet reached (the
    shorter on a tie), until the set reaches what all of them do."""
    target = reached(runs)
    chosen: list[Run] = []
    while reached(chosen) != target:
        base = len(reached(chosen) & target)
        best = max((r for r in runs if r not in chosen),
                   key=lambda r: (len(reached([*chosen, r]) & target) - base, -r.seconds))
        chosen.append(best)
    return chosen


def load_runs(out: Path) -> list[Run]:
    """The passing runs of the regression under out, with their coverage databases."""
    summary_file = out / "regression.json"
    if not summary_file.is_file():
        raise ValueError(f"no {summary_file}: run a regression first (nox -s regression)")
    runs = []
    for row in json.loads(summary_file.read_text())["runs"]:
        path = row.get("coverage_file")
        if not row["passed"] or path is None:
            continue
        if not Path(path).is_file():
            raise ValueError(f"{summary_file} names {path}, which is missing")
        runs.append(Run(row["case"], row["seed"], row["config"], row["seconds"],
                        hits_of(yaml.safe_load(Path(path).read_text()))))
    if not runs:
        raise ValueError(f"{summary_file} has no passing run with a coverage database")
    return runs


def main(argv: list[str] | None = None) -> int:
    from sampler_uvm.env.runner import default_build_root

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=default_build_root())
    args = parser.parse_args(argv)
    try:
        runs = load_runs(args.out)
    except ValueError as error:
        print(f"rank: {error}", file=sys.stderr)
        return 2
    every = reached(runs)
    unique = unique_contribution(runs)
    print(f"{len(runs)} runs reach {len(every)} of {sum(len(p.bins) for p in ALL_POINTS.values())}"
          " bins at goal\n")
    print(f"{'run':70s} {'reached':>8s} {'unique':>7s} {'seconds':>8s}")
    for run in sorted(runs, key=lambda r: -len(unique[r.name])):
        print(f"{run.name:70s} {len(reached([run])):8d} {len(unique[run.name]):7d} "
              f"{run.seconds:8.1f}")
    chosen = greedy_set(runs)
    seconds = sum(r.seconds for r in chosen)
    print(f"\nminimal set (greedy): {len(chosen)} of {len(runs)} runs, {seconds:.0f} s of "
          f"{sum(r.seconds for r in runs):.0f} s, reaching the same {len(reached(chosen))} bins:")
    for run in chosen:
        print(f"  {run.name}")
    plan = {"reached_bins": len(every),
            "runs": [{"case": r.case, "seed": r.seed, "rtl": r.rtl} for r in chosen]}
    (args.out / RANK_FILE).write_text(json.dumps(plan, indent=1) + "\n")
    print(f"quick plan: {args.out / RANK_FILE} (python -m sampler_uvm.env.regression --quick)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
