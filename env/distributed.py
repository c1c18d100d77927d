"""The distributed engine: the environment regression's runs and the large statistics' shards
as tasks on Dask distributed. By default a LocalCluster sized to the machine (one worker process
per core), so a user with one machine sees no difference; --scheduler ADDRESS (or the
SAMPLER_DASK_SCHEDULER environment variable) sends the same tasks to a running cluster, whose
every worker needs this package and a simulator installed (README, "Past one machine").

Each task has a stable key. Its result is written to a journal (one JSON line) the moment it
arrives, so an interrupted run resumes from what finished (`resume`); a worker lost mid-task is
Dask's to reschedule (its scheduler reruns the task elsewhere), and the journal and the results
keep every key exactly once. A task that raises is reported with its key and the one command
that reproduces it, and is run again on resume.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from distributed import Client, LocalCluster, as_completed

from sampler_uvm.dut import fixed_point
from sampler_uvm.dut.model import CONFIGS
from sampler_uvm.flow import arguments, batch
from sampler_uvm.stats import chi2_vndf, shards

SCHEDULER_VARIABLE = "SAMPLER_DASK_SCHEDULER"


@dataclass(frozen=True)
class Task:
    key: str  # stable across runs of the same plan: the journal's name for it
    function: Callable[..., Any]  # importable on every worker; returns JSON-serialisable data
    arguments: tuple
    reproduce: str  # the one command that runs this task alone


@contextmanager
def connect(scheduler: str | None = None, workers: int | None = None) -> Iterator[Client]:
    """A client of the cluster at scheduler (or $SAMPLER_DASK_SCHEDULER), else of a LocalCluster
    of `workers` single-threaded worker processes (default: one per core)."""
    address = scheduler or os.environ.get(SCHEDULER_VARIABLE)
    if address:
        with Client(address) as client:
            _announce(client, f"scheduler {address}")
            yield client
        return
    count = workers or os.cpu_count() or 1
    # dashboard on a free port: several local clusters (parallel test workers) never collide
    with LocalCluster(n_workers=count, threads_per_worker=1, processes=True, silence_logs=40,
                      dashboard_address=":0") as cluster, Client(cluster) as client:
        _announce(client, f"a local cluster of {count} worker process(es)")
        yield client


def _announce(client: Client, where: str) -> None:
    services = client.scheduler_info().get("services", {})
    dashboard = (f"dashboard {client.dashboard_link}" if "dashboard" in services
                 else "no dashboard (install bokeh for one)")
    print(f"distributed: {where}, {len(client.scheduler_info()['workers'])} worker(s); "
          f"{dashboard}", flush=True)


class Journal:
    """The results of a run, one JSON line per finished task, appended as each arrives. A line
    cut short by an interruption is ignored; a task recorded as failed is not finished."""

    def __init__(self, path: Path, resume: bool):
        self.path = path
        self.finished: dict[str, Any] = {}
        path.parent.mkdir(parents=True, exist_ok=True)
        if not resume:
            path.write_text("")
            return
        for line in path.read_text().splitlines() if path.exists() else []:
            try:
                entry = json.loads(line)
            except json.JSONDecodeError:
                continue
            if "result" in entry:
                self.finished[entry["key"]] = entry["result"]

    def write(self, key: str, **entry: Any) -> None:
        with self.path.open("a") as journal:
            journal.write(json.dumps({"key": key, **entry}) + "\n")


class Progress:
    """Tasks done of total, the rate and the time left, one line per finished task."""

    def __init__(self, total: int, label: str):
        self.total, self.label, self.done = total, label, 0
        self.started = time.monotonic()

    def update(self, what: str) -> None:
        self.done += 1
        elapsed = time.monotonic() - self.started
        rate = self.done / elapsed if elapsed > 0 else 0.0
        left = (self.total - self.done) / rate if rate else float("nan")
        print(f"[{self.label} {self.done}/{self.total}] {what} ({rate * 60:.1f} tasks/min, "
              f"ETA {left:.0f} s)", flush=True)


class TaskFailed(Exception):
    """Tasks that raised: each with its key, its error and the command that reproduces it."""


def run(client: Client, tasks: list[Task], journal: Journal, label: str,
        describe: Callable[[Task, Any], str] = lambda task, _: task.key) -> dict[str, Any]:
    """Every task's result by key, exactly once: from the journal for those a resumed run
    already finished, from the cluster for the rest, each journaled as it arrives. Raises
    TaskFailed after the others have finished when any task raised."""
    keys = [task.key for task in tasks]
    if len(set(keys)) != len(keys):
        repeated = sorted({key for key in keys if keys.count(key) > 1})
        raise ValueError(f"{label}: task keys repeat: {repeated}")
    results = {task.key: journal.finished[task.key] for task in tasks
               if task.key in journal.finished}
    todo = [task for task in tasks if task.key not in results]
    if results:
        print(f"{label}: {len(results)} of {len(tasks)} tasks finished before ({journal.path}), "
              f"{len(todo)} to run", flush=True)
    progress = Progress(len(todo), label)
    futures = {client.submit(task.function, *task.arguments, key=f"{label}-{task.key}",
                             pure=False): task for task in todo}
    failures = []
    try:
        for future in as_completed(futures):
            task = futures[future]
            if future.status == "error":
                error = future.exception()
                failures.append(f"{task.key}: {type(error).__name__}: {error}; reproduce: "
                                f"{task.reproduce}")
                journal.write(task.key, error=f"{type(error).__name__}: {error}",
                              reproduce=task.reproduce)
                progress.update(f"{task.key} FAILED ({type(error).__name__}: {error})")
            else:
                result = future.result()
                results[task.key] = result
                journal.write(task.key, result=result)
                progress.update(describe(task, result))
            future.release()
    except KeyboardInterrupt:
        print(f"{label}: interrupted with {len(results)} of {len(tasks)} tasks finished; the "
              f"same command with --resume goes on from {journal.path}", file=sys.stderr)
        raise
    if failures:
        raise TaskFailed(f"{len(failures)} of {len(tasks)} {label} tasks raised:\n  "
                         + "\n  ".join(failures))
    return results


def chi2_tasks(config_name: str, alpha_q31: int, wi_q31: list[int], seed: int, samples: int,
               shard: int, build_root: str | None = None) -> list[Task]:
    """The shards of one chi-square run of the RTL at a grid point (stats/shards.py)."""
    tasks = []
    for start in range(0, samples, shard):
        count = min(shard, samples - start)
        tasks.append(Task(
            f"chi2-{config_name}-a{alpha_q31}-w{'_'.join(map(str, wi_q31))}-s{seed}-{start}",
            shards.rtl_histogram,
            (config_name, alpha_q31, list(wi_q31), seed, start, count, build_root),
            f"python -c 'from sampler_uvm.stats import shards; shards.rtl_histogram("
            f"\"{config_name}\", {alpha_q31}, {list(wi_q31)}, {seed}, {start}, {count})'"))
    return tasks


def config_sweep_tasks(configs: list[tuple[int, int, int]], alpha: float, theta_degrees: float,
                       sizes: list[int], pixels: int, seed: int) -> list[Task]:
    """A task per (LUT_BITS, INTERP, NR_ITERS) of the configuration sweep (stats/shards.py)."""
    return [Task(f"sweep-lut{lut}-i{interp}-nr{nr}-a{alpha}-v{theta_degrees}-p{pixels}-s{seed}",
                 shards.config_sweep_rows,
                 (lut, interp, nr, alpha, theta_degrees, list(sizes), pixels, seed),
                 f"python -c 'from sampler_uvm.stats import shards; print(shards."
                 f"config_sweep_rows({lut}, {interp}, {nr}, {alpha}, {theta_degrees}, "
                 f"{list(sizes)}, {pixels}, {seed}))'")
            for lut, interp, nr in configs]


def discrepancy_tasks(sizes: list[int]) -> list[Task]:
    """A task per N of the RTL point sets' discrepancy sweep (stats/shards.py)."""
    return [Task(f"discrepancy-n{n}", shards.discrepancy_of_prefix, (n,),
                 f"python -c 'from sampler_uvm.stats import shards; "
                 f"print(shards.discrepancy_of_prefix({n}))'") for n in sizes]


