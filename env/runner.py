"""Build the DUT of an EnvConfig and run one environment test on it, in a run folder of its own.

    from sampler_uvm.env.runner import run_env_test
    result = run_env_test("RandomTest", EnvConfig(...), Path("build/env"))
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from cocotb_tools.check_results import get_results

from sampler_uvm.flow import toolchain
from sampler_uvm.vocabulary.run_config import ENV_VARIABLE, EnvConfig

TEST_MODULE = "sampler_uvm.env.environment"


@dataclass
class EnvResult:
    test: str
    passed: bool
    run_dir: Path
    log: str

    def tail(self, lines: int = 60) -> str:
        return "\n".join(self.log.splitlines()[-lines:])


def build_spec(config: EnvConfig, waves: bool = False,
               faults: bool = False) -> toolchain.BuildSpec:
    """The simulator build an environment run of config needs (faults: the fault build)."""
    return toolchain.BuildSpec(config.port_level.toplevel, config.simulator, config.rtl,
                               waves=waves, faults=faults)


def run_env_test(test: str, config: EnvConfig, build_root: Path, run_name: str | None = None,
                 waves: bool = False, test_module: str = TEST_MODULE,
                 faults: bool = False, plusargs: list[str] | None = None) -> EnvResult:
    spec = build_spec(config, waves, faults)
    runner, build_dir = toolchain.build(spec, build_root / "builds")
    run_dir = toolchain.run_folder(
        build_dir, build_root / "runs" / (run_name or f"{test}-{config.simulator}-{config.seed}"))
    log_file = run_dir / "sim.log"
    try:
        results = runner.test(test_module=test_module, test_filter=rf"\b{test}$",
                              hdl_toplevel=config.port_level.toplevel, build_dir=build_dir,
                              test_dir=run_dir, extra_env={ENV_VARIABLE: config.to_json()},
                              waves=waves, log_file=log_file, plusargs=plusargs or [])
        tests, failed = get_results(results)
        passed = tests == 1 and failed == 0
    except SystemExit:  # the runner exits when a test fails under pytest
        passed = False
    log = log_file.read_text() if log_file.exists() else ""
    return EnvResult(test, passed, run_dir, log)


def default_build_root() -> Path:
    return Path(os.environ.get("SAMPLER_BUILD_ROOT", "build")) / "env"
