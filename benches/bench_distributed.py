"""The environment regression on one and on two Dask workers of a local cluster, interleaved
repeats with median and spread, and the parallel efficiency T1 / (2 T2); then a model of the
nightly regression's wall time on 8, 32 and 128 workers from the measured task durations and
compile times.

    python -m sampler_uvm.benches.bench_distributed [--repeats 5] [--scale 0.1]
        [--nightly-seeds 20] [--simulators verilator icarus]

The model schedules the nightly's tasks (the plan x seeds) longest first onto the free worker
(LPT list scheduling, within 4/3 of the optimum), under two build caches: shared (a build made
once for all workers, on a shared file system) and per worker (each worker compiles every build
it runs, the first time). Wall time cannot fall below the longest task plus its compile, nor
below the total work over the workers: both bounds are printed beside it.
"""

from __future__ import annotations

import argparse
import heapq
import os
import statistics
import tempfile
import time
from pathlib import Path

from sampler_uvm.benches import timing
from sampler_uvm.env import distributed, regression
from sampler_uvm.env.runner import build_spec, default_build_root
from sampler_uvm.flow import arguments, toolchain


def _build_of_each_run(plan, out: Path, scale: float
                       ) -> list[tuple[tuple[str, str], toolchain.BuildSpec]]:
    """((top level, simulator), build spec) of the build each run of the plan needs, optimised
    as the regression's tasks have it."""
    rtl = regression.DEFAULT_RTL
    samples = regression.build_samples(plan, scale, (rtl,))
    specs = [build_spec(regression.case_config(case, simulator, seed, out, scale),
                        optimised=samples[regression.build_of(case, simulator, rtl)]
                        >= toolchain.OPTIMISED_FROM_SAMPLES)
             for case, simulator, seed in plan]
    return [((spec.toplevel, spec.simulator), spec) for spec in specs]


def compile_seconds(specs: dict) -> dict[tuple[str, str], float]:
    """Each build made cold, in a folder of its own, without the compiler cache."""
    seconds = {}
    before = os.environ.get("SAMPLER_CCACHE")
    os.environ["SAMPLER_CCACHE"] = "0"
    try:
        with tempfile.TemporaryDirectory(dir=Path.cwd()) as cold:
            for key, spec in specs.items():
                started = time.monotonic()
                toolchain.build(spec, Path(cold))
                seconds[key] = time.monotonic() - started
                print(f"  cold build {key[0]} on {key[1]}: {seconds[key]:.1f} s", flush=True)
    finally:  # the caller's own setting back
        if before is None:
            del os.environ["SAMPLER_CCACHE"]
        else:
            os.environ["SAMPLER_CCACHE"] = before
    return seconds


def regression_seconds(plan, out: Path, scale: float, workers: int) -> tuple[float, dict]:
    """Wall time of the plan's tasks on a local cluster of `workers` (cluster start excluded)
    and each task's own duration."""
    tasks = regression.regression_tasks(plan, out, scale, waves=False)
    with distributed.connect(workers=workers) as client:
        started = time.monotonic()
        rows = distributed.run(client, tasks, distributed.Journal(out / "bench.jsonl", False),
                               f"{workers} worker(s)")
        wall = time.monotonic() - started
    failed = [row["case"] for row in rows.values() if not row["passed"]]
    if failed:
        raise SystemExit(f"runs failed: {failed}; reproduce: "
                         + "; ".join(rows[k]["reproduce"] for k in rows if not rows[k]["passed"]))
    return wall, {key: row["seconds"] for key, row in rows.items()}


