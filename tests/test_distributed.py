"""The distributed engine (env/distributed.py) on a LocalCluster of two small workers: the
sharded chi-square histogram equals the unsharded one bit for bit, a worker killed mid-task
loses and repeats nothing, a resumed run runs only what had not finished, a task that raises
is reported with its key and command; the configuration and discrepancy sweeps spread over
the workers equal the sequential ones; merged coverage databases of shards equal the
unsharded run's."""

from __future__ import annotations

import os
import signal
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from cocotb_coverage.coverage import CoverCross, CoverPoint, coverage_db

from sampler_uvm.coverage.bins import add_hits
from sampler_uvm.coverage.database import merge
from sampler_uvm.dut import fixed_point
from sampler_uvm.env import distributed, regression
from sampler_uvm.flow import batch
from sampler_uvm.stats import chi2_vndf, shards

pytestmark = pytest.mark.xdist_group("dask")  # one cluster per module, on one worker
ALPHA_Q31 = int(fixed_point.q31(0.5))
WI_Q31 = fixed_point.view_q31(40.0).tolist()
BUILD_ROOT = str(batch.default_build_root().resolve())
COVERAGE_PREFIX = "sharding_test"


def _tasks(seed: int, samples: int, shard: int, alpha_q31: int = ALPHA_Q31
           ) -> list[distributed.Task]:
    return distributed.chi2_tasks("paper", alpha_q31, WI_Q31, seed, samples, shard, BUILD_ROOT)


def _merged(results: dict, tasks: list[distributed.Task]) -> np.ndarray:
    return sum(np.array(results[task.key], dtype=np.int64) for task in tasks)


@pytest.fixture(scope="module")
def client():
    batch.run_batch(np.zeros(1, np.uint64), np.zeros(1, np.uint64), ALPHA_Q31,
                    np.array([WI_Q31]))  # the batch runner built once, before the workers
    with distributed.connect(workers=2) as client:
        yield client


def test_sharded_histogram_equals_the_unsharded_one(client, tmp_path, sampler_seed):
    samples = 120_000
    tasks = _tasks(sampler_seed, samples, 25_000)  # five shards, the last one short
    results = distributed.run(client, tasks, distributed.Journal(tmp_path / "j.jsonl", False),
                              "chi2")
    sharded = _merged(results, tasks)
    whole = np.array(shards.rtl_histogram("paper", ALPHA_Q31, WI_Q31, sampler_seed, 0, samples,
                                          BUILD_ROOT))
    assert sharded.sum() == samples
    assert np.array_equal(sharded, whole), (
        f"sharded histogram differs from the unsharded one in {int((sharded != whole).sum())} "
        f"cells (seed {sampler_seed})")
    alpha, wi = float(fixed_point.from_q31(ALPHA_Q31)), fixed_point.from_q31(WI_Q31)
    assert (chi2_vndf.chi2_of_counts(sharded, alpha, wi).p_value
            == chi2_vndf.chi2_of_counts(whole, alpha, wi).p_value)


def test_distributed_sweeps_equal_the_sequential_ones(client, tmp_path, sampler_seed):
    """The configuration sweep a configuration per task, the discrepancy sweep an N per task:
    the same rows, float for float, as run one after the other in this process."""
    configs, sizes = [(8, 0, 3), (8, 1, 3)], [64, 256]
    tasks = distributed.config_sweep_tasks(configs, 0.5, 45.0, sizes, 8, sampler_seed)
    rows = distributed.run(client, tasks, distributed.Journal(tmp_path / "s.jsonl", False),
                           "sweep")
    for task, (lut, interp, nr) in zip(tasks, configs, strict=True):
        assert rows[task.key] == shards.config_sweep_rows(lut, interp, nr, 0.5, 45.0, sizes, 8,
                                                          sampler_seed)
    prefixes = [1 << k for k in range(4, 11)]
    tasks = distributed.discrepancy_tasks(prefixes)
    values = distributed.run(client, tasks, distributed.Journal(tmp_path / "d.jsonl", False),
                             "discrepancy")
    sets = shards.rtl_point_sets(prefixes[-1])
    for task, n in zip(tasks, prefixes, strict=True):
        for measure, function in shards.DISCREPANCY_MEASURES.items():
            for name, points in sets.items():
                assert values[task.key][measure][name] == function(points[:n]), (measure, name, n)


def test_resume_runs_only_what_had_not_finished(client, tmp_path, sampler_seed):
    tasks = _tasks(sampler_seed, 40_000, 10_000)
    journal_path = tmp_path / "j.jsonl"
    first = distributed.run(client, tasks[:2], distributed.Journal(journal_path, False), "chi2")
    with journal_path.open("a") as journal:
        journal.write(f'{{"key": "{tasks[2].key}", "res')  # a line cut by the interruption
    journal = distributed.Journal(journal_path, resume=True)
    assert set(journal.finished) == {t.key for t in tasks[:2]}
    results = distributed.run(client, tasks, journal, "chi2")
    assert {k: results[k] for k in first} == first
    keys = [line for line in journal_path.read_text().splitlines() if '"result"' in line]
    assert len(keys) == len(tasks), "every task journaled once, the resumed ones not again"


def test_failing_task_reports_its_key_and_command(client, tmp_path):
    tasks = _tasks(1, 1000, 1000, alpha_q31=0)  # alpha 0: every response an error
    with pytest.raises(distributed.TaskFailed, match=r"chi2-paper-a0-\S+-s1-0: ValueError: 1000 "
                       r"error responses .*reproduce: python -c 'from sampler_uvm.stats import"):
        distributed.run(client, tasks, distributed.Journal(tmp_path / "j.jsonl", False), "chi2")
    journal = distributed.Journal(tmp_path / "j.jsonl", resume=True)
    assert not journal.finished, "a failed task is not finished: a resume runs it again"


