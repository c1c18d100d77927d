"""The benchmarks' figures in one table: each bench records what it measured (with its spread,
its baseline and its target) for the report's build/results/, and this prints them all, with
the last gate's wall time from the history file.

    python -m sampler_uvm.benches.figures        # after nox -s bench (its last step)
"""

from __future__ import annotations

import argparse
import json
from dataclasses import asdict, dataclass
from pathlib import Path

from sampler_uvm.benches import timing
from sampler_uvm.reports import history, results

BENCHES = ("bench_model", "bench_batch", "bench_env", "bench_builds", "bench_discrepancy",
           "bench_samplers")


@dataclass(frozen=True)
class Figure:
    """One measured figure: its median and spread, the baseline it is set beside, and its target
    (at_least or at_most) with, where it is missed, the measured reason."""

    name: str
    value: float
    unit: str
    spread: tuple[float, float] | None = None
    baseline: str | None = None
    baseline_value: float | None = None
    target: float | None = None
    at_most: bool = False  # the target is a ceiling (seconds), not a floor
    reason: str | None = None  # why a missed target cannot be met, as measured

    @property
    def met(self) -> bool | None:
        if self.target is None:
            return None
        return self.value <= self.target if self.at_most else self.value >= self.target


def rate_figure(name: str, measured: timing.Timing, baseline: str | None = None,
                baseline_timing: timing.Timing | None = None, target: float | None = None,
                reason: str | None = None) -> Figure:
    """A samples/s figure from interleaved timings."""
    return Figure(name, measured.rate, "samples/s", (measured.rate_min, measured.rate_max),
                  baseline, baseline_timing.rate if baseline_timing else None, target,
                  reason=reason)


def record(bench: str, figures: list[Figure], reproduce: str) -> Path:
    """Keep a bench's figures for this table and the report."""
    return results.write(bench, {"test": "nox -s bench", "reproduce": reproduce,
                                 "figures": [asdict(f) for f in figures]})


def _cell(value: float | None, unit: str = "") -> str:
    if value is None:
        return "-"
    return f"{value:.3g}" if unit != "samples/s" else f"{value:.3e}"


def table(recorded: dict[str, list[Figure]]) -> list[str]:
    """The lines of the one table: bench, figure, median, spread, baseline, ratio, target."""
    lines = [f"{'figure':58s} {'median':>10s} {'spread (min, max)':>22s} {'unit':>10s} "
             f"{'x baseline':>10s} {'target':>12s}  met"]
    for bench, figures in recorded.items():
        for f in figures:
            spread = "-" if f.spread is None else f"[{_cell(f.spread[0], f.unit)}, " \
                                                   f"{_cell(f.spread[1], f.unit)}]"
            ratio = "-" if not f.baseline_value else f"{f.value / f.baseline_value:.2f}"
            target = "-" if f.target is None else f"{'<=' if f.at_most else '>='} " \
                                                  f"{_cell(f.target, f.unit)}"
            met = {None: "", True: "yes", False: "NO"}[f.met]
            lines.append(f"{bench + ': ' + f.name:58s} {_cell(f.value, f.unit):>10s} "
                         f"{spread:>22s} {f.unit:>10s} {ratio:>10s} {target:>12s}  {met}")
            if f.baseline:
                lines.append(f"{'':4s}baseline: {f.baseline}")
            if f.met is False and f.reason:
                lines.append(f"{'':4s}missed because: {f.reason}")
    return lines


def load() -> tuple[dict[str, list[Figure]], list[str]]:
    """Each bench's recorded figures, and the benches with none recorded."""
    recorded, missing = {}, []
    for bench in BENCHES:
        data = results.read(bench)
        if data is None or "figures" not in data:
            missing.append(bench)
            continue
        recorded[bench] = [Figure(**{**f, "spread": tuple(f["spread"]) if f["spread"] else None})
                           for f in data["figures"]]
    return recorded, missing


def last_gate(history_file: Path) -> dict | None:
    """The last gate record of the history file (reports/history.py), if any."""
    if not history_file.is_file():
        return None
    gates = [record for record in (json.loads(line) for line in
                                   history_file.read_text().splitlines() if line.strip())
             if record.get("kind") == "gate"]
    return gates[-1] if gates else None


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--history", type=Path, default=history.HISTORY_FILE)
    args = parser.parse_args()
    recorded, missing = load()
    for line in table(recorded):
        print(line)
    for bench in missing:
        print(f"{bench}: no figures recorded (python -m sampler_uvm.benches.{bench})")
    gate = last_gate(args.history)
    if gate is None:
        print(f"gate: no gate in {args.history} (bash .ci/run records one)")
    else:
        print(f"gate: {gate['seconds']} s wall (lint, mypy and tests) at {gate['commit']}, "
              f"{gate['date']}, on a fresh clone when run by bash .ci/run")
    missed = [f.name for figures in recorded.values() for f in figures if f.met is False]
    print(f"{sum(len(f) for f in recorded.values())} figures, {len(missed)} below target"
          + (f": {', '.join(missed)}" if missed else ""))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
