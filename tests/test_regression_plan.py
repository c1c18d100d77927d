"""The regression's plan refuses bad input loudly: an unknown case (naming the closest), a
selection of nothing, a requested simulator that is missing; a missing second simulator in the
default plan is a warning the summary carries, never a silent skip."""

from __future__ import annotations

import subprocess
import sys
from dataclasses import replace

import pytest

from sampler_uvm.env import regression
from sampler_uvm.flow import toolchain


def test_unknown_case_names_the_closest_and_exits_2():
    result = subprocess.run([sys.executable, "-m", "sampler_uvm.env.regression", "--cases",
                             "SmokeTest-top-verilator-none-alway", "--seeds", "1"],
                            capture_output=True, text=True)
    assert result.returncode == 2, result.stdout + result.stderr
    assert "closest: SmokeTest-top-verilator-none-always" in result.stderr
    assert "valid cases:" in result.stderr


def test_plan_errors():
    with pytest.raises(regression.PlanError, match="unknown case 'NoSuchTest'"):
        regression.plan_runs(None, [1], ["NoSuchTest"], soak=False)
    with pytest.raises(regression.PlanError, match="unknown simulator 'modelsim'"):
        regression.plan_runs(["modelsim"], [1], None, soak=False)
    with pytest.raises(regression.PlanError, match="needs a simulator"):
        regression.plan_runs(["verilator"], [1], ["SmokeTest-top-icarus-none-always"],
                             soak=False)
    with pytest.raises(regression.PlanError, match="selects no run"):
        regression.plan_runs(["verilator"], [], None, soak=False)


def test_missing_icarus(monkeypatch):
    monkeypatch.setattr(toolchain, "icarus_available", lambda: False)
    with pytest.raises(regression.PlanError, match="Icarus Verilog is not installed"):
        regression.plan_runs(["icarus"], [1], None, soak=False)
    plan, warnings = regression.plan_runs(None, [1], None, soak=False)
    assert {simulator for _, simulator, _ in plan} == {"verilator"}
    assert warnings and "icarus skipped" in warnings[0]


def test_lanes_move_the_top_cases_and_leave_the_block_cases_out_with_a_warning(tmp_path):
    plan, _ = regression.plan_runs(["verilator"], [1], None, soak=False)
    moved, warnings = regression.on_lanes(plan, 3)
    assert {case.lanes for case, _, _ in moved} == {3}
    assert {case.level for case, _, _ in moved} == {"top"}
    # the one-lane and two-lane RandomTest random/random cases become one run on three lanes
    assert len(moved) == len({(c, s, seed) for c, s, seed in moved})
    assert len(moved) == len({replace(c, lanes=1) for c, _, _ in moved})
    assert "RandomTest-topx3-verilator-random-random" in {c.name(s) for c, s, _ in moved}
    assert warnings and "block cases left out: CornersTest-block-verilator" in warnings[0]
    case = next(c for c, _, _ in moved if c.test == "SmokeTest")
    config = regression.case_config(case, "verilator", 5, tmp_path)
    assert config.lanes == 3
    assert ("--cases SmokeTest-top-verilator-none-always --seeds 5 --lanes 3"
            in config.repro), config.repro
    with pytest.raises(regression.PlanError, match="holds no top case"):
        regression.on_lanes([(c, s, seed) for c, s, seed in plan if c.level == "block"], 2)


@pytest.mark.parametrize("arguments, message", [
    (["--lanes", "0"], "--lanes: a count is an integer >= 1, got '0'"),
    (["--lanes", "2", "--cases", "SmokeTest-block-verilator-none-always"], "no top case"),
    (["--lanes", "2", "--quick"], "no --cases, --simulators, --soak or --lanes"),
])
def test_lanes_arguments_that_run_nothing_exit_2(arguments, message):
    result = subprocess.run([sys.executable, "-m", "sampler_uvm.env.regression", *arguments],
                            capture_output=True, text=True)
    assert result.returncode == 2, result.stdout + result.stderr
    assert message in result.stderr, result.stderr


def test_a_build_is_optimised_by_the_samples_of_every_run_through_it(tmp_path):
    """The default plan's runs on one seed put fewer than OPTIMISED_FROM_SAMPLES through each
    build (unoptimised, toolchain.UNOPTIMISED); the same plan on enough seeds optimises the top's
    build, though no single run reaches the threshold."""
    threshold = toolchain.OPTIMISED_FROM_SAMPLES
    one_seed, _ = regression.plan_runs(["verilator"], [1], None, soak=False)
    top = regression.build_of(regression.CASES[0], "verilator", regression.DEFAULT_RTL)
    per_seed = regression.build_samples(one_seed, 1.0, (regression.DEFAULT_RTL,))[top]
    assert per_seed == sum(c.count for c in regression.CASES if c.level == "top" and c.lanes == 1)
    assert per_seed < threshold
    seeds = list(range(1, threshold // per_seed + 2))
    many, _ = regression.plan_runs(["verilator"], seeds, None, soak=False)
    assert max(c.count for c, _, _ in many) < threshold
    tasks = regression.regression_tasks(many, tmp_path, 1.0, waves=False)
    optimised = {task.arguments[0].level: task.arguments[-1] for task in tasks
                 if task.arguments[0].lanes == 1}
    assert regression.build_samples(many, 1.0, (regression.DEFAULT_RTL,))[top] >= threshold
    assert optimised["top"] is True
    assert optimised["block"] is False  # its runs on as many seeds stay below
    specs = {flag: toolchain.BuildSpec("axis_vndf_sampler", optimised=flag)
             for flag in (True, False)}
    assert specs[True].key != specs[False].key, "an optimised build is a build of its own"