def schedule(durations: list[tuple[float, tuple]], compile_time: dict, workers: int,
             shared_cache: bool) -> float:
    """Makespan of LPT list scheduling: the longest task first onto the worker free first; a
    task pays its build's compile once (shared cache: before everything, one worker per build
    at most) or on each worker the first time that worker runs it."""
    free = [(0.0, w) for w in range(workers)]
    built: dict[int, set] = {w: set() for w in range(workers)}
    prefix = max(compile_time.values()) if shared_cache else 0.0
    for seconds, build in sorted(durations, key=lambda d: -d[0]):
        start, worker = heapq.heappop(free)
        cost = seconds
        if not shared_cache and build not in built[worker]:
            cost += compile_time[build]
            built[worker].add(build)
        heapq.heappush(free, (start + cost, worker))
    return prefix + max(end for end, _ in free)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=timing.repeats, default=5)
    parser.add_argument("--scale", type=float, default=0.1, help="request counts x this")
    parser.add_argument("--nightly-seeds", type=arguments.positive, default=20)
    parser.add_argument("--simulators", nargs="+", default=["verilator"],
                        help="the plan's simulators (Icarus runs take minutes each)")
    parser.add_argument("--out", type=Path, default=default_build_root().parent / "bench-dask")
    args = parser.parse_args()
    plan, warnings = regression.plan_runs(args.simulators, [1], None, False)
    for warning in warnings:
        print(f"WARNING: {warning}")
    print(f"{len(plan)} runs (the regression plan on {', '.join(args.simulators)} at scale "
          f"{args.scale}), {args.repeats} "
          "interleaved repeats of 1 then 2 workers; builds warmed first, cold compile timed "
          "separately", flush=True)
    builds = _build_of_each_run(plan, args.out, args.scale)
    specs = dict(builds)
    compile_time = compile_seconds(specs)
    for spec in specs.values():
        toolchain.build(spec, args.out / "builds")  # warm: the timed runs reuse them
    walls: dict[int, list[float]] = {1: [], 2: []}
    durations: dict[str, float] = {}
    for repeat in range(args.repeats):
        for workers in walls:
            wall, seconds = regression_seconds(plan, args.out, args.scale, workers)
            walls[workers].append(wall)
            if workers == 1:
                durations = seconds
        print(f"  repeat {repeat + 1}: 1 worker {walls[1][-1]:.1f} s, 2 workers "
              f"{walls[2][-1]:.1f} s, efficiency {walls[1][-1] / (2 * walls[2][-1]):.2f}",
              flush=True)
    efficiency = [one / (2 * two) for one, two in zip(walls[1], walls[2], strict=True)]
    print(f"\n{'':26s}{'median':>9s}{'min':>9s}{'max':>9s}")
    for label, values in (("1 worker wall (s)", walls[1]), ("2 workers wall (s)", walls[2]),
                          ("efficiency T1/(2 T2)", efficiency)):
        print(f"{label:26s}{statistics.median(values):9.2f}{min(values):9.2f}"
              f"{max(values):9.2f}")
    tasks = regression.regression_tasks(plan, args.out, args.scale, waves=False)
    nightly = [(durations[task.key], key) for task, (key, _) in
               zip(tasks, builds, strict=True)] * args.nightly_seeds
    total = sum(seconds for seconds, _ in nightly)
    longest = max(seconds + compile_time[build] for seconds, build in nightly)
    print(f"\nmodel: nightly = {len(plan)} runs x {args.nightly_seeds} seeds = {len(nightly)} "
          f"tasks, {total / 60:.1f} min of simulation, builds {sum(compile_time.values()):.0f} s")
    print(f"{'workers':>8s}{'shared cache (s)':>18s}{'per-worker cache (s)':>22s}"
          f"{'bound (s)':>11s}{'efficiency':>12s}")
    one_worker = schedule(nightly, compile_time, 1, shared_cache=True)
    for workers in (1, 2, 8, 32, 128):
        shared = schedule(nightly, compile_time, workers, shared_cache=True)
        own = schedule(nightly, compile_time, workers, shared_cache=False)
        bound = max(longest, total / workers)
        print(f"{workers:8d}{shared:18.0f}{own:22.0f}{bound:11.0f}"
              f"{one_worker / (workers * shared):12.2f}")


if __name__ == "__main__":
    main()
