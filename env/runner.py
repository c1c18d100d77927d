"""Build the DUT of an EnvConfig and run one environment test on it, in a run folder of its own.

    from sampler_uvm.env.runner import run_env_test
    result = run_env_test("RandomTest", EnvConfig(...), Path("build/env"))
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from cocotb_tools.check_results import get_results

from sampler_uvm.env.axis import CLOCK_PERIOD_NS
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


def build_spec(config: EnvConfig, waves: bool = False, faults: bool = False,
               code_coverage: bool = False, optimised: bool | None = None
               ) -> toolchain.BuildSpec:
    """The simulator build an environment run of config needs (faults: the fault build;
    code_coverage: Verilator's counters, ignored on Icarus, which has none; optimised: None
    optimises a build for a run of toolchain.OPTIMISED_FROM_SAMPLES samples or more, where the
    caller knows no better: a regression counts every run through the build)."""
    lanes = {"LANES": config.lanes} if config.lanes > 1 else {}
    if optimised is None:
        optimised = config.count * config.lanes >= toolchain.OPTIMISED_FROM_SAMPLES
    verilator = config.simulator == "verilator"  # Icarus compiles no C++
    return toolchain.BuildSpec(config.port_level.toplevel, config.simulator, config.rtl,
                               parameters=lanes, waves=waves, faults=faults,
                               code_coverage=code_coverage and verilator,
                               optimised=optimised and verilator)


def run_env_test(test: str, config: EnvConfig, build_root: Path, run_name: str | None = None,
                 waves: bool = False, test_module: str = TEST_MODULE,
                 faults: bool = False, plusargs: list[str] | None = None,
                 code_coverage: bool = False, optimised: bool | None = None) -> EnvResult:
    spec = build_spec(config, waves, faults, code_coverage, optimised)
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


# the line where a run's failure is first reported: a checker's ERROR, or cocotb's "failed"
FAILURE_LINE = re.compile(r"^\s*(\d+(?:\.\d+)?)ns\s+(?:ERROR\s|WARNING\s+cocotb\.regression\s+"
                          r"\S+ failed)", re.MULTILINE)
WINDOW_CYCLES_BEFORE = 20  # the waves' window opens this many clocks before the failure
WINDOW_CYCLES_AFTER = 2
WAVES_FST = "waves.fst"  # an Icarus rerun's waves, in its run folder


@dataclass(frozen=True)
class WavesRerun:
    """A failed run run again with the same seed and waves on."""

    run_dir: Path
    waves: Path | None  # FST, or VCD where Verilator's FST writer cannot be built
    window: str  # the simulated time around the first failure, for the waves viewer
    reproducible: bool  # the rerun failed too

    def describe(self) -> str:
        if not self.reproducible:
            return (f"NOT REPRODUCIBLE: the rerun with the same seed and waves passed "
                    f"({self.run_dir / 'sim.log'})")
        return f"waves {self.waves or 'missing'} around {self.window}"


def failure_window(log: str) -> str:
    """The window of simulated time around where a log first reports its failure."""
    found = FAILURE_LINE.search(log)
    if found is None:
        return "no failure time in the log"
    at = float(found.group(1))
    start = max(0.0, at - WINDOW_CYCLES_BEFORE * CLOCK_PERIOD_NS)
    return f"{start:.0f} ns to {at + WINDOW_CYCLES_AFTER * CLOCK_PERIOD_NS:.0f} ns " \
           f"(failure at {at:.0f} ns)"


def rerun_with_waves(test: str, config: EnvConfig, build_root: Path, run_name: str,
                     faults: bool = False, plusargs: list[str] | None = None,
                     optimised: bool | None = None) -> WavesRerun:
    """Run a failed run again, same seed, waves on, in run_name-waves; where its waves are,
    the window around its first failure, and whether it failed again."""
    run_dir = build_root / "runs" / f"{run_name}-waves"
    for stale in [*run_dir.glob("*.fst"), *run_dir.glob("*.vcd")]:  # an earlier rerun's
        stale.unlink()
    # Icarus dumps into its build folder unless told where (cocotb's dumpfile_path plusarg);
    # Verilator into the folder it runs in
    dump = [f"+dumpfile_path={run_dir.resolve() / WAVES_FST}"] \
        if config.simulator == "icarus" else []
    result = run_env_test(test, config, build_root, run_name=run_dir.name, waves=True,
                          faults=faults, plusargs=[*(plusargs or []), *dump],
                          optimised=optimised)
    waves = next(iter(sorted(result.run_dir.glob("*.fst")) + sorted(result.run_dir.glob("*.vcd"))),
                 None)
    return WavesRerun(result.run_dir, waves, failure_window(result.log), not result.passed)


def default_build_root() -> Path:
    return toolchain.build_root() / "env"
