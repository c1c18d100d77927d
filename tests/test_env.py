"""The pyuvm environment's tests on the RTL, and its coverage against the goals.

Each case builds the DUT of its level and simulator once (cached across cases) and runs one
environment test in its own run folder under build/env/runs; the coverage databases of the
gate's runs are merged and checked against coverage/goals.py, and the HTML coverage report is
written to reports/coverage/ under the build folder.
"""

from __future__ import annotations

import pytest

from sampler_uvm.coverage import report
from sampler_uvm.dut import toolchain
from sampler_uvm.env.config import EnvConfig, Profile
from sampler_uvm.env.runner import default_build_root, run_env_test

BUILD_ROOT = default_build_root()
COVERAGE_DIR = BUILD_ROOT / "coverage"

# (test, level, simulator, source profile, sink profile, count)
CASES = [
    ("SmokeTest", "top", "verilator", "none", "always", 256),
    ("RandomTest", "top", "verilator", "random", "random", 3000),
    ("RandomTest", "top", "verilator", "bursts", "periodic", 1500),
    ("RandomTest", "top", "verilator", "long_idles", "long_stalls", 1500),
    ("RandomTest", "top", "verilator", "none", "stall_when_full", 1500),
    ("CornersTest", "top", "verilator", "random", "random", 0),
    ("InvalidInputsTest", "top", "verilator", "random", "random", 700),
    ("ResetDuringTrafficTest", "top", "verilator", "none", "random", 1000),
    ("CoverageClosureTest", "top", "verilator", "none", "random", 6000),
    ("SmokeTest", "block", "verilator", "none", "always", 256),
    ("RandomTest", "block", "verilator", "random", "random", 2000),
    ("CornersTest", "block", "verilator", "random", "random", 0),
    ("SmokeTest", "top", "icarus", "none", "always", 256),
    ("RandomTest", "top", "icarus", "random", "random", 1000),
    ("ResetDuringTrafficTest", "top", "icarus", "none", "random", 400),
]


def case_id(case) -> str:
    test, level, simulator, source, sink, _ = case
    return f"{test}-{level}-{simulator}-{source}-{sink}"


def case_config(case, seed: int) -> EnvConfig:
    test, level, simulator, source, sink, count = case
    name = case_id(case)
    return EnvConfig(
        simulator=simulator, level=level, seed=seed, count=count,
        source=Profile(kind=source, probability=0.3), sink=Profile(kind=sink, probability=0.3),
        coverage_file=str((COVERAGE_DIR / f"{name}-{seed}.yml").resolve()),
        repro=f"python -m pytest tests/test_env.py -k '{name}' --sampler-seed {seed}",
    )


@pytest.fixture(scope="session")
def env_runs(sampler_seed):
    """Runs each case at most once per session, on demand."""
    results = {}

    def run(case):
        if case not in results:
            if case[2] == "icarus" and not toolchain.icarus_available():
                pytest.skip(toolchain.ICARUS_INSTALL_HINT)
            config = case_config(case, sampler_seed)
            results[case] = run_env_test(case[0], config, BUILD_ROOT,
                                         run_name=f"{case_id(case)}-{sampler_seed}")
        return results[case]

    return run


@pytest.mark.rtl
@pytest.mark.parametrize("case", CASES, ids=[case_id(c) for c in CASES])
def test_environment(case, env_runs, sampler_seed):
    result = env_runs(case)
    if not result.passed:
        pytest.fail(f"{case_id(case)} failed (seed {sampler_seed}); log "
                    f"{result.run_dir / 'sim.log'}:\n{result.tail()}\nreproduce: "
                    f"{case_config(case, sampler_seed).repro}", pytrace=False)


@pytest.mark.rtl
def test_coverage_goals_met(env_runs, sampler_seed, figures):
    """Merged coverage of the gate's runs meets every goal; the HTML report names each bin."""
    files = []
    for case in CASES:
        if case[2] == "icarus" and not toolchain.icarus_available():
            continue
        result = env_runs(case)
        assert result.passed, f"{case_id(case)} failed; see test_environment"
        files.append(case_config(case, sampler_seed).coverage_file)
    merged = COVERAGE_DIR / f"merged-{sampler_seed}.yml"
    database = report.merge(files, merged)
    html = report.write_html(database, BUILD_ROOT / "reports" / "coverage" / "index.html")
    missing = report.unmet(database)
    figures.append(f"coverage: {len(files)} runs merged into {merged}, HTML {html}; "
                   f"{len(missing)} bins below goal")
    assert not missing, "coverage goals missed:\n  " + "\n  ".join(missing)
