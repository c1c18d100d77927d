"""The environment regression: every case of CASES on each simulator and seed, a summary table
(and regression.json), the merged coverage database and the coverage goals checked; the report
(sampler_uvm.reports) renders them.

    python -m sampler_uvm.env.regression [--seeds 1 2] [--simulators verilator icarus]
        [--cases NAME ...] [--scale 1.0] [--configs paper high_precision] [--out build/env]
        [--scheduler tcp://HOST:8786 | --workers N] [--resume] [--lanes N]

Each run is a task on Dask distributed (env/distributed.py): a local cluster of one worker per
core unless --scheduler (or $SAMPLER_DASK_SCHEDULER) names a running one. Rows are journaled
as they finish (regression.journal.jsonl); --resume keeps those an interrupted run finished.

Exit status 1 if a run failed or (in a full regression) a coverage goal was missed; every
failing row prints the command that reproduces it. Status 2 for a plan that runs nothing: an
unknown case name (the valid ones and the closest match are printed), a filter that selects
nothing, or a simulator asked for by --simulators that is not installed. Without --simulators
a missing Icarus is skipped with a warning in the summary table and in regression.json, never
silently. --lanes N runs the plan's top cases on the N-lane top (axis_vndf_sampler_lanes) and
leaves its block cases out, with a warning.
"""

from __future__ import annotations

import argparse
import difflib
import json
import os
import shutil
import sys
import time
from dataclasses import dataclass, replace
from pathlib import Path

from sampler_uvm.coverage import exports
from sampler_uvm.coverage.database import merge
from sampler_uvm.coverage.goals import unmet_bins
from sampler_uvm.coverage.points import ALL_POINTS
from sampler_uvm.dut.model import CONFIGS
from sampler_uvm.env import distributed, junit
from sampler_uvm.env.rank import RANK_FILE
from sampler_uvm.env.runner import EnvResult, default_build_root, rerun_with_waves, run_env_test
from sampler_uvm.flow import arguments, code_coverage, toolchain
from sampler_uvm.scoreboards.handshake import THROUGHPUT_FILE
from sampler_uvm.vocabulary.run_config import EnvConfig
from sampler_uvm.vocabulary.traffic import SINK_PROFILES, SOURCE_PROFILES


@dataclass(frozen=True)
class Case:
    test: str
    level: str
    source: str
    sink: str
    count: int
    lanes: int = 1  # requests a beat: more than one runs the lanes top

    def name(self, simulator: str) -> str:
        level = self.level + (f"x{self.lanes}" if self.lanes > 1 else "")
        return f"{self.test}-{level}-{simulator}-{self.source}-{self.sink}"


# The gate runs these on Verilator, and the ICARUS_CASES on Icarus too.
CASES = [
    Case("SmokeTest", "top", "none", "always", 256),
    Case("RandomTest", "top", "random", "random", 3000),
    Case("RandomTest", "top", "bursts", "periodic", 1500),
    Case("RandomTest", "top", "long_idles", "long_stalls", 1500),
    Case("RandomTest", "top", "none", "stall_when_full", 1500),
    Case("BackpressureTest", "top", "none", "random", 2000),
    Case("CornersTest", "top", "random", "random", 0),
    Case("InvalidInputsTest", "top", "random", "random", 700),
    Case("ResetDuringTrafficTest", "top", "none", "random", 1000),
    Case("ResetStimulusTest", "top", "none", "random", 1600),
    Case("CoverageClosureTest", "top", "none", "random", 6000),
    Case("RandomTest", "top", "random", "random", 3000, lanes=2),
    Case("SmokeTest", "block", "none", "always", 256),
    Case("RandomTest", "block", "random", "random", 2000),
    Case("CornersTest", "block", "random", "random", 0),
]
# Icarus, the second simulator (four-state X after every reset, agreement with Verilator),
# simulates the top at about 190 cycles a second: it runs the smoke test, the random traffic and
# a reset meeting traffic. ResetStimulusTest's reset situations (50 s there) run on Verilator;
# on Icarus the top's bench runs all six under a stalled sink.
ICARUS_CASES = [c for c in CASES if c.level == "top" and c.lanes == 1 and (
    c.test in ("SmokeTest", "ResetDuringTrafficTest")
    or (c.test == "RandomTest" and c.source == "random"))]
