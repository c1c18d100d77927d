"""nox sessions of sampler-uvm. `nox -s ci` is the gate .ci/run calls; `nox -s regression` is the
main job. Long and exhaustive runs have sessions of their own and stay out of the gate."""

from __future__ import annotations

import os
import shutil
import time
from pathlib import Path

import nox

nox.options.default_venv_backend = "venv"
nox.options.reuse_existing_virtualenvs = True
nox.options.sessions = ["ci"]

PYTHON = "3.11"
# the tests of the main job: every block against the model, the accuracy bounds, and the
# statistics the report shows (each records its result for it)
REPORTED_TESTS = (
    "tests/test_rtl.py", "tests/test_accuracy.py", "tests/test_sampling_rtl.py",
    "tests/test_chi2.py::test_rtl_passes_chi2",
    "tests/test_chi2.py::test_rtl_nearest_entry_table_measured",
    "tests/test_sample_discrepancy.py::test_rtl_passes",
    "tests/test_sample_discrepancy.py::test_rtl_nearest_entry_excess_is_its_lut",
    "tests/test_config_sweep.py::test_sweep_table",
    "tests/test_convergence.py::test_rtl_converges_like_golden",
    "tests/test_stability.py::test_gate_slice_finds_the_known_failures",
    "tests/test_scrambles.py::test_scrambles_keep_the_net_and_converge_like_owen",
)
# pytest-xdist: a worker per core; the tests that share a module's or session's computed result
# carry an xdist_group mark, so one worker runs them and computes it once (tests/test_parallel.py
# fails if the groups do not reach the scheduler, as under pytest 9.2: pytest-xdist#1386)
PARALLEL = ("-n", "auto", "--dist", "loadgroup")
# the JUnit files CI reads: gate.xml (the gate's tests), regression.xml (the main job's tests, its
# runs and coverage goals)
JUNIT_DIR = "build/junit"
# the sub-packages of sampler_uvm, each a top-level folder (setuptools package-dir)
PACKAGES = ("dut", "flow", "stats", "vocabulary", "sequences", "coverage", "scoreboards", "env",
            "reports", "benches")


def _install(session: nox.Session, *extras: str) -> None:
    target = f".[{','.join(extras)}]" if extras else "."
    session.install("-e", target)


def _lint_steps(session: nox.Session) -> None:
    """ruff, the layers contract (.importlinter), Verilator -Wall on every RTL module."""
    session.run("ruff", "check", ".")
    session.run("lint-imports")
    session.run("python", "-m", "sampler_uvm.flow.lint")


def _mypy_steps(session: nox.Session) -> None:
    """mypy over every sub-package. The package-dir mapping is invisible to mypy, so it reads a
    tree of links build/mypy/sampler_uvm/<folder> -> <folder>."""
    tree = Path("build/mypy")
    (tree / "sampler_uvm").mkdir(parents=True, exist_ok=True)
    for name in PACKAGES:
        link = tree / "sampler_uvm" / name
        if not link.is_symlink():
            link.symlink_to(Path(name).resolve())
    config = str(Path("pyproject.toml").resolve())
    with session.chdir(tree):
        session.run("mypy", "--config-file", config,
                    *[arg for name in PACKAGES for arg in ("-p", f"sampler_uvm.{name}")])


@nox.session(python=PYTHON)
def lint(session: nox.Session) -> None:
    """ruff, the layers contract, Verilator -Wall on every RTL module alone."""
    _install(session, "lint")
    _lint_steps(session)


@nox.session(python=PYTHON)
def mypy(session: nox.Session) -> None:
    """mypy over the package (strict for the port codec, formats, run config, coverage merge)."""
    _install(session, "lint")
    _mypy_steps(session)


@nox.session(python=PYTHON)
def unit(session: nox.Session) -> None:
    """The models: reference vectors, Sobol/scramble properties, accuracy bounds (sampled)."""
    _install(session, "test")
    session.run("pytest", "tests/test_model.py", "tests/test_accuracy.py", "-m", "not slow",
                *session.posargs)