class _Killer(threading.Thread):
    """Kills (SIGKILL) one worker process of the client's cluster at the first moment both
    workers have a task running; pids: the process it killed."""

    def __init__(self, client):
        super().__init__()
        self.client = client
        self.pids: list[int] = []

    def run(self) -> None:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            busy = [address for address, keys in self.client.processing().items() if keys]
            if len(busy) == 2:
                pid = self.client.run(os.getpid, workers=[busy[0]])[busy[0]]
                os.kill(pid, signal.SIGKILL)
                self.pids.append(pid)
                return
            time.sleep(0.05)


def test_killed_worker_loses_and_repeats_nothing(tmp_path, sampler_seed):
    """One of two worker processes killed (SIGKILL) while both are busy: its task runs again
    elsewhere, and every task's result arrives once and sums to the unsharded histogram."""
    tasks = _tasks(sampler_seed, 3_200_000, 400_000)  # eight shards of about a second each
    with distributed.connect(workers=2) as client:
        killer = _Killer(client)
        killer.start()
        results = distributed.run(client, tasks,
                                  distributed.Journal(tmp_path / "j.jsonl", False), "chi2")
        killer.join()
    assert killer.pids, "no moment with both workers busy: the worker was never killed"
    journaled = (tmp_path / "j.jsonl").read_text().splitlines()
    assert len(journaled) == len(tasks) and set(results) == {t.key for t in tasks}
    whole = np.array(shards.rtl_histogram("paper", ALPHA_Q31, WI_Q31, sampler_seed, 0,
                                          3_200_000, BUILD_ROOT))
    assert np.array_equal(_merged(results, tasks), whole)


def _coverage_database(path, labels_a: list[str], labels_b: list[str]) -> str:
    """A run's coverage database of two cover points and their cross, hits counted from the
    labels, exported as YAML (cocotb-coverage's own format, the one runs write)."""
    for name in [name for name in coverage_db if name.startswith(COVERAGE_PREFIX)]:
        del coverage_db[name]
    point_a = CoverPoint(f"{COVERAGE_PREFIX}.a", bins=["a0", "a1", "a2"])
    point_b = CoverPoint(f"{COVERAGE_PREFIX}.b", bins=["b0", "b1"])
    cross = CoverCross(f"{COVERAGE_PREFIX}.cross",
                       items=[f"{COVERAGE_PREFIX}.a", f"{COVERAGE_PREFIX}.b"])
    add_hits(point_a, labels_a)
    add_hits(point_b, labels_b)
    add_hits(cross, list(zip(labels_a, labels_b, strict=True)))
    coverage_db.export_to_yaml(filename=str(path))
    return str(path)


def _hits(database: dict) -> dict:
    return {name: item["bins:_hits"] for name, item in database.items()
            if name.startswith(COVERAGE_PREFIX) and "bins:_hits" in item}


def test_merged_coverage_of_shards_equals_the_unsharded_run(tmp_path, sampler_seed):
    """Coverage databases are sums: four runs' databases merged, in any order or grouping,
    count what one run sampling all their requests counts."""
    rng = np.random.default_rng(sampler_seed)
    labels_a = [f"a{k}" for k in rng.integers(0, 3, 2000)]
    labels_b = [f"b{k}" for k in rng.integers(0, 2, 2000)]
    shards_files = [_coverage_database(tmp_path / f"shard{k}.yml", labels_a[k::4],
                                       labels_b[k::4]) for k in range(4)]
    whole = _hits(merge([_coverage_database(tmp_path / "whole.yml", labels_a, labels_b)],
                        tmp_path / "whole_merged.yml"))
    assert _hits(merge(shards_files, tmp_path / "m.yml")) == whole
    assert _hits(merge(shards_files[::-1], tmp_path / "reversed.yml")) == whole
    halves = [tmp_path / "half0.yml", tmp_path / "half1.yml"]
    merge(shards_files[:2], halves[0])
    merge(shards_files[2:], halves[1])
    assert _hits(merge([str(h) for h in halves], tmp_path / "of_halves.yml")) == whole


@pytest.mark.slow
@pytest.mark.rtl
def test_killed_worker_during_a_regression(tmp_path, sampler_seed):
    """The environment regression's own tasks (SmokeTest at the top, four seeds) on two
    workers, one killed while both run: every run's row arrives once, and every run passes
    (nox -s distributed; a minute or two, so not in the gate)."""
    plan = [(case, "verilator", sampler_seed + k) for k in range(4)
            for case in regression.CASES if case.test == "SmokeTest" and case.level == "top"]
    tasks = regression.regression_tasks(plan, tmp_path, 1.0, waves=False)
    journal_path = tmp_path / "regression.journal.jsonl"
    with distributed.connect(workers=2) as client:
        killed = _Killer(client)
        killed.start()
        rows = distributed.run(client, tasks, distributed.Journal(journal_path, False),
                               "regression")
        killed.join()
    assert killed.pids, "no moment with both workers busy: the worker was never killed"
    assert len(journal_path.read_text().splitlines()) == len(tasks) == len(rows)
    failed = [row["reproduce"] for row in rows.values() if not row["passed"]]
    assert not failed, f"runs failed after the kill: {failed}"
    folders = sorted(p.name for p in (tmp_path / "runs").iterdir())
    assert folders == sorted(Path(row["run_dir"]).name for row in rows.values()), (
        f"run folders left beside the runs' own (an attempt of the killed worker): {folders}")