SOAK = Case("SoakTest", "top", "random", "random", 100_000)
DEFAULT_RTL = "paper"  # the configuration of a run unless --configs says otherwise
ATTEMPT = ".attempt-"  # a run folder's suffix while a worker (its pid follows) runs it
CODE_COVERAGE_FILE = "code_coverage.json"  # with --code-coverage (flow/code_coverage.py)
JUNIT_FILE = "junit.xml"  # the runs and the coverage goals as JUnit cases (env/junit.py)
JOURNAL = "regression.journal.jsonl"  # each run's row as it finishes (--resume reads it)


def case_config(case: Case, simulator: str, seed: int, out: Path, scale: float = 1.0,
                repro: str | None = None, rtl: str = DEFAULT_RTL,
                folder: str | None = None) -> EnvConfig:
    """The run of case on simulator with seed, of the RTL in configuration rtl (CONFIGS), in
    out/runs/folder (default: its run_name)."""
    name = folder or run_name(case, simulator, seed, rtl)
    configs = "" if rtl == DEFAULT_RTL else f" --configs {rtl}"
    # a case moved onto other lanes by --lanes is named by the one-lane case it came from
    listed = case if case in CASES or case == SOAK else replace(case, lanes=1)
    lanes = "" if listed is case else f" --lanes {case.lanes}"
    return EnvConfig(
        simulator=simulator, level=case.level, lanes=case.lanes, seed=seed,
        count=int(case.count * scale),
        source=SOURCE_PROFILES.make(case.source, probability=0.3),
        sink=SINK_PROFILES.make(case.sink, probability=0.3), rtl=CONFIGS[rtl],
        coverage_file=str((out / "runs" / name / "coverage.yml").resolve()),
        repro=repro or (f"python -m sampler_uvm.env.regression --cases {listed.name(simulator)} "
                        f"--seeds {seed}{configs}{lanes} --waves"),
    )


def run_name(case: Case, simulator: str, seed: int, rtl: str = DEFAULT_RTL) -> str:
    """The run's folder: the paper's configuration keeps the plain name."""
    return f"{case.name(simulator)}-{seed}" + ("" if rtl == DEFAULT_RTL else f"-{rtl}")


def run_case(case: Case, simulator: str, seed: int, out: Path, scale: float = 1.0,
             repro: str | None = None, waves: bool = False, rtl: str = DEFAULT_RTL
             ) -> EnvResult:
    config = case_config(case, simulator, seed, out, scale, repro, rtl)
    return run_env_test(case.test, config, out, run_name=run_name(case, simulator, seed, rtl),
                        waves=waves)


def _throughput(run_dir: Path) -> dict[str, float]:
    """The run's beats per cycle and the sink's ready fraction (scoreboards/handshake.py)."""
    path = run_dir / THROUGHPUT_FILE
    if not path.exists():
        return {}
    figures = json.loads(path.read_text())
    return {"beats_per_cycle": round(figures["beats_per_cycle"], 4),
            "sink_ready_fraction": round(figures["sink_ready_fraction"], 4)}


def _cases_of(simulator: str, soak: bool) -> list[Case]:
    return [SOAK] if soak else CASES if simulator == "verilator" else ICARUS_CASES


class PlanError(Exception):
    """A regression plan that would run nothing, or not what was asked."""


def plan_runs(simulators: list[str] | None, seeds: list[int], names: list[str] | None,
              soak: bool) -> tuple[list[tuple[Case, str, int]], list[str]]:
    """(case, simulator, seed) of every run, and the warnings to show beside the results."""
    warnings = []
    requested = simulators is not None
    for simulator in simulators or []:
        if simulator not in toolchain.SIMULATORS:
            raise PlanError(f"unknown simulator {simulator!r}; valid: "
                            f"{', '.join(toolchain.SIMULATORS)}")
    available = []
    for simulator in simulators or list(toolchain.SIMULATORS):
        if simulator == "icarus" and not toolchain.icarus_available():
            if requested:
                raise PlanError(f"--simulators icarus: {toolchain.ICARUS_INSTALL_HINT}")
            warnings.append(f"icarus skipped: {toolchain.ICARUS_INSTALL_HINT}")
            continue
        available.append(simulator)
    candidates = {simulator: _cases_of(simulator, soak) for simulator in available}
    valid = [c.name(s) for s, cases in candidates.items() for c in cases]
    every = [c.name(s) for s in toolchain.SIMULATORS for c in _cases_of(s, soak)]
    for name in names or []:
        if name not in every:
            closest = difflib.get_close_matches(name, every, n=1)
            raise PlanError(f"unknown case {name!r}"
                            + (f"; closest: {closest[0]}" if closest else "")
                            + "\nvalid cases:\n  " + "\n  ".join(every))
        if name not in valid:
            raise PlanError(f"case {name!r} needs a simulator that is not in this run "
                            f"({', '.join(available) or 'none available'})"
                            + (f"; {warnings[0]}" if warnings else ""))
    plan = [(c, simulator, seed) for simulator, cases in candidates.items() for seed in seeds
            for c in cases if not names or c.name(simulator) in names]
    if not plan:
        raise PlanError("the plan selects no run")
    return plan, warnings