def main() -> int:
    """A chi-square run of the RTL at one grid point, sharded over the cluster."""
    parser = argparse.ArgumentParser(description=main.__doc__)
    parser.add_argument("--config", default="paper", choices=list(CONFIGS))
    parser.add_argument("--alpha", type=float, default=0.5)
    parser.add_argument("--view", type=float, default=40.0, help="view angle, degrees")
    parser.add_argument("--samples", type=arguments.positive, default=10**8)
    parser.add_argument("--shard", type=arguments.positive, default=10**6,
                        help="requests per task")
    parser.add_argument("--seed", type=arguments.integer_in(0, shards.SEEDS - 1, "a seed"),
                        default=1)
    parser.add_argument("--scheduler")
    parser.add_argument("--workers", type=arguments.positive)
    parser.add_argument("--resume", action="store_true")
    parser.add_argument("--out", type=Path, default=Path("build") / "distributed")
    args = parser.parse_args()
    alpha_q31, wi_q31 = int(fixed_point.q31(args.alpha)), fixed_point.view_q31(args.view).tolist()
    print(f"chi-square of the RTL ({args.config}) at alpha {args.alpha}, view {args.view} deg: "
          f"{args.samples} requests in shards of {args.shard}, seed {args.seed}", flush=True)
    tasks = chi2_tasks(args.config, alpha_q31, wi_q31, args.seed, args.samples, args.shard,
                       str(batch.default_build_root().resolve()))
    journal = Journal(args.out / f"chi2-{args.config}-{args.alpha}-{args.view}-{args.seed}"
                      f"-{args.samples}.jsonl", args.resume)
    with connect(args.scheduler, args.workers) as client:
        results = run(client, tasks, journal, "chi2")
    counts = np.sum([np.array(results[task.key], dtype=np.int64) for task in tasks], axis=0)
    result = chi2_vndf.chi2_of_counts(counts, float(fixed_point.from_q31(alpha_q31)),
                                      fixed_point.from_q31(wi_q31))
    print(f"statistic {result.statistic:.1f}, dof {result.dof}, p {result.p_value:.3g}, "
          f"zero-cell hits {result.zero_cell_hits}; reproduce: python -m "
          f"sampler_uvm.env.distributed --config {args.config} --alpha {args.alpha} --view "
          f"{args.view} --samples {args.samples} --shard {args.shard} --seed {args.seed}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
