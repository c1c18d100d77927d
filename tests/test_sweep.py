"""The configuration sweep (stats/sweep.py): its chi-square detectability finds a wrong sampler
and not the golden, its accuracy row measures what the bias module does, its Pareto front and
budget advice follow their definitions, and a stale cached row is never shown as current."""

from __future__ import annotations

import numpy as np
import pytest

from sampler_uvm.dut import fixed_point, model
from sampler_uvm.dut.model import PAPER_CONFIG, SamplerConfig
from sampler_uvm.stats import bias, golden, mistakes, scenes, sweep

SMALL = sweep.Sizes(requests=1 << 16, spp_sizes=(1 << 6, 1 << 8), spp_pixels=16,
                    detect_log2=tuple(range(10, 17)))


def _signed_read(u0, u1, alpha_q31, wi_q31):
    """The paper's integrated-core failure: u1 >= 0.5 read as signed."""
    return mistakes.u_signed_read(fixed_point.from_u32(u0), fixed_point.from_u32(u1),
                                     fixed_point.from_q31(alpha_q31), fixed_point.from_q31(wi_q31))


def test_detectability_finds_the_signed_read_and_not_the_golden(sampler_seed, figures):
    wrong = sweep.detectability(_signed_read, SMALL.detect_log2, sampler_seed)
    right = sweep.detectability(scenes.golden_sample, SMALL.detect_log2, sampler_seed)
    figures.append(f"sweep N*: the u1 signed read detected at N = {wrong['n_star']}, the golden "
                   f"{right['n_star'] or 'never'} to 2^{SMALL.detect_log2[-1]}")
    assert wrong["n_star"] == 1 << SMALL.detect_log2[0], (wrong, sampler_seed)
    assert right["n_star"] is None, (right, sampler_seed)
    # the doubling stops at N*: no N beyond it was tested
    assert max(int(n) for n in wrong["p_values"]) == wrong["n_star"]


def test_accuracy_row_agrees_with_the_bias_module(sampler_seed):
    row = sweep.angle_and_bias(PAPER_CONFIG, 1 << 16, sampler_seed)
    measured = bias.measure(PAPER_CONFIG, 1 << 16, sampler_seed)
    assert np.allclose(row["bias"], measured.mean, rtol=1e-9, atol=1e-15)
    assert row["bias_worst"] == pytest.approx(measured.worst, rel=1e-9)
    assert 0 < row["angle_median_rad"] <= row["angle_p999_rad"] <= row["angle_max_rad"]


def test_a_narrow_table_measures_worse_than_the_paper(sampler_seed):
    """LUT_BITS 8 and one Newton iteration against the paper's datapath: a larger angle error,
    fewer samples per pixel and an earlier chi-square detection (a sweep that ranked them the
    other way round would advise the wrong hardware)."""
    narrow, paper = (sweep.measure_accuracy(config, SMALL, {}) for config in
                     (SamplerConfig(8, 0, 1), PAPER_CONFIG))
    assert narrow["angle_median_rad"] > paper["angle_median_rad"]
    assert narrow["largest_spp"] is not None and paper["largest_spp"] is not None
    assert narrow["largest_spp"] <= paper["largest_spp"]
    assert sweep.detect_rank(narrow) <= sweep.detect_rank(paper)


def _row(name: str, dsp: int, lut: int, bias_worst: float, n_star: int | None,
         largest_spp: int = 1024, impossible: int = 0, visible_proven: bool = False) -> dict:
    return {"config": name, "DSP48E1": dsp, "LUT": lut, "bias_worst": bias_worst,
            "n_star": n_star, "largest_spp": largest_spp, "impossible": impossible,
            "impossible_cells": min(impossible, 1), "visible_proven": visible_proven}