def on_lanes(plan: list[tuple[Case, str, int]], lanes: int
             ) -> tuple[list[tuple[Case, str, int]], list[str]]:
    """The plan's top cases on the lanes top with `lanes` lanes (each run once), and the warning
    that its block cases are left out (lanes are the top's)."""
    moved = list(dict.fromkeys((replace(case, lanes=lanes), simulator, seed)
                               for case, simulator, seed in plan if case.level == "top"))
    if not moved:
        raise PlanError(f"--lanes {lanes}: the plan holds no top case (lanes are the top's)")
    left = sorted({case.name(simulator) for case, simulator, _ in plan if case.level != "top"})
    return moved, [f"--lanes {lanes}: block cases left out: {', '.join(left)}"] if left else []


def regression_task(case: Case, simulator: str, seed: int, rtl: str, out: str, scale: float,
                    waves: bool, code_coverage: bool = False, optimised: bool | None = None
                    ) -> dict:
    """One run, on whichever worker Dask gives it: its summary row, with its coverage database
    (YAML text) so the client merges it without a shared file system.

    The run happens in a folder of this attempt and takes the run's own name only when it has
    finished: a worker killed mid-run can leave its simulator running on as an orphan, which
    must not write into the folder of the attempt Dask starts elsewhere. Attempts of processes
    no longer alive are removed first."""
    start = time.monotonic()
    runs = Path(out) / "runs"
    final = runs / run_name(case, simulator, seed, rtl)
    for stale in runs.glob(f"{final.name}{ATTEMPT}*"):
        if not _alive(int(stale.name.rsplit(ATTEMPT, 1)[1])):
            shutil.rmtree(stale, ignore_errors=True)
    attempt = f"{final.name}{ATTEMPT}{os.getpid()}"
    config = case_config(case, simulator, seed, Path(out), scale, rtl=rtl, folder=attempt)
    result = run_env_test(case.test, config, Path(out), run_name=attempt, waves=waves,
                          code_coverage=code_coverage, optimised=optimised)
    rerun = None
    if not result.passed and not waves:  # once more, same seed, waves on
        rerun = rerun_with_waves(case.test, config, Path(out), final.name, optimised=optimised)
    coverage = Path(config.coverage_file)
    row = {"case": case.name(simulator), "seed": seed, "simulator": simulator,
           "level": config.level, "rtl": config.rtl.name, "config": rtl,
           "passed": result.passed,
           "seconds": round(time.monotonic() - start, 1), "run_dir": str(final),
           "reproduce": config.repro, **_throughput(result.run_dir),
           "coverage": coverage.read_text() if result.passed and coverage.exists() else None,
           "log_tail": "" if result.passed else result.tail(30)}
    if rerun is not None:
        row.update(waves=str(rerun.waves), waves_window=rerun.window,
                   reproducible=rerun.reproducible, rerun=rerun.describe())
    shutil.rmtree(final, ignore_errors=True)
    os.replace(result.run_dir, final)
    return row


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def regression_tasks(plan: list[tuple[Case, str, int]], out: Path, scale: float, waves: bool,
                     configs: tuple[str, ...] = (DEFAULT_RTL,), code_coverage: bool = False
                     ) -> list[distributed.Task]:
    """A task per run of the plan and RTL configuration, keyed by the run and the RTL it runs
    (a resumed run after an RTL edit runs everything again)."""
    digest = toolchain.rtl_digest()[:10]
    samples = build_samples(plan, scale, configs)
    return [distributed.Task(
        f"{run_name(case, simulator, seed, rtl)}-x{scale:g}-rtl{digest}"
        + ("-code-coverage" if code_coverage else ""), regression_task,
        (case, simulator, seed, rtl, str(out.resolve()), scale, waves, code_coverage,
         samples[build_of(case, simulator, rtl)] >= toolchain.OPTIMISED_FROM_SAMPLES),
        case_config(case, simulator, seed, out, scale, rtl=rtl).repro)
        for rtl in configs for case, simulator, seed in plan]


