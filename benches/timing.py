"""Interleaved repeats for the benchmarks that time functions in this process.

Every contender runs once per round, so load that drifts over a run (a shared machine, a
thermal limit) lands on all of them alike, and each reports the median of its times with
their spread: one short run says little (three of the environment bench gave 0.44, 0.54 and
0.77 of the bare loop on one machine).
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from sampler_uvm.flow import arguments

MIN_REPEATS = 5


@dataclass(frozen=True)
class Timing:
    """One contender's seconds per round and the work each round did."""

    seconds: tuple[float, ...]
    count: int

    @property
    def rate(self) -> float:
        """The median rate (count per second)."""
        return self.count / statistics.median(self.seconds)

    @property
    def rate_min(self) -> float:
        return self.count / max(self.seconds)

    @property
    def rate_max(self) -> float:
        return self.count / min(self.seconds)

    @property
    def median_seconds(self) -> float:
        return statistics.median(self.seconds)

    def spread(self) -> str:
        """min-max of the rates, for a table column."""
        return f"[{self.rate_min:9.3e}, {self.rate_max:9.3e}]"


# --repeats: at least MIN_REPEATS interleaved rounds (median and spread)
repeats = arguments.integer_in(MIN_REPEATS, None, "--repeats")


def check_repeats(repeats: int) -> None:
    if repeats < MIN_REPEATS:
        raise SystemExit(f"--repeats {repeats}: a benchmark repeats at least {MIN_REPEATS} "
                         f"interleaved rounds (median and spread), asked {repeats}")


def interleaved(contenders: dict[str, tuple[Callable[[], Any], int]], repeats: int
                ) -> tuple[dict[str, Timing], dict[str, Any]]:
    """Times each contender (name -> (run, its count)) once per round for `repeats` rounds,
    after one untimed call each (builds, loads, caches); returns each one's Timing and the
    value its last call returned. Prints a line per round, so a long run shows progress."""
    check_repeats(repeats)
    outputs = {name: run() for name, (run, _) in contenders.items()}
    seconds: dict[str, list[float]] = {name: [] for name in contenders}
    for repeat in range(repeats):
        for name, (run, _) in contenders.items():
            start = time.perf_counter()
            outputs[name] = run()
            seconds[name].append(time.perf_counter() - start)
        print(f"  round {repeat + 1} of {repeats}", flush=True)
    return ({name: Timing(tuple(seconds[name]), count)
             for name, (_, count) in contenders.items()}, outputs)


def print_rates(timings: dict[str, Timing], baseline: str, target_rate: float) -> None:
    """A table of each contender's median rate, spread, ratio to `baseline` (one of them) and
    to the target rate."""
    width = max(len(name) for name in timings) + 2
    baseline_rate = timings[baseline].rate
    print(f"{'':{width}s} {'samples/s':>12s} {'spread (min, max)':>23s} {'vs ' + baseline:>12s} "
          f"{'vs target':>10s}")
    for name, measured in timings.items():
        print(f"{name:{width}s} {measured.rate:12.3e} {measured.spread():>23s} "
              f"{measured.rate / baseline_rate:12.2f} {measured.rate / target_rate:10.2f}")


def print_seconds(timings: dict[str, Timing], values: dict[str, Any], value_label: str) -> None:
    """A table of each contender's median, fastest and slowest seconds beside the value it
    computed."""
    width = max(len(name) for name in timings) + 2
    print(f"{'':{width}s} {'median s':>10s} {'min':>8s} {'max':>8s} {value_label:>22s}")
    for name, measured in timings.items():
        print(f"{name:{width}s} {measured.median_seconds:10.4f} {min(measured.seconds):8.4f} "
              f"{max(measured.seconds):8.4f} {values[name]:22.17f}")
