"""The pyuvm environment's tests on the RTL (the cases of env/regression.py), and the merged
coverage of those runs against coverage/goals.py, with the HTML coverage report written under
the build folder."""

from __future__ import annotations

import pytest

from sampler_uvm.coverage.database import merge
from sampler_uvm.coverage.goals import unmet_goals
from sampler_uvm.env.regression import CASES, ICARUS_CASES, case_config, run_case
from sampler_uvm.env.runner import default_build_root
from sampler_uvm.flow import toolchain
from sampler_uvm.reports import coverage_html

OUT = default_build_root()
# the coverage test merges the runs of every case: one pytest-xdist worker runs them all
pytestmark = pytest.mark.xdist_group("env_runs")
PLAN = [(case, "verilator") for case in CASES] + [(case, "icarus") for case in ICARUS_CASES]
# the lanes top's case runs in the main job's regression; in the gate the lanes top is driven by
# the fault tests' lanes control, the batch runner and its chi-square (its own build each)
GATE_PLAN = [(case, simulator) for case, simulator in PLAN if case.lanes == 1]


def _repro(case, simulator, seed) -> str:
    return (f"python -m pytest tests/test_env.py -k '{case.name(simulator)}' "
            f"--sampler-seed {seed} --sampler-waves")


@pytest.fixture(scope="session")
def env_runs(sampler_seed, sampler_waves):
    """Runs each case at most once per session, on demand."""
    results = {}

    def run(case, simulator):
        key = (case, simulator)
        if key not in results:
            if simulator == "icarus" and not toolchain.icarus_available():
                pytest.skip(toolchain.ICARUS_INSTALL_HINT)
            results[key] = run_case(case, simulator, sampler_seed, OUT,
                                    repro=_repro(case, simulator, sampler_seed),
                                    waves=sampler_waves)
        return results[key]

    return run


@pytest.mark.rtl
@pytest.mark.parametrize("case, simulator", [
    pytest.param(c, s, id=c.name(s), marks=[] if (c, s) in GATE_PLAN else [pytest.mark.slow])
    for c, s in PLAN])
def test_environment(case, simulator, env_runs, sampler_seed):
    result = env_runs(case, simulator)
    if not result.passed:
        pytest.fail(f"{case.name(simulator)} failed (seed {sampler_seed}); log "
                    f"{result.run_dir / 'sim.log'}:\n{result.tail()}\n"
                    f"reproduce: {_repro(case, simulator, sampler_seed)}", pytrace=False)


@pytest.mark.rtl
def test_coverage_goals_met(env_runs, sampler_seed, figures):
    """Merged coverage of the gate's runs meets every goal; the report names each bin."""
    files = []
    for case, simulator in GATE_PLAN:
        if simulator == "icarus" and not toolchain.icarus_available():
            continue
        assert env_runs(case, simulator).passed, f"{case.name(simulator)} failed"
        files.append(case_config(case, simulator, sampler_seed, OUT).coverage_file)
    database = merge(files, OUT / "coverage" / f"merged-{sampler_seed}.yml")
    page = coverage_html.write_html(database, OUT / "reports" / "coverage" / "index.html")
    missing = unmet_goals(database)
    figures.append(f"coverage: {len(files)} runs merged, report {page}; "
                   f"{len(missing)} bins below goal")
    assert not missing, "coverage goals missed:\n  " + "\n  ".join(missing)