def test_pareto_front_and_budget_advice():
    rows = [_row("cheap", 10, 100, 1e-4, 1 << 12, largest_spp=256),
            _row("dominated", 12, 200, 2e-4, 1 << 11, largest_spp=256),
            _row("middle", 12, 150, 1e-6, 1 << 20),
            _row("best", 20, 300, 1e-8, None, largest_spp=1 << 16),
            {**_row("uncosted", 0, 0, 0.0, None), "DSP48E1": None, "LUT": None}]
    assert sweep.pareto_front(rows) == ["cheap", "middle", "best"]
    assert sweep.cheapest_for_budget(rows, 16)["config"] == "cheap"
    assert sweep.cheapest_for_budget(rows, 1024)["config"] == "middle"
    assert sweep.cheapest_for_budget(rows, 1 << 16)["config"] == "best"
    assert sweep.cheapest_for_budget(rows, 1 << 17) is None


def test_the_support_is_a_criterion_of_the_front_and_bars_a_budget():
    """A configuration that emits impossible samples is no budget's pick however cheap and
    accurate; a guarded one with the same figures dominates one that merely showed none; a row
    whose support is not measured is left off the front."""
    rows = [_row("leaky", 10, 100, 1e-8, None, largest_spp=1 << 16, impossible=3),
            _row("unseen", 12, 150, 1e-8, None, largest_spp=1 << 16),
            _row("guarded", 12, 150, 1e-8, None, largest_spp=1 << 16, visible_proven=True),
            {**_row("unmeasured", 5, 50, 1e-9, None), "impossible": None}]
    assert sweep.pareto_front(rows) == ["leaky", "guarded"]
    assert sweep.cheapest_for_budget(rows, 16)["config"] == "unseen"
    assert [sweep.support_text(r) for r in rows[:3]] == ["3 in 1 cells", "0 seen", "0, proven"]


def test_the_support_row_sums_its_cells_and_is_keyed_by_its_grid(monkeypatch):
    """measure_support over a small grid: its totals are the cells' (the paper configuration
    puts its impossible samples where the cap cancels, found by stats/support.py directly), and
    a change of the grid's size makes the row stale."""
    from sampler_uvm.stats import support
    monkeypatch.setattr(support, "FULL_ALPHAS", (0.05,))
    monkeypatch.setattr(support, "FULL_VIEWS_DEGREES", (45.0, 60.0))
    monkeypatch.setattr(sweep, "SUPPORT_REQUESTS", 1 << 18)
    row = sweep.measure_support(PAPER_CONFIG)
    cells = support.support_table({"paper": PAPER_CONFIG}, (0.05,), (45.0, 60.0), 1 << 18,
                                  sweep.SUPPORT_SEED)
    assert row["impossible"] == sum(c.impossible for c in cells)
    assert row["requests"] == 2 << 18 and row["cells"] == 2
    assert [cell[2] for cell in row["failing_cells"]] == [c.impossible for c in cells
                                                          if c.impossible]
    table = {"support": {PAPER_CONFIG.name: row}}
    assert sweep.current_support(table, PAPER_CONFIG) == row
    monkeypatch.setattr(sweep, "SUPPORT_REQUESTS", 1 << 17)
    assert sweep.current_support(table, PAPER_CONFIG) is None