@nox.session(python=PYTHON)
def rtl(session: nox.Session) -> None:
    """Every RTL block against the bit-exact model on Verilator and Icarus, both configurations."""
    _install(session, "test")
    session.run("pytest", *PARALLEL, "tests/test_rtl.py", *session.posargs)


@nox.session(python=PYTHON)
def regression(session: nox.Session) -> None:
    """The main job: every block against the model on Verilator, then the environment
    regression (simulators x seeds) with its merged coverage and HTML coverage report.
    Arguments go to the regression, e.g. nox -s regression -- --seeds 1 2 3."""
    _install(session, "test")
    started = time.monotonic()
    # the report is built whatever fails; its verdict is the session's status
    session.run("pytest", *PARALLEL, *REPORTED_TESTS, "-m", "not slow", "-k", "not icarus",
                f"--junitxml={JUNIT_DIR}/regression-tests.xml", success_codes=[0, 1])
    session.run("python", "-m", "sampler_uvm.env.regression", *session.posargs,
                success_codes=[0, 1])
    session.run("python", "-m", "sampler_uvm.env.junit", "merge",
                f"{JUNIT_DIR}/regression.xml", f"{JUNIT_DIR}/regression-tests.xml",
                "build/env/junit.xml")
    session.run("python", "-m", "sampler_uvm.reports.history", "append", "--kind", "regression",
                "--seconds", f"{time.monotonic() - started:.0f}")
    session.run("python", "-m", "sampler_uvm.reports.build_report", "--require-pass")


@nox.session(python=PYTHON)
def report(session: nox.Session) -> None:
    """reports/<run>/index.html from the last regression's outputs (nox -s report -- --run X)."""
    _install(session)
    session.run("python", "-m", "sampler_uvm.reports.build_report", *session.posargs)


@nox.session(python=PYTHON)
def results(session: nox.Session) -> None:
    """docs/results.md and the README's figures from measurements/ (-- --check: only compare)."""
    _install(session)
    session.run("python", "-m", "sampler_uvm.reports.results_page", *session.posargs)


@nox.session(python=PYTHON)
def coverage(session: nox.Session) -> None:
    """Merge the coverage database of every run under build/env/runs, write the HTML report."""
    _install(session)
    files = sorted(str(p) for p in Path("build/env/runs").glob("*/coverage.yml"))
    if not files:
        session.error("no coverage databases under build/env/runs: run a regression first")
    session.run("python", "-m", "sampler_uvm.reports.coverage_html", "build/env/reports/coverage",
                *files)


@nox.session(python=PYTHON)
def code_coverage(session: nox.Session) -> None:
    """The environment regression on Verilator coverage builds: line and toggle coverage per RTL
    module, merged over its runs (build/env-code-coverage; the report shows it)."""
    _install(session)
    session.run("python", "-m", "sampler_uvm.env.regression", "--code-coverage",
                "--simulators", "verilator", "--out", "build/env-code-coverage", *session.posargs)


@nox.session(python=PYTHON)
def rank(session: nox.Session) -> None:
    """Each run of the last regression by what it adds to coverage, and the smallest set of runs
    that reaches the same (build/env/rank.json: nox -s regression -- --quick runs it)."""
    _install(session)
    session.run("python", "-m", "sampler_uvm.env.rank", *session.posargs)


@nox.session(python=PYTHON)
def soak(session: nox.Session) -> None:
    """10^5 random requests under random valid gaps and backpressure, on each simulator."""
    _install(session)
    session.run("python", "-m", "sampler_uvm.env.regression", "--soak", *session.posargs)


@nox.session(python=PYTHON)
def exhaustive(session: nox.Session) -> None:
    """fixed_inv_sqrt_newton over every positive Q1.31 input (about 10 minutes)."""
    _install(session, "test")
    session.run("pytest", "tests/test_accuracy.py", "-m", "slow", "-s", *session.posargs)