def build_of(case: Case, simulator: str, rtl: str) -> tuple[str, str, str, int]:
    """What names a run's build among a regression's: its RTL, simulator, level and lanes."""
    return rtl, simulator, case.level, case.lanes


def build_samples(plan: list[tuple[Case, str, int]], scale: float, configs: tuple[str, ...]
                  ) -> dict[tuple[str, str, str, int], int]:
    """The samples the plan's runs put through each build (by RTL configuration, simulator,
    level and lanes): a build is optimised when its runs together reach
    toolchain.OPTIMISED_FROM_SAMPLES."""
    samples: dict[tuple[str, str, str, int], int] = {}
    for rtl in configs:
        for case, simulator, _ in plan:
            build = build_of(case, simulator, rtl)
            samples[build] = samples.get(build, 0) + int(case.count * scale) * case.lanes
    return samples


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=arguments.seed, nargs="+", default=[1])
    parser.add_argument("--simulators", nargs="+",
                        help=f"simulators to run (default: {', '.join(toolchain.SIMULATORS)}, "
                             "Icarus only where installed)")
    parser.add_argument("--cases", nargs="+", help="case names to run (default: all)")
    parser.add_argument("--scale", type=float, default=1.0, help="multiply request counts")
    parser.add_argument("--configs", nargs="+", default=[DEFAULT_RTL], choices=list(CONFIGS),
                        help=f"RTL configurations (default: {DEFAULT_RTL})")
    parser.add_argument("--soak", action="store_true", help="run only the 10^5-request soak")
    parser.add_argument("--waves", action="store_true", help="record waves in each run folder")
    parser.add_argument("--code-coverage", action="store_true",
                        help="Verilator line and toggle coverage per run, merged into "
                             f"OUT/{CODE_COVERAGE_FILE} (its own builds; Icarus runs add "
                             "functional coverage only)")
    parser.add_argument("--out", type=Path, default=default_build_root())
    parser.add_argument("--scheduler", help="Dask scheduler address (default: "
                        f"${distributed.SCHEDULER_VARIABLE}, else a local cluster)")
    parser.add_argument("--workers", type=int, help="local cluster workers (default: cores)")
    parser.add_argument("--resume", action="store_true",
                        help="keep the runs an interrupted regression finished (its journal)")
    parser.add_argument("--lanes", type=arguments.positive,
                        help="run the top cases on the top with this many lanes "
                             "(axis_vndf_sampler_lanes); block cases are left out")
    parser.add_argument("--quick", action="store_true",
                        help=f"only the runs of OUT/{RANK_FILE}, the smallest set that reaches "
                             "the full regression's coverage (nox -s rank writes it)")
    args = parser.parse_args()
    try:
        if args.quick:
            if args.cases or args.soak or args.simulators or args.lanes:
                raise PlanError("--quick runs the ranking's plan; it takes no --cases, "
                                "--simulators, --soak or --lanes")
            plans = quick_plan(args.out / RANK_FILE)
            warnings: list[str] = []
        else:
            plan, warnings = plan_runs(args.simulators, args.seeds, args.cases, args.soak)
            if args.lanes:
                plan, left_out = on_lanes(plan, args.lanes)
                warnings += left_out
            plans = [(plan, tuple(args.configs))]
    except PlanError as error:
        print(f"regression: {error}", file=sys.stderr)
        return 2
    for warning in warnings:
        print(f"WARNING: {warning}")
    tasks = [task for plan, configs in plans
             for task in regression_tasks(plan, args.out, args.scale, args.waves, configs,
                                          args.code_coverage)]
    journal = distributed.Journal(args.out / JOURNAL, args.resume)
    with distributed.connect(args.scheduler, args.workers) as client:
        results = distributed.run(client, tasks, journal, "regression", _describe)
    rows = [results[task.key] for task in tasks]
    return _summarise(rows, warnings, args)


