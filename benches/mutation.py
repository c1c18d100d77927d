"""The mutation session (nox -s mutants): sampled single-point mutants of the RTL (flow/mutate.py),
each run against the RTL benches of every block that contains the mutated module, on Verilator,
smallest block first, stopping at the first failure (-x), several mutants at once, each with a
timeout.

Verdicts: killed (a bench failed: the mutant changed a response, a latency or a handshake),
survived (every bench passed), stillborn (Verilator -Wall or the build rejects it: the gate's lint
would stop it before any test) and timeout (counted as killed: the gate would hang on it, and the
benches' hang checks fire long before the timeout). The kill rate is killed / (killed + survived);
a survivor is either a gap in the tests or an equivalent mutant, which this session cannot tell
apart by itself: with --equivalence each survivor goes to a formal equivalence check against the
original (flow/equivalence.py: a miter at every instance's parameters, temporal induction), and
only a proven or a bounded equivalence makes it equivalent, said which with its depth; the kill
rate leaves those out.

The curated catalogue (the `session` entries of flow/catalogue.toml, --catalogue) runs each of
its mutants against every block bench containing its module and the top-level environment's
runs (the control runs of tests/test_faults.py, on a build of the mutant), all of them, and
lists every test that kills it; a fault of the fault build is killed by the proofs that see it
(the tests marked fault(NAME): tests/test_faults.py for the environment's checkers,
tests/test_rtl.py for the block benches'). Each must be killed, by at least two tests unless its
entry says why only one can see it.

    python -m sampler_uvm.benches.mutation --count 200 --jobs 2 --seed 1
    python -m sampler_uvm.benches.mutation --catalogue --jobs 2
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import re
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import asdict, dataclass
from pathlib import Path

from sampler_uvm.flow import arguments, catalogue, equivalence, mutate, toolchain
from sampler_uvm.reports import results

REPO = Path(__file__).resolve().parents[1]
RTL_TESTS = REPO / "tests" / "test_rtl.py"
# the proofs that a checker fires on a fault, each marked with its fault (--sampler-fault)
FAULT_PROOFS = ("tests/test_faults.py::test_checker_fires_on_its_fault",
                "tests/test_rtl.py::test_bench_check_fires")
VERDICTS = ("killed", "survived", "equivalent", "stillborn", "timeout")
# the environment's runs a catalogue mutant meets at the top: all checkers, resets, a source
# driving tvalid in reset, the gap-free smoke run (tests/test_faults.py CONTROLS)
ENV_CONTROLS = ("random", "resets", "resets_valid_in_reset", "smoke")


@dataclass
class Outcome:
    mutant: mutate.Mutant
    verdict: str
    killed_by: str | None
    seconds: float
    detail: str


def bench_cases() -> list[str]:
    """The Verilator case ids of tests/test_rtl.py's block benches, in their order (kernels
    first, the top last)."""
    listing = subprocess.run(
        [sys.executable, "-m", "pytest", str(RTL_TESTS), "--collect-only", "-q",
         "-p", "no:cacheprovider", "-k", "test_block_matches_model and verilator"],
        cwd=REPO, capture_output=True, text=True, check=True).stdout
    return re.findall(r"test_block_matches_model\[([^\]]+)\]", listing)


def cases_for(mutant: mutate.Mutant, cases: list[str], modules: dict[str, set[str]]) -> list[str]:
    module = Path(mutant.file).stem
    return [case for case in cases if module in modules[_case_top(case, tuple(modules))]]


@functools.cache
def _case_top(case: str, modules: tuple[str, ...]) -> str:
    """The toplevel a case id names: the longest module name it starts with (a case id is its
    bench's toplevel, then the parameters and the simulator)."""
    return max((m for m in modules if case.startswith(m)), key=len)


def _run_in_group(command: list[str], env: dict, timeout_s: float
                  ) -> subprocess.CompletedProcess[str]:
    """command in a process group of its own, the whole group killed on timeout: a mutant that
    hangs a simulator must not leave it running under a pytest that was killed."""
    with subprocess.Popen(command, cwd=REPO, env=env, stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, text=True, start_new_session=True) as process:
        try:
            stdout, stderr = process.communicate(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
            process.communicate()
            raise
    return subprocess.CompletedProcess(command, process.returncode, stdout, stderr)


def run_mutant(mutant: mutate.Mutant, cases: list[str], work: Path, count: int,
               timeout_s: float) -> Outcome:
    started = time.monotonic()
    if not cases:
        return Outcome(mutant, "survived", None, 0.0, "no bench contains this module")
    rtl = mutant.apply(toolchain.RTL_DIR, work / "rtl")
    env = {**os.environ, "SAMPLER_RTL_DIR": str(rtl), "SAMPLER_BUILD_ROOT": str(work / "build")}
    command = [sys.executable, "-m", "pytest", str(RTL_TESTS), "-x", "-q", "-p",
               "no:cacheprovider", "--sampler-count", str(count), "-k", " or ".join(cases)]
    try:
        result = _run_in_group(command, env, timeout_s)
    except subprocess.TimeoutExpired:
        return Outcome(mutant, "timeout", None, time.monotonic() - started,
                       f"no verdict within {timeout_s:.0f} s")
    seconds = time.monotonic() - started
    output = result.stdout + result.stderr
    if result.returncode == 0:
        return Outcome(mutant, "survived", None, seconds, f"{len(cases)} benches passed")
    failed = re.search(r"FAILED \S+\[([^\]]+)\]", output)
    if "cocotb tests failed" in output and failed:
        return Outcome(mutant, "killed", failed.group(1), seconds,
                       next((line.strip() for line in output.splitlines()
                             if "differ" in line or "stalled" in line or "took" in line), ""))
    return Outcome(mutant, "stillborn", None, seconds,
                   next((line.strip() for line in output.splitlines() if "%Error" in line),
                        output.strip().splitlines()[-1] if output.strip() else ""))


@dataclass(frozen=True)
class Curated:
    """One of the session's curated mutants: its catalogue entry, located in the RTL in use (a
    fault of the fault build is judged by its proofs instead, and has no mutant)."""

    entry: catalogue.Entry
    mutant: mutate.Mutant | None

    @property
    def name(self) -> str:
        return self.entry.name

    def diff(self) -> str:
        return self.mutant.diff() if self.mutant else f"fault {self.name} of the fault build"


def curated(rtl_dir: Path | None = None) -> list[Curated]:
    """The catalogue's session entries, located in rtl_dir (default the RTL in use)."""
    return [Curated(e, None if e.fault else e.mutant(rtl_dir or toolchain.RTL_DIR))
            for e in catalogue.load() if e.session]


@dataclass
class CatalogueOutcome:
    entry: Curated
    killers: list[str]
    seconds: float
    detail: str

    @property
    def verdict(self) -> str:
        if self.killers:
            return ("killed" if len(self.killers) >= 2 or self.entry.entry.one_killer
                    else "one killer")
        if self.detail.startswith("no verdict"):
            return "timeout"
        return "stillborn" if self.detail.startswith("%Error") else "survived"


def _pytest_outcomes(command: list[str], env: dict, timeout_s: float) -> tuple[dict, str]:
    """node id -> PASSED / FAILED / ERROR of one pytest run (-rA), and its output."""
    try:
        result = _run_in_group(command + ["-rA", "-p", "no:cacheprovider"], env, timeout_s)
    except subprocess.TimeoutExpired:
        return {}, f"no verdict within {timeout_s:.0f} s"
    output = result.stdout + result.stderr
    return dict((node, state) for state, node in
                re.findall(r"^(PASSED|FAILED|ERROR) (\S+)", output, re.M)), output


def run_entry(entry: Curated, cases: list[str], modules: dict[str, set[str]], work: Path,
              count: int, timeout_s: float) -> CatalogueOutcome:
    """Every test that kills one curated mutant (no -x: all of them run)."""
    started = time.monotonic()
    if entry.mutant is None:
        states, output = _pytest_outcomes(
            [sys.executable, "-m", "pytest", "-q", *FAULT_PROOFS, "--sampler-fault", entry.name],
            dict(os.environ), timeout_s)
        killers = [f"proof {node.split('::')[-1]}" for node, state in states.items()
                   if state == "PASSED"]
        return CatalogueOutcome(entry, killers, time.monotonic() - started,
                                f"{len(states)} proofs of the fault")
    rtl = entry.mutant.apply(toolchain.RTL_DIR, work / "rtl")
    env = {**os.environ, "SAMPLER_RTL_DIR": str(rtl), "SAMPLER_BUILD_ROOT": str(work / "build")}
    benches = cases_for(entry.mutant, cases, modules)
    nodes = [f"tests/test_rtl.py::test_block_matches_model[{c}]" for c in benches]
    nodes += [f"tests/test_faults.py::test_runs_pass_without_a_fault[{c}]" for c in ENV_CONTROLS]
    states, output = _pytest_outcomes([sys.executable, "-m", "pytest", "-q", "--sampler-count",
                                       str(count), *nodes], env, timeout_s)
    seconds = time.monotonic() - started
    if not states:  # a timeout, or pytest itself failed
        return CatalogueOutcome(entry, [], seconds, output.strip().splitlines()[-1]
                                if output.strip() else "no output")
    build_error = next((line.strip() for line in output.splitlines() if "%Error" in line), "")
    if build_error and "PASSED" not in states.values():
        return CatalogueOutcome(entry, [], seconds, build_error)
    killers = [node.split("::")[-1] for node in nodes if states.get(node) in ("FAILED", "ERROR")]
    return CatalogueOutcome(entry, killers, seconds, f"{len(nodes)} tests")


def run_catalogue(args: argparse.Namespace) -> int:
    entries = curated()
    print(f"{len(entries)} curated mutants ({catalogue.CATALOGUE.name}); reproduce: python -m "
          f"sampler_uvm.benches.mutation --catalogue", flush=True)
    cases = bench_cases()
    modules = toolchain.module_hierarchy()
    outcomes: list[CatalogueOutcome] = []
    with ThreadPoolExecutor(args.jobs) as pool:
        futures = [pool.submit(run_entry, e, cases, modules, args.out.resolve() / f"c_{e.name}",
                               args.beats, args.timeout) for e in entries]
        for done, future in enumerate(as_completed(futures), start=1):
            outcome = future.result()
            outcomes.append(outcome)
            print(f"[{done}/{len(entries)}] {outcome.entry.name} ({outcome.entry.diff()}): "
                  f"{outcome.verdict}, {len(outcome.killers)} killer(s) "
                  f"({outcome.seconds:.0f} s)", flush=True)
    order = {e.name: i for i, e in enumerate(entries)}
    outcomes.sort(key=lambda o: order[o.entry.name])
    rows = [{"mutant": o.entry.name, "class": o.entry.entry.kind, "diff": o.entry.diff(),
             "verdict": o.verdict, "killed by": ", ".join(o.killers),
             "why only one": o.entry.entry.one_killer, "seconds": round(o.seconds, 1)}
            for o in outcomes]
    for row in rows:
        print(f"{row['mutant']:<36}{row['verdict']:<11}{row['killed by']}")
    complete = all(o.verdict == "killed" for o in outcomes)
    print(f"{sum(o.verdict == 'killed' for o in outcomes)} of {len(outcomes)} curated mutants "
          f"killed as required (every one, by two tests unless its entry says why one)")
    results.write("mutant_catalogue", {"rows": rows, "complete": complete,
                                       "reproduce": "python -m sampler_uvm.benches.mutation "
                                                    "--catalogue"})
    return 0 if complete else 1


def judge_survivors(outcomes: list[Outcome], work: Path, jobs: int,
                    progress: Callable[[], object]) -> None:
    """Survivors become equivalent when the formal check proves them so, to induction or to its
    depth; the others keep survived with the check's answer (a difference at the module's ports,
    or none in time). jobs survivors are judged at once; progress is called after each judgement
    (the record is rewritten)."""
    survivors = [o for o in outcomes if o.verdict == "survived"]
    instances = equivalence.instance_parameters(work)
    with ThreadPoolExecutor(jobs) as pool:
        futures = {pool.submit(equivalence.check, o.mutant, work / f"e{number:03d}", instances): o
                   for number, o in enumerate(survivors, start=1)}
        for done, future in enumerate(as_completed(futures), start=1):
            outcome = futures[future]
            verdict = future.result()
            outcome.verdict = "equivalent" if verdict.equivalent else "survived"
            outcome.detail = verdict.text()
            print(f"[equivalence {done}/{len(survivors)}] {outcome.mutant.diff()}: "
                  f"{verdict.text()}", flush=True)
            progress()


def table(outcomes: list[Outcome]) -> str:
    lines = [f"{'mutant':<44}{'verdict':<11}{'s':>6}  diff / killed by"]
    for o in outcomes:
        lines.append(f"{o.mutant.name:<44}{o.verdict:<11}{o.seconds:>6.0f}  {o.mutant.diff()}"
                     + (f"  [{o.killed_by}]" if o.killed_by else ""))
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--count", type=arguments.positive, default=200, help="mutants sampled")
    parser.add_argument("--seed", type=arguments.seed, default=1)
    parser.add_argument("--jobs", type=arguments.positive, default=2, help="mutants run at once")
    parser.add_argument("--beats", type=arguments.positive, default=2000, help="requests per bench")
    parser.add_argument("--timeout", type=float, default=900, help="seconds per mutant")
    parser.add_argument("--out", type=Path, default=Path("build") / "mutants")
    parser.add_argument("--equivalence", action="store_true",
                        help="judge each survivor by a formal equivalence check")
    parser.add_argument("--judge", type=Path, metavar="RESULTS_JSON",
                        help="judge the survivors of a saved session by the formal check")
    parser.add_argument("--catalogue", action="store_true",
                        help="run the curated catalogue instead of a sample, every killer listed")
    args = parser.parse_args(argv)
    if min(args.count, args.jobs, args.beats) < 1 or args.seed < 0 or args.timeout <= 0:
        parser.exit(2, "mutation: --count, --jobs and --beats must be >= 1, --seed >= 0 and "
                       "--timeout > 0\n")
    if args.judge and not args.judge.is_file():
        parser.exit(2, f"mutation: no saved session {args.judge}\n")
    # one compiler cache for every mutant's builds (each builds in a folder of its own)
    toolchain.use_compiler_cache()
    if args.catalogue:
        return run_catalogue(args)
    if args.judge:
        try:
            saved = json.loads(args.judge.read_text())
            saved_outcomes = [Outcome(mutate.Mutant(**o["mutant"]), o["verdict"], o["killed_by"],
                                      o["seconds"], o["detail"]) for o in saved["outcomes"]]
        except (ValueError, KeyError, TypeError) as error:
            parser.exit(2, f"mutation: {args.judge} is not a saved session ({error})\n")
        args.seed, args.count, args.equivalence = saved["seed"], saved["sampled"], True
        args.candidates = saved["candidates"]
        judge_survivors(saved_outcomes, args.out.resolve() / "equivalence", args.jobs,
                        lambda: record_session(saved_outcomes, args, saved["sampled"], False))
        return record_session(saved_outcomes, args, saved["sampled"], final=True)
    modules = toolchain.module_hierarchy(toolchain.RTL_DIR)
    mutants = mutate.sample(toolchain.RTL_DIR, args.count, args.seed)
    args.candidates = len(mutate.candidates(toolchain.RTL_DIR))
    print(f"{len(mutants)} of {args.candidates} candidate mutants, "
          f"seed {args.seed}; reproduce: {_reproduce(args)}", flush=True)
    cases = bench_cases()
    outcomes: list[Outcome] = []
    started = time.monotonic()
    with ThreadPoolExecutor(args.jobs) as pool:
        futures = {pool.submit(run_mutant, m, cases_for(m, cases, modules),
                               args.out.resolve() / f"m{i:04d}", args.beats, args.timeout): m
                   for i, m in enumerate(mutants)}
        for done, future in enumerate(as_completed(futures), start=1):
            outcome = future.result()
            outcomes.append(outcome)
            rate = done / (time.monotonic() - started)
            print(f"[{done}/{len(mutants)}] {outcome.mutant.diff()}: {outcome.verdict}"
                  f"{f' by {outcome.killed_by}' if outcome.killed_by else ''} "
                  f"({outcome.seconds:.0f} s; ETA {(len(mutants) - done) / rate:.0f} s)",
                  flush=True)
            # written as it goes, so a run stopped early still leaves what it judged
            record_session(outcomes, args, len(mutants), final=False)
    if args.equivalence:
        judge_survivors(outcomes, args.out.resolve() / "equivalence", args.jobs,
                        lambda: record_session(outcomes, args, len(mutants), False))
    return record_session(outcomes, args, len(mutants), final=True)


def _reproduce(args: argparse.Namespace) -> str:
    return (f"python -m sampler_uvm.benches.mutation --count {args.count} --seed {args.seed}"
            f"{' --equivalence' if args.equivalence else ''}")


def record_session(outcomes: list[Outcome], args: argparse.Namespace, sampled: int,
                   final: bool) -> int:
    """Counts, kill rate and rows to build/mutants/results.json and the report's results; the
    table and the summary printed once the session is over."""
    outcomes = sorted(outcomes, key=lambda o: o.mutant.name)
    counts = {v: sum(o.verdict == v for o in outcomes) for v in VERDICTS}
    judged = counts["killed"] + counts["timeout"] + counts["survived"]
    rate = (counts["killed"] + counts["timeout"]) / judged if judged else float("nan")
    if final:
        print(table(outcomes))
        print(f"killed {counts['killed']}, timeout {counts['timeout']}, survived "
              f"{counts['survived']}, equivalent {counts['equivalent']}, stillborn "
              f"{counts['stillborn']} of {len(outcomes)} run ({sampled} sampled): kill rate "
              f"{rate:.1%} of the {judged} that build and are not proven equivalent "
              f"(target >= 95%)")
    args.out.mkdir(parents=True, exist_ok=True)
    record = {"seed": args.seed, "sampled": sampled, "run": len(outcomes), "counts": counts,
              "kill_rate": rate, "candidates": args.candidates,
              "reproduce": _reproduce(args),
              "rows": [{"mutant": o.mutant.name, "diff": o.mutant.diff(), "verdict": o.verdict,
                        "killed by": o.killed_by or "", "seconds": round(o.seconds, 1),
                        "detail": o.detail} for o in outcomes]}
    (args.out / "results.json").write_text(json.dumps(
        {**record, "outcomes": [{**asdict(o), "mutant": asdict(o.mutant)} for o in outcomes]},
        indent=1))
    results.write("mutants", record)  # for the report's mutation section
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