@nox.session(python=PYTHON)
def bench(session: nox.Session) -> None:
    """Model throughput beside the float64 golden's; environment beside a bare cocotb loop;
    an unoptimised cocotb build beside an optimised one; batch runner beside the model;
    discrepancy kernels; every sampler, software and hardware, side by side (samples/s against
    accuracy)."""
    _install(session, "software")
    _provide_libllvm(session)
    session.run("python", "-m", "sampler_uvm.benches.bench_model")
    session.run("python", "-m", "sampler_uvm.benches.bench_env")
    session.run("python", "-m", "sampler_uvm.benches.bench_builds")
    session.run("python", "-m", "sampler_uvm.benches.bench_batch")
    session.run("python", "-m", "sampler_uvm.benches.bench_discrepancy")
    session.run("python", "-m", "sampler_uvm.benches.bench_samplers")
    session.run("python", "-m", "sampler_uvm.benches.figures")  # all of them in one table


def _provide_libllvm(session: nox.Session) -> None:
    """Mitsuba's vectorised variant needs a libLLVM 19 (stats/mitsuba.py): where none is found
    and Debian's apt can install it (as root), it is installed; else the bench says why its row
    is missing."""
    found = session.run("python", "-c", "from sampler_uvm.stats import mitsuba; "
                        "print(mitsuba.libllvm() or '')", silent=True)
    if found and found.strip():
        return
    if not (shutil.which("apt-get") and os.geteuid() == 0):
        session.warn("no libLLVM 19 and no apt-get as root: Mitsuba 3 runs scalar in the bench "
                     "(apt-get install libllvm19, or DRJIT_LIBLLVM_PATH)")
        return
    session.log("Mitsuba 3's vectorised variant needs libLLVM 19: apt-get install libllvm19")
    session.run("apt-get", "update", "-qq", external=True)
    session.run("apt-get", "install", "-y", "-qq", "--no-install-recommends", "libllvm19",
                external=True)


@nox.session(python=PYTHON)
def distributed(session: nox.Session) -> None:
    """A worker killed during a real regression; the regression on 1 and 2 Dask workers
    (efficiency) and the modelled wall time of a nightly on 8 / 32 / 128 workers."""
    _install(session, "test")
    session.run("pytest", "tests/test_distributed.py", "-m", "slow")  # a worker killed mid-run
    session.run("python", "-m", "sampler_uvm.benches.bench_distributed", *session.posargs)


@nox.session(python=PYTHON)
def bias(session: nox.Session) -> None:
    """Mean signed error of each output component over 10^7 requests, both configurations."""
    _install(session)
    session.run("python", "-m", "sampler_uvm.stats.bias", *session.posargs)


@nox.session(python=PYTHON)
def signoff(session: nox.Session) -> None:
    """The front's two picks (the advisor's, the most accurate under 80 DSP48E1) signed off on
    the 3 x 3 grid at 10^7 a cell: chi-square, impossible samples, bias (stats/signoff.py)."""
    _install(session)
    session.run("python", "-m", "sampler_uvm.stats.signoff", *session.posargs)


@nox.session(python=PYTHON)
def stability(session: nox.Session) -> None:
    """Stability maps of every sampling method over the full grid (stats/stability.py), the
    scrambles compared to N = 2^18 (stats/scrambles.py) and the impossible samples of every
    sweep configuration (stats/support.py), recorded for the report (about 20 minutes)."""
    _install(session, "test")
    session.run("pytest", "tests/test_stability.py", "tests/test_scrambles.py",
                "tests/test_support.py", "-m", "slow", "-s", *session.posargs)


@nox.session(python=PYTHON)
def mutants(session: nox.Session) -> None:
    """200 generated RTL mutants against the block benches (killed / survived / stillborn),
    each survivor then judged by a formal equivalence check (equivalent only when proven, to
    induction or to a bound); `-- --catalogue`: the curated mutants, every test that kills each."""
    _install(session, "test", "formal")
    session.run("pytest", "tests/test_formal.py", "-k", "equivalence")  # the judge's proof
    judged = [] if {"--catalogue", "--judge"} & set(session.posargs) else ["--equivalence"]
    session.run("python", "-m", "sampler_uvm.benches.mutation", *judged, *session.posargs)


@nox.session(python=PYTHON)
def synth(session: nox.Session) -> None:
    """Yosys synth_xilinx and synth_ecp5 per block and for the top, nextpnr-ecp5 Fmax; with
    --table, the committed figures and then lanes per device beside the CPU (stats/lanes.py)."""
    _install(session, "synth")
    session.run("python", "-m", "sampler_uvm.flow.synth", *session.posargs)
    if "--table" in session.posargs:
        session.run("python", "-m", "sampler_uvm.stats.lanes")


