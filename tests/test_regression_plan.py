"""The regression's plan refuses bad input loudly: an unknown case (naming the closest), a
selection of nothing, a requested simulator that is missing; a missing second simulator in the
default plan is a warning the summary carries, never a silent skip."""

from __future__ import annotations

import subprocess
import sys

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
