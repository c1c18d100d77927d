"""The reviewer's report renders what the regression and the tests recorded, computes nothing of
its own, and says so at the top: the verdict, failing and missing items first. Built here into
a temporary build root from small recorded inputs of every kind."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from sampler_uvm.dut import model
from sampler_uvm.reports import results
from sampler_uvm.reports.page import CONFIG_NAMES, REPORTS_DIR


def _build(build_root: Path, run: str) -> tuple[str, str]:
    result = subprocess.run([sys.executable, "-m", "sampler_uvm.reports.build_report", "--run",
                             run, "--env", str(build_root / "env")], check=True,
                            capture_output=True, text=True,
                            env={**os.environ, "SAMPLER_BUILD_ROOT": str(build_root)})
    page = (REPORTS_DIR / run / "index.html").read_text()
    assert not re.search(r"https?://|<script|<link|@import", page), "fetches from the network"
    return page, result.stdout


def _record(monkeypatch, build_root: Path, name: str, **data) -> None:
    monkeypatch.setenv("SAMPLER_BUILD_ROOT", str(build_root))
    results.write(name, {"test": f"tests/x.py::{name}", "seed": 1,
                         "reproduce": f"python -m pytest tests/x.py -k {name}", **data})


def test_nothing_recorded_is_incomplete_and_names_the_producers(tmp_path):
    page, stdout = _build(tmp_path, "test-empty")
    assert "Verdict: INCOMPLETE" in page and "verdict INCOMPLETE" in stdout
    for producer in ("tests/test_chi2.py -k rtl", "tests/test_sampling_rtl.py",
                     "nox -s regression"):
        assert producer in page, producer


@pytest.fixture
def recorded(tmp_path, monkeypatch):
    """A build root with a regression (one run failed) and one result of every kind."""
    env = tmp_path / "env"
    (env / "coverage").mkdir(parents=True)
    (env / "runs" / "a").mkdir(parents=True)
    (env / "runs" / "a" / "latency.csv").write_text("latency_cycles\n62\n62\n70\n")
    runs = [{"case": c, "seed": 1, "simulator": "verilator", "level": "top", "rtl": "x",
             "passed": passed, "seconds": 1.0, "run_dir": "r", "reproduce": f"repro {c}"}
            for c, passed in (("GoodTest", True), ("BadTest", False))]
    (env / "regression.json").write_text(json.dumps({"runs": runs, "warnings": [],
                                                     "soak": False, "passed": False,
                                                     "coverage": {"runs": 1,
                                                                  "below_goal": []}}))
    labels = [f"[{k}/16,{k + 1}/16)" for k in range(16)]
    (env / "coverage" / "merged.yml").write_text(json.dumps(
        {"sampler.u0.uniform": {"bins:_hits": {label: 30 for label in sorted(labels)}}}))
    rng = np.random.default_rng(1)
    _record(monkeypatch, tmp_path, results.OUTCOMES, finished="now",
            tests={"tests/a.py::ok": {"outcome": "passed", "seconds": 0.1},
                   "tests/a.py::broken": {"outcome": "failed", "seconds": 0.1, "message": "x"}})
    _record(monkeypatch, tmp_path, "sampling", sizes=[16, 32], slope_ranges={},
            rows=[{"measure": m, "set": s, "N": n, "discrepancy": 1 / n, "fitted_slope": -1}
                  for m in ("L-inf", "L2") for s in ("a", "b", "c") for n in (16, 32)],
            fig5={s: rng.random((8, 2)) for s in ("a", "b", "c")})
    for config in CONFIG_NAMES:
        _record(monkeypatch, tmp_path, f"chi2_{config}", config=config, rows=[
            {"alpha": 0.5, "view_deg": 45.0, "samples": 10, "statistic": 1.0, "dof": 1,
             "p_value": 0.5, "zero_cell_hits": 0, "sidak_threshold": 1e-3, "result": "accept",
             "observed": rng.random((4, 8)), "expected": rng.random((4, 8))}])
        _record(monkeypatch, tmp_path, f"pulled_back_{config}", config=config, rows=[
            {"alpha": 0.5, "view_deg": 45.0, "mean_T2": 1.0, "reference_T2": 1.0,
             "excess": 0.0, "p_value": 0.5, "result": "accept", "T2": rng.random(5),
             "reference": rng.random(5)}])
        _record(monkeypatch, tmp_path, f"bias_{config}", config=config, requests=10,
                target=1e-6, rows=[{"component": c, "mean": 1e-7, "interval_99": 1e-7,
                                    "reach": 2e-7} for c in ("m_x", "m_y", "m_z")])
        _record(monkeypatch, tmp_path, f"convergence_{config}", config=config, reference=1.0,
                pixels=4, alpha=0.5, view_deg=40.0, judged_to=16384, f_test_p=0.5,
                result="accept",
                curves=[{"method": m, "counts": [1, 2, 4], "rmse": [1, 0.5, 0.25],
                         "slope": -1.0} for m in ("golden", "RTL")])
    _record(monkeypatch, tmp_path, "support_gate", requests=10, summary=["paper: 1 impossible"],
            cells=[{"config": "paper", "alpha": 0.7, "view_degrees": 60.0, "requests": 10,
                    "below_horizon": 0, "behind_view": 1, "impossible": 1, "deepest": -1e-3,
                    "smallest_u1": 0.9999},
                   {"config": "paper", "alpha": 0.1, "view_degrees": 15.0, "requests": 10,
                    "below_horizon": 0, "behind_view": 0, "impossible": 0, "deepest": None,
                    "smallest_u1": None}])
    _record(monkeypatch, tmp_path, "config_sweep", alpha=0.5, view_deg=45.0, pixels=4,
            sizes=[64], reject_level=0.01, largest_accepted={"lut8": 64},
            rows=[{"config": "lut8", "lut_bits": 8, "interp": 0, "N": 64, "T2_excess": 0.0,
                   "p_value": 0.5}])
    return tmp_path


def test_failures_first_and_every_figure_with_its_numbers(recorded):
    page, _ = _build(recorded, "test-recorded")
    assert "Verdict: FAIL" in page
    summary = page.split('<div class="summary">', 1)[1].split("</div>", 1)[0]
    assert summary.index("BadTest") < summary.index("environment regression"), "failures first"
    assert "tests/a.py::broken" in summary
    assert page.index("BadTest") < page.index("GoodTest"), "the failed run leads the table"
    figures = re.findall(r'<img alt="([^"]+)" src="data:image/png;base64,', page)
    assert {"latency", "fig5_points", "discrepancy", "vndf_chi2", "pulled_back_discrepancy",
            "config_sweep", "convergence"} <= set(figures)
    for name in figures:
        assert (REPORTS_DIR / "test-recorded" / f"{name}.csv").stat().st_size > 0, name
    bins = re.findall(r"<td>\[(\d+)/16,", page)
    assert bins == [str(k) for k in range(16)], f"coverage bins out of numeric order: {bins}"
    assert "Recorded by tests/x.py::sampling (seed 1)" in page
    assert f"bias {model.PAPER_CONFIG.name}" in summary
    assert "Synthesis: cost and clock of each block" in page
    assert "paper: 1 impossible" in page and "impossible samples" in summary
    assert "Lanes per device: a lane is a whole sampler" in page
    assert "The two-lane paper top" in page


def _sweep_table() -> dict:
    """A synthetic sweep table whose rows are current for this RTL and model: three configurations
    with cost and accuracy, the others without."""
    from sampler_uvm.stats import sweep
    table: dict = {"cost": {}, "accuracy": {}, "support": {}}
    for config, dsp, lut, bias_worst, n_star, spp in (
            (sweep.CONFIGS[0], 58, 9000, 4e-5, 1 << 15, 256),
            (model.PAPER_CONFIG, 76, 10000, 3e-6, 1 << 20, 1024),
            (model.HIGH_PRECISION_CONFIG, 90, 11000, 1e-8, None, 1 << 16)):
        table["cost"][config.name] = {
            "key": sweep.cost_block(config).cache_key(), "latency": 200, "fmax_mhz": 120.0,
            "xc7": {"DSP48E1": dsp, "LUT": lut, "FF": 1, "BRAM": 1},
            "ecp5": {"MULT18X18D": dsp, "LUT4": lut, "DP16KD": 1}, "ecp5_over": {}}
        table["accuracy"][config.name] = {
            "key": sweep.accuracy_key(config, sweep.FULL), "angle_median_rad": 1e-5,
            "angle_p999_rad": 1e-3, "angle_max_rad": 1e-2, "bias": [bias_worst / 2] * 3,
            "bias_half_width": [bias_worst / 2] * 3, "bias_worst": bias_worst,
            "largest_spp": spp, "n_star": n_star,
            "golden_p_at_n_star": 0.5 if n_star else None, "n_star_believed": True}
        # the cheapest emits impossible samples in one cell: no budget takes it
        impossible = 5 if config == sweep.CONFIGS[0] else 0
        table["support"][config.name] = {"key": sweep.support_key(config),
                                         "impossible": impossible,
                                         "failing_cells": [[0.1, 85.0, 5]] if impossible else []}
    return table


def _cost_accuracy_report(table: dict, tmp_path, monkeypatch):
    """The report's cost-accuracy section drawn from `table` as the committed sweep table."""
    from sampler_uvm.reports.page import Report
    from sampler_uvm.reports.sections import cost_accuracy
    from sampler_uvm.stats import sweep
    path = tmp_path / "sweep_table.json"
    path.write_text(json.dumps(table))
    monkeypatch.setattr(sweep, "TABLE_FILE", path)
    report = Report(tmp_path / "report")
    cost_accuracy.cost_accuracy_section(report)
    return report


