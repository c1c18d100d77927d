"""A failing run comes back with its waves: the run again with the same seed and waves on
(env/runner.py's rerun_with_waves, what the regression does for every failure), the waves' file
and the window around the first failure named in the JUnit case; a rerun that passes is marked
not reproducible."""

from __future__ import annotations

import pytest

from sampler_uvm.env import junit
from sampler_uvm.env.runner import default_build_root, rerun_with_waves, run_env_test
from sampler_uvm.flow import catalogue, toolchain
from sampler_uvm.vocabulary.run_config import EnvConfig
from sampler_uvm.vocabulary.traffic import SINK_PROFILES, SOURCE_PROFILES

ROOT = default_build_root() / "faults"  # the fault build tests/test_faults.py builds too
FAULT = "invented_response"  # a response with no request: the protocol checker fails at once


def _config(seed: int) -> EnvConfig:
    """On Icarus: its builds take seconds (Verilator's waves build of the top a minute), and
    the fault fails the run at its third cycle."""
    return EnvConfig(simulator="icarus", seed=seed, count=64,
                     source=SOURCE_PROFILES.make("none"), sink=SINK_PROFILES.make("always"),
                     repro=f"python -m pytest tests/test_waves_rerun.py --sampler-seed {seed}")


@pytest.mark.rtl
def test_a_failure_comes_back_with_its_waves(sampler_seed, tmp_path):
    if not toolchain.icarus_available():
        pytest.skip(toolchain.ICARUS_INSTALL_HINT)
    config = _config(sampler_seed)
    plusargs = catalogue.plusargs(FAULT)
    first = run_env_test("SmokeTest", config, ROOT, run_name="failing", faults=True,
                         plusargs=plusargs)
    assert not first.passed, f"fault {FAULT} did not fail the run; log {first.run_dir}"
    rerun = rerun_with_waves("SmokeTest", config, ROOT, "failing", faults=True,
                             plusargs=plusargs)
    assert rerun.reproducible
    assert rerun.waves is not None and rerun.waves.stat().st_size > 0, rerun.run_dir
    assert rerun.waves.parent == rerun.run_dir  # this rerun's, beside its log
    assert "(failure at " in rerun.window and " ns to " in rerun.window, rerun.window
    row = {"case": "SmokeTest-top-icarus-none-always", "seed": sampler_seed, "rtl": "paper",
           "passed": False, "seconds": 1.0, "run_dir": str(first.run_dir),
           "reproduce": config.repro, "log_tail": first.tail(30), "waves": str(rerun.waves),
           "waves_window": rerun.window, "reproducible": True, "rerun": rerun.describe()}
    case = junit.run_case(row)
    assert str(rerun.waves) in case.result[0].message
    assert "response 1 without a request" in case.result[0].message
    assert f"waves_window: {rerun.window}" in case.system_out

    # the same run with no fault chosen passes: a failure its rerun does not repeat is loud
    passing = rerun_with_waves("SmokeTest", config, ROOT, "not-failing", faults=True)
    assert not passing.reproducible
    assert passing.describe().startswith("NOT REPRODUCIBLE")