def test_the_grid_n_star_is_the_first_cell_to_reject_within_the_golden_s_reach(monkeypatch):
    """measure_detect_grid on two cells at small sizes: the paper configuration (compiled model)
    is rejected in neither; the u1 signed read is rejected at the first N of every cell and the
    grid's N* names the first cell; no cell is tested past the golden's reach there; the row
    is stale when the grid changes; and the front's rank takes the earlier of the two N*."""
    monkeypatch.setattr(sweep, "FULL", SMALL)
    monkeypatch.setattr(sweep, "GRID_ALPHAS", (0.3,))
    monkeypatch.setattr(sweep, "GRID_VIEWS_DEGREES", (15.0, 60.0))
    golden_grid = sweep.measure_golden_grid()
    assert [c["reach"] for c in golden_grid["cells"]] == [1 << SMALL.detect_log2[-1]] * 2
    paper = sweep.measure_detect_grid(PAPER_CONFIG, golden_grid)
    assert paper["n_star"] is None and paper["reach"] == 1 << SMALL.detect_log2[-1], paper
    in_processes = sweep.measure_detect_grid(PAPER_CONFIG, golden_grid, jobs=2)
    assert in_processes["cells"] == paper["cells"], "a cell's figures depend on its process"
    golden_grid["cells"][1]["reach"] = 1 << 12  # the golden rejected there beyond 2^12
    monkeypatch.setattr(scenes, "config_sample", lambda config, compiled=False: _signed_read)
    wrong = sweep.measure_detect_grid(PAPER_CONFIG, golden_grid)
    assert wrong["n_star"] == 1 << SMALL.detect_log2[0] and wrong["n_star_at"] == [0.3, 15.0]
    assert [c["n_star"] for c in wrong["cells"]] == [1 << SMALL.detect_log2[0]] * 2
    assert wrong["reach"] == 1 << 12
    assert max(int(n) for n in wrong["cells"][1]["p_values"]) <= 1 << 12
    table = {"detect_grid": {PAPER_CONFIG.name: wrong}}
    assert sweep.current_grid(table, PAPER_CONFIG) == wrong
    monkeypatch.setattr(sweep, "GRID_VIEWS_DEGREES", (15.0, 85.0))
    assert sweep.current_grid(table, PAPER_CONFIG) is None
    point = {"n_star": 1 << 20, "bias": [0.0] * 3, "bias_half_width": [0.0] * 3}
    row = sweep.flat_row(PAPER_CONFIG, None, point, None, wrong)
    assert sweep.detect_rank(row) == 1 << SMALL.detect_log2[0]
    assert sweep.grid_text(row) == "1.02e+03 (0.3/15)"
    row = sweep.flat_row(PAPER_CONFIG, None, point, None, paper)
    assert sweep.detect_rank(row) == 1 << 20 and sweep.grid_text(row) == "> 6.55e+04"
    unmeasured = sweep.flat_row(PAPER_CONFIG, None, point)
    assert sweep.detect_rank(unmeasured) == 1 << 20 and sweep.grid_text(unmeasured) == "-"


def test_stale_rows_are_not_current():
    config = sweep.CONFIGS[0]
    table = {"cost": {config.name: {"key": "not-the-key"}},
             "accuracy": {config.name: {"key": "not-the-key"}}}
    (row, *_) = sweep.rows(table, sweep.FULL, [config])
    assert row["DSP48E1"] is None and row["bias_worst"] is None


def test_the_sweep_has_its_configurations():
    """At least 24, every one distinct and valid, every named top's among them (stats/lanes.py
    projects lanes for the sweep's configurations), and every numeric parameter swept."""
    names = [c.name for c in sweep.CONFIGS]
    assert len(names) >= 24 and len(set(names)) == len(names)
    assert all(config in sweep.CONFIGS for config in model.CONFIGS.values())
    for field, values in (("lut_bits", {8, 10, 12}), ("interp", {0, 1}),
                          ("nr_iters", {1, 2, 3}), ("mul_wide", {22, 25}),
                          ("cap_width", {18, 25})):
        assert {getattr(c, field) for c in sweep.CONFIGS} == values, field


def test_golden_sample_is_the_float64_caps_on_the_quantised_inputs():
    rng = np.random.default_rng(3)
    u0, u1 = (rng.integers(0, 1 << 32, 8, dtype=np.uint64) for _ in range(2))
    alpha, wi = np.full(8, int(fixed_point.q31(0.3))), np.tile(fixed_point.view_q31(40.0), (8, 1))
    expected = golden.vndf_caps(u0 / 2.0**32, u1 / 2.0**32, fixed_point.from_q31(alpha),
                                fixed_point.from_q31(wi))
    assert np.array_equal(scenes.golden_sample(u0, u1, alpha, wi), expected)


def test_store_keeps_the_rows_another_run_wrote(tmp_path):
    """A cost run and an accuracy run write the same file: each store reads it first."""
    path = tmp_path / "table.json"
    sweep.store(("cost", "a"), {"key": "1"}, path)
    sweep.store(("accuracy", "a"), {"key": "2"}, path)
    sweep.store(("golden_detect",), {"key": "3"}, path)
    assert sweep.load_table(path) == {"cost": {"a": {"key": "1"}},
                                      "accuracy": {"a": {"key": "2"}},
                                      "golden_detect": {"key": "3"}}