def quick_plan(rank_file: Path) -> list[tuple[list[tuple[Case, str, int]], tuple[str, ...]]]:
    """The runs a ranking chose (env/rank.py), each as a plan of one run and its RTL."""
    if not rank_file.is_file():
        raise PlanError(f"--quick: no {rank_file}; rank a regression first (nox -s rank)")
    try:
        entries = json.loads(rank_file.read_text())["runs"]
    except (json.JSONDecodeError, KeyError, TypeError) as error:
        raise PlanError(f"--quick: {rank_file} is not a ranking's plan ({error!r})") from error
    by_name = {c.name(s): (c, s) for s in toolchain.SIMULATORS for c in _cases_of(s, False)}
    plans: list[tuple[list[tuple[Case, str, int]], tuple[str, ...]]] = []
    for entry in entries:
        if entry["case"] not in by_name:
            raise PlanError(f"--quick: {rank_file} names {entry['case']!r}, not a case")
        if entry["rtl"] not in CONFIGS:
            raise PlanError(f"--quick: {rank_file} names RTL {entry['rtl']!r}, not a "
                            "configuration")
        case, simulator = by_name[entry["case"]]
        plans.append(([(case, simulator, int(entry["seed"]))], (entry["rtl"],)))
    return plans


def _describe(task: distributed.Task, row: dict) -> str:
    verdict = "PASS" if row["passed"] else f"FAIL; reproduce: {row['reproduce']}"
    return f"{row['case']} {row['rtl']} seed {row['seed']} {verdict} ({row['seconds']:.0f} s)"


def _code_coverage(rows: list[dict], out: Path) -> None:
    """The Verilator runs' line and toggle coverage merged, per RTL module."""
    dats = [Path(r["run_dir"]) / code_coverage.DAT_FILE for r in rows
            if r["simulator"] == "verilator" and (Path(r["run_dir"]) / code_coverage.DAT_FILE)
            .is_file()]
    if not dats:
        print("code coverage: no Verilator run wrote a coverage.dat")
        return
    modules = code_coverage.by_module(dats)
    print(f"\ncode coverage of {len(dats)} Verilator runs (Icarus runs contribute functional "
          f"coverage only):\n{code_coverage.table(modules)}")
    print(f"code coverage: {code_coverage.write(modules, len(dats), out / CODE_COVERAGE_FILE)}")


def _summarise(rows: list[dict], warnings: list[str], args: argparse.Namespace) -> int:
    """The summary table, regression.json and the merged coverage of the passing runs."""
    print(f"\n{'case':56s} {'rtl':>24s} {'seed':>5s} {'result':>7s} {'seconds':>8s}")
    for row in rows:
        print(f"{row['case']:56s} {row['rtl']:>24s} {row['seed']:5d} "
              f"{'PASS' if row['passed'] else 'FAIL':>7s} {row['seconds']:8.1f}")
    for warning in warnings:
        print(f"{'WARNING: ' + warning:60s}")
    failed = [row for row in rows if not row["passed"]]
    for row in failed:
        print(f"FAILED {row['case']} seed {row['seed']}: log {row['run_dir']}/sim.log\n"
              f"{row['log_tail']}\nreproduce: {row['reproduce']}"
              + (f"\nrerun: {row['rerun']}" if "rerun" in row else ""))
    files = []
    for row in rows:
        if row["coverage"] is not None:
            path = args.out / "coverage" / "runs" / f"{row['case']}-{row['seed']}-{row['rtl']}.yml"
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(row["coverage"])
            row["coverage_file"] = str(path.resolve())
            files.append(str(path))
    missing: list[str] = []
    gaps = None  # judged only in a full regression
    merged = None
    if files:
        merged = args.out / "coverage" / "merged.yml"
        database = merge(files, merged)
        found = unmet_bins(database)
        partial = args.soak or args.cases or args.lanes
        print(f"coverage of {len(files)} runs: {merged}; {len(found)} bins below goal"
              + (" (goals apply to the full regression, not to a soak, a selection or other "
                 "lanes)"
                 if partial else ""))
        if not partial:
            gaps = found
            missing = [str(gap) for gap in gaps]
        for line in missing:
            print(f"  below goal: {line}")
        for name, path in exports.write_all(database, args.out / "coverage").items():
            print(f"coverage as {name}: {path}")
    print(f"JUnit: {junit.write(args.out / JUNIT_FILE, rows, list(ALL_POINTS), gaps, merged)}")
    if args.code_coverage:
        _code_coverage(rows, args.out)
    summary = {"runs": [{k: v for k, v in row.items() if k not in ("coverage", "log_tail")}
                        for row in rows],
               "warnings": warnings, "soak": args.soak,
               "coverage": {"runs": len(files), "below_goal": missing},
               "passed": not failed and not missing}
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "regression.json").write_text(json.dumps(summary, indent=1))
    print(f"{len(rows) - len(failed)} passed, {len(failed)} failed")
    return 0 if summary["passed"] else 1


if __name__ == "__main__":
    sys.exit(main())