@nox.session(python=PYTHON)
def sweep(session: nox.Session) -> None:
    """The configuration sweep (stats/sweep.py): cost, accuracy (N* at a point and on a 3 x 3
    grid) and support (impossible samples on a grid) of every configuration, the Pareto front.
    Long (about 10 minutes of synthesis, 2 of accuracy, up to 1 of grid N* with --jobs 2 and 6 s
    of support per configuration);
    progress on stderr; resumable: only rows whose key changed are redone, each committed as
    it ends (measurements/sweep_table.json). -- --no-place: resources without nextpnr."""
    _install(session, "synth")
    session.run("python", "-m", "sampler_uvm.stats.sweep", *session.posargs)


@nox.session(python=PYTHON)
def advise(session: nox.Session) -> None:
    """The precision advisor: nox -s advise -- scenes/NAME.toml [--seed N]; without arguments,
    every shipped scene. Each advice is recorded in measurements/sweep_table.json for the report."""
    _install(session)
    runs = [session.posargs] if session.posargs else [
        [str(path)] for path in sorted(Path("scenes").glob("*.toml"))]
    for arguments in runs:
        session.run("python", "-m", "sampler_uvm.stats.advise", *arguments)


@nox.session(python=PYTHON)
def record_scenes(session: nox.Session) -> None:
    """Records the Cornell box's request histogram from Mitsuba 3 (scenes/cornell_box.toml)."""
    _install(session, "software")
    session.run("python", "-m", "sampler_uvm.stats.cornell_box", *session.posargs)


@nox.session(python=PYTHON)
def formal(session: nox.Session) -> None:
    """Every proof with its covers (a table: proof, block, mode, engine, result, depth,
    seconds), then every curated mutant against its proof (each must fail from reset), then the
    counterexamples the gate does not replay (the GGX tops', about 5 minutes, and
    shell_latency_5's) through the environment."""
    _install(session, "formal", "test")
    session.run("python", "-m", "sampler_uvm.flow.formal", *session.posargs)
    session.run("python", "-m", "sampler_uvm.flow.formal", "--mutants")
    session.run("pytest", "tests/test_formal.py", "-m", "slow", "-k", "replayed")


@nox.session(python=PYTHON)
def paper_rtl(session: nox.Session) -> None:
    """The paper's RTL (../shared/third_party, read by profiles/paper/) beside this project's
    blocks (profiles/ours/) on both simulators: build/paper_rtl/findings.json and its report
    build/paper_rtl/index.html. The paper's verdict is the report's; the session fails only
    when a run cannot be made."""
    _install(session, "test")
    profiles = sorted(str(p) for origin in ("paper", "ours")
                      for p in Path("profiles", origin).glob("*.toml"))
    session.run("python", "-m", "sampler_uvm.env.profile_run", *profiles, "--simulator", "all",
                "--shrink", "--out", "build/paper_rtl", *session.posargs, success_codes=[0, 1])
    session.run("python", "-m", "sampler_uvm.reports.profile_report", "build/paper_rtl")


@nox.session(python=PYTHON)
def ci(session: nox.Session) -> None:
    """The gate: the lint and mypy steps, then the whole test suite except the slow sessions."""
    _install(session, "lint", "test", "formal")
    started = time.monotonic()
    _lint_steps(session)
    _mypy_steps(session)
    # the builds compile through ccache's cache, shared by every checkout (flow/toolchain.py
    # use_compiler_cache): its counters, zeroed here and shown after, say how warm a gate's was
    session.run("ccache", "--zero-stats", silent=True)
    # the slowest 20 tests and their times close every gate's output (what to make leaner)
    session.run("pytest", *PARALLEL, "-m", "not slow", f"--junitxml={JUNIT_DIR}/gate.xml",
                "--durations=20", *session.posargs)
    session.run("ccache", "--show-stats")
    session.run("python", "-m", "sampler_uvm.reports.history", "append", "--kind", "gate",
                "--seconds", f"{time.monotonic() - started:.0f}")
