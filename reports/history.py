"""Trends across commits: each regression (and each passing gate) appends one record to a history
file (JSON lines): the commit and date, pass/fail per run, each cover point's share of bins at
goal, the tests' outcomes and the wall time. The report draws them against the commits and
flags a drop (reports/sections/history.py).

    python -m sampler_uvm.reports.history append --kind regression|gate [--seconds S]
        [--history build/history.jsonl] [--env build/env]

CI keeps the history between runs by caching the file (its path is --history).
"""

from __future__ import annotations

import argparse
import json
import sys
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import yaml

from sampler_uvm.coverage.points import ALL_POINTS
from sampler_uvm.reports import results
from sampler_uvm.reports.page import git_revision

HISTORY_FILE = Path("build") / "history.jsonl"
KINDS = ("regression", "gate")


def coverage_by_point(database: dict) -> dict[str, float]:
    """Each cover point's fraction of bins at goal (0 for a point never sampled)."""
    shares = {}
    for point in ALL_POINTS.values():
        hits = database.get(point.name, {}).get("bins:_hits", {})
        at_goal = sum(1 for label in point.labels if hits.get(label, hits.get(str(label), 0))
                      >= point.goal)
        shares[point.name] = round(at_goal / len(point.bins), 4)
    return shares


def record(kind: str, env_dir: Path, seconds: float | None) -> dict[str, Any]:
    """The record of the run that just ended: its regression's runs and merged coverage (for a
    regression) and the last pytest run's outcomes."""
    entry: dict[str, Any] = {"kind": kind, "commit": git_revision(),
                             "date": datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC"),
                             "seconds": seconds}
    outcomes = results.read(results.OUTCOMES)
    if outcomes is not None:
        tests = outcomes["tests"].values()
        entry["tests"] = {outcome: sum(1 for t in tests if t["outcome"] == outcome)
                          for outcome in ("passed", "failed", "skipped")}
    if kind == "regression":
        summary_file = env_dir / "regression.json"
        if summary_file.is_file():
            summary = json.loads(summary_file.read_text())
            entry["runs"] = {f"{r['case']} seed {r['seed']} {r['rtl']}": r["passed"]
                             for r in summary["runs"]}
        merged = env_dir / "coverage" / "merged.yml"
        if merged.is_file():
            entry["coverage"] = coverage_by_point(yaml.safe_load(merged.read_text()))
    return entry


def load(path: Path) -> list[dict[str, Any]]:
    """Every record of a history file, oldest first; a line that is not JSON is an error that
    names it."""
    if not path.is_file():
        return []
    entries = []
    for number, line in enumerate(path.read_text().splitlines(), 1):
        if line.strip():
            try:
                entries.append(json.loads(line))
            except json.JSONDecodeError as error:
                raise ValueError(f"{path}:{number} is not a history record: {error}") from error
    return entries


def drops(entries: list[dict[str, Any]]) -> list[str]:
    """What fell between the last two records of a kind: a run's pass rate, a cover point's
    share at goal, the tests passed."""
    found = []
    for kind in KINDS:
        mine = [e for e in entries if e["kind"] == kind]
        if len(mine) < 2:
            continue
        before, after = mine[-2], mine[-1]
        where = f"{kind} at {after['commit']} (after {before['commit']})"
        for name, share in after.get("coverage", {}).items():
            old = before.get("coverage", {}).get(name)
            if old is not None and share < old:
                found.append(f"{where}: {name} {old:.0%} -> {share:.0%} of bins at goal")
        rate_before, rate_after = pass_rate(before), pass_rate(after)
        if rate_before is not None and rate_after is not None and rate_after < rate_before:
            found.append(f"{where}: runs passed {rate_before:.0%} -> {rate_after:.0%}")
        failed_before = before.get("tests", {}).get("failed", 0)
        failed_after = after.get("tests", {}).get("failed", 0)
        if failed_after > failed_before:
            found.append(f"{where}: failed tests {failed_before} -> {failed_after}")
    return found


def pass_rate(entry: dict[str, Any]) -> float | None:
    runs = entry.get("runs")
    return sum(runs.values()) / len(runs) if runs else None


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    append = sub.add_parser("append", help="append the record of the run that just ended")
    append.add_argument("--kind", choices=KINDS, required=True)
    append.add_argument("--seconds", type=float, help="the run's wall time")
    append.add_argument("--history", type=Path, default=HISTORY_FILE)
    append.add_argument("--env", type=Path, default=Path("build") / "env")
    args = parser.parse_args(argv)
    if args.seconds is not None and args.seconds < 0:
        print(f"history: --seconds {args.seconds} is negative", file=sys.stderr)
        return 2
    try:
        entries = load(args.history)
    except ValueError as error:
        print(f"history: {error}", file=sys.stderr)
        return 2
    entry = record(args.kind, args.env, args.seconds)
    args.history.parent.mkdir(parents=True, exist_ok=True)
    with args.history.open("a") as stream:
        stream.write(json.dumps(entry, sort_keys=True) + "\n")
    print(f"history: record {len(entries) + 1} of {args.history} ({args.kind} at "
          f"{entry['commit']})")
    for line in drops([*entries, entry]):
        print(f"  DROP {line}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