def test_cost_accuracy_section_draws_the_front_and_the_budget_advice(tmp_path, monkeypatch):
    from sampler_uvm.stats import sweep
    report = _cost_accuracy_report(_sweep_table(), tmp_path, monkeypatch)
    page = "".join(report.sections)
    assert 'alt="cost_accuracy"' in page and 'alt="throughput_per_dsp"' in page
    front = f"Pareto front: {sweep.CONFIGS[0].name}, {model.PAPER_CONFIG.name}, " \
            f"{model.HIGH_PRECISION_CONFIG.name}"
    assert front in page
    assert f"1 spp: {model.PAPER_CONFIG.name} (bias 3.0e-06)" in page
    assert f"1024 spp: {model.PAPER_CONFIG.name} (bias 3.0e-06)" in page
    assert "The support: 1 of 3 configurations emit impossible samples" in page
    assert f"{model.PAPER_CONFIG.name} emits none" in page
    assert f"65536 spp: {model.HIGH_PRECISION_CONFIG.name}" in page
    assert "no current advice" in page  # none recorded in this table
    assert any("configurations without a current cost" in w for w in report.summary.warnings)


def test_cost_accuracy_section_says_when_no_configuration_is_placed(tmp_path, monkeypatch):
    table = _sweep_table()
    for row in table["cost"].values():
        row["fmax_mhz"] = None
    report = _cost_accuracy_report(table, tmp_path, monkeypatch)
    assert 'alt="throughput_per_dsp"' not in "".join(report.sections)
    assert any("no configuration placed" in w for w in report.summary.warnings)


def test_cost_accuracy_section_names_the_configurations_not_yet_placed(tmp_path, monkeypatch):
    table = _sweep_table()
    table["cost"][model.PAPER_CONFIG.name]["fmax_mhz"] = None
    report = _cost_accuracy_report(table, tmp_path, monkeypatch)
    assert 'alt="throughput_per_dsp"' in "".join(report.sections)
    assert any(f"2 of 3 configurations placed, so the samples/s per DSP chart lacks "
               f"{model.PAPER_CONFIG.name} " in w for w in report.summary.warnings)
    table["cost"][model.PAPER_CONFIG.name]["fmax_mhz"] = 120.0
    report = _cost_accuracy_report(table, tmp_path, monkeypatch)
    assert not any("configurations placed" in w for w in report.summary.warnings)
