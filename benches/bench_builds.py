"""An unoptimised cocotb build beside Verilator's -Os one (flow/toolchain.py UNOPTIMISED): the
cold build's seconds, the seconds a sample through it, and the samples from which the optimised
build pays for itself, against toolchain.OPTIMISED_FROM_SAMPLES; interleaved rounds, median and
spread.

    python -m sampler_uvm.benches.bench_builds [--repeats 5] [--level top] [--seed 1]

Each round builds the level's RTL cold (a folder of its own, no compiler cache) both ways, then
runs RandomTest at two counts on each build; a sample's seconds are the difference of the two
runs over the difference of their counts, so the simulator's start and the environment's setup
cancel.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from dataclasses import replace
from pathlib import Path

from sampler_uvm.benches import figures, timing
from sampler_uvm.env.runner import build_spec, run_env_test
from sampler_uvm.flow import arguments, toolchain
from sampler_uvm.vocabulary.run_config import EnvConfig
from sampler_uvm.vocabulary.traffic import SINK_PROFILES, SOURCE_PROFILES

COUNTS = (3_000, 20_000)  # the two runs a sample's cost is the difference of
LEVELS = ("top", "block")


def _spread(values: list[float]) -> str:
    return f"{statistics.median(values):10.3g} {min(values):10.3g} {max(values):10.3g}"


def _round(config: EnvConfig, folder: Path, optimised: bool) -> tuple[float, float]:
    """(cold build seconds, seconds a sample) of one build."""
    started = time.monotonic()
    toolchain.build(build_spec(config, optimised=optimised), folder / "builds")
    build = time.monotonic() - started
    seconds = []
    for count in COUNTS:
        started = time.monotonic()
        result = run_env_test("RandomTest", replace(config, count=count), folder,
                              run_name=f"RandomTest-{count}", optimised=optimised)
        seconds.append(time.monotonic() - started)
        if not result.passed:
            raise SystemExit(f"RandomTest ({count} samples, optimised={optimised}) failed: "
                             f"{result.run_dir / 'sim.log'}\n{result.tail()}")
    return build, (seconds[1] - seconds[0]) / (COUNTS[1] - COUNTS[0])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=timing.repeats, default=5)
    parser.add_argument("--level", choices=LEVELS, default="top")
    parser.add_argument("--seed", type=arguments.seed, default=1)
    args = parser.parse_args()
    config = EnvConfig(simulator="verilator", level=args.level, seed=args.seed, count=COUNTS[0],
                       source=SOURCE_PROFILES.make("random", probability=0.3),
                       sink=SINK_PROFILES.make("random", probability=0.3),
                       repro="python -m sampler_uvm.benches.bench_builds")
    print(f"{args.level} on Verilator, seed {args.seed}, RandomTest at {COUNTS[0]} and "
          f"{COUNTS[1]} samples, {args.repeats} interleaved rounds, cold builds without the "
          "compiler cache", flush=True)
    os.environ["SAMPLER_CCACHE"] = "0"
    builds: dict[bool, list[float]] = {True: [], False: []}
    per_sample: dict[bool, list[float]] = {True: [], False: []}
    even: list[float] = []
    for repeat in range(args.repeats):
        for optimised in (False, True):
            with tempfile.TemporaryDirectory(dir=Path.cwd()) as folder:
                build, sample = _round(config, Path(folder), optimised)
            builds[optimised].append(build)
            per_sample[optimised].append(sample)
        saved = builds[True][-1] - builds[False][-1]
        slower = per_sample[False][-1] - per_sample[True][-1]
        even.append(saved / slower if slower > 0 else float("inf"))
        print(f"  round {repeat + 1}: build -O0 {builds[False][-1]:.1f} s, -Os "
              f"{builds[True][-1]:.1f} s; a sample {per_sample[False][-1] * 1e3:.3f} ms "
              f"against {per_sample[True][-1] * 1e3:.3f}; even at {even[-1]:.0f} samples",
              flush=True)
    print(f"\n{'':34s} {'median':>10s} {'min':>10s} {'max':>10s}")
    print(f"{'cold build -O0 (s)':34s} {_spread(builds[False])}")
    print(f"{'cold build -Os (s)':34s} {_spread(builds[True])}")
    ratios = [o / u for o, u in zip(builds[True], builds[False], strict=True)]
    print(f"{'build -Os / -O0':34s} {_spread(ratios)}")
    print(f"{'a sample at -O0 (ms)':34s} {_spread([s * 1e3 for s in per_sample[False]])}")
    print(f"{'a sample at -Os (ms)':34s} {_spread([s * 1e3 for s in per_sample[True]])}")
    print(f"{'samples where -Os pays':34s} {_spread(even)}")
    median = statistics.median(even)
    print(f"\nthe optimised build pays for itself from {median:.0f} samples through it "
          f"(median of the rounds); the toolchain optimises from "
          f"{toolchain.OPTIMISED_FROM_SAMPLES} ({toolchain.OPTIMISED_FROM_SAMPLES / median:.2f} "
          "of it)")
    figures.record("bench_builds", [
        figures.Figure(f"{args.level}: cold build -Os / -O0", statistics.median(ratios), "ratio",
                       (min(ratios), max(ratios)), "cold build at -O0"),
        figures.Figure(f"{args.level}: samples from which -Os pays", median, "samples",
                       (min(even), max(even)), "toolchain.OPTIMISED_FROM_SAMPLES",
                       toolchain.OPTIMISED_FROM_SAMPLES)],
        f"python -m sampler_uvm.benches.bench_builds --repeats {args.repeats} --level "
        f"{args.level} --seed {args.seed}")


if __name__ == "__main__":
    main()
