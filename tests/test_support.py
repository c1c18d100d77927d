"""Impossible samples (stats/support.py): the measure exact on vectors whose dot product is
known, and each impossible sample of the datapath a rounding error of its own, not of the
mapping: above the horizon, and where the float64 golden at the same u is visible. (Where they
lie, u1 within 0.013 of 1 on the full grid, is the report's figure: no bound on it is derived.)"""

from __future__ import annotations

from dataclasses import asdict, replace

import numpy as np
import pytest

from sampler_uvm.dut import model
from sampler_uvm.flow import compiled_model
from sampler_uvm.stats import golden, stability, support, sweep

ONE = support.ONE
GATE_REQUESTS = 1 << 20  # per cell: the two configurations' nine cells in about 4 s
FULL_REQUESTS = 1 << 22  # per cell of the full grid: 24 configurations in about 18 minutes


def test_impossible_samples_are_exact_on_the_integers():
    wi = np.array([0, 1 << 30, 1 << 30], dtype=np.int64)  # (0, 1/2, 1/2): a norm below 1
    h = np.array([[ONE - 1, 0, 0],  # perpendicular: wi . h = 0 is still visible
                  [0, -1, 1],  # exactly 0 again
                  [0, -2, 1],  # one unit of 2^-62 behind the view
                  [0, 1 << 30, -1],  # visible, one unit below the horizon
                  [0, ONE - 1, 0]], dtype=np.int64)
    below, behind, dot = support.impossible_samples(h, wi)
    assert below.tolist() == [False, False, False, True, False]
    assert behind.tolist() == [False, False, True, False, False]
    assert dot.tolist() == [0, 0, -(1 << 30), (1 << 60) - (1 << 30), (ONE - 1) << 30]
    # a fault in the measure's input: every visible sample flipped is behind the view
    flipped = support.impossible_samples(-h[[4]], wi)[1]
    assert flipped.all()


def test_a_vector_that_could_leave_int64_is_refused():
    with pytest.raises(ValueError, match="norm sqrt\\(2\\) or more"):
        support.impossible_samples(np.array([[ONE - 1] * 3]), np.array([0, 0, ONE - 1]))


def test_the_float64_golden_emits_no_impossible_sample(sampler_seed):
    rng = np.random.default_rng(sampler_seed)
    n = 1 << 16
    for alpha in support.GATE_ALPHAS:
        for view_degrees in support.GATE_VIEWS_DEGREES:
            wi = stability.view(view_degrees)
            m = golden.vndf_caps(rng.random(n), rng.random(n), np.full(n, alpha),
                                 np.broadcast_to(wi, (n, 3)))
            behind = int((m @ wi < 0).sum())
            below = int((m[:, 2] < 0).sum())
            assert behind == below == 0, (
                f"float64 caps at alpha {alpha}, view {view_degrees} deg: {behind} behind the "
                f"view, {below} below the horizon of {n}; reproduce: python -m pytest "
                f"tests/test_support.py --sampler-seed {sampler_seed}")


def _violators(config: model.SamplerConfig, alpha: float, view_degrees: float, requests: int,
               seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(u0, u1, wi) of a cell's impossible samples, u as floats in [0, 1)."""
    sample_index, pixel_id, wi_q31, h_q31, _ = support.cell_samples(config, alpha, view_degrees,
                                                                    requests, seed)
    below, behind, _ = support.impossible_samples(h_q31, wi_q31)
    bad = below | behind
    u0, u1 = compiled_model.scrambled_sobol(sample_index[bad], pixel_id[bad])
    return u0 / 2.0**32, u1 / 2.0**32, wi_q31 / ONE


def _assert_the_datapaths_rounding(cells: list[support.Cell], configs: dict, requests: int,
                                   seed: int, repro: str) -> None:
    """Every impossible sample of these configurations lies above the horizon and where the
    float64 golden, at the same u, is visible: the datapath's rounding, not the mapping's."""
    for cell in cells:
        if not cell.impossible or cell.config not in configs:
            continue
        where = f"{cell.config} at alpha {cell.alpha}, view {cell.view_degrees} deg"
        assert cell.below_horizon == 0, (
            f"{where}: {cell.below_horizon} half-vectors below the horizon, expected none (the "
            f"cap's cancellation leaves them near the view's terminator); reproduce: {repro}")
        u0, u1, wi = _violators(configs[cell.config], cell.alpha, cell.view_degrees, requests,
                                seed)
        m = golden.vndf_caps(u0, u1, np.full(len(u0), cell.alpha),
                             np.broadcast_to(wi, (len(u0), 3)))
        assert (m @ wi >= 0).all(), (
            f"{where}: the float64 golden is behind the view too at u = "
            f"{list(zip(u0, u1, strict=True))}: the measure, not the datapath; reproduce: {repro}")


def test_the_datapaths_impossible_samples_are_its_rounding(sampler_seed, record):
    cells = support.support_table(model.CONFIGS, support.GATE_ALPHAS, support.GATE_VIEWS_DEGREES,
                                  GATE_REQUESTS, sampler_seed)
    record("support_gate", requests=GATE_REQUESTS, cells=[asdict(c) for c in cells],
           summary=support.summary(cells))
    _assert_the_datapaths_rounding(
        cells, model.CONFIGS, GATE_REQUESTS, sampler_seed,
        f"python -m pytest tests/test_support.py --sampler-seed {sampler_seed}")


@pytest.mark.slow
def test_every_sweep_configuration_on_the_full_grid(sampler_seed, record):
    """nox -s stability: the sweep's configurations over the full grid, for the report, each
    impossible sample checked against the golden."""
    configs = {c.name: c for c in sweep.CONFIGS}
    cells = support.support_table(configs, support.FULL_ALPHAS, support.FULL_VIEWS_DEGREES,
                                  FULL_REQUESTS, sampler_seed, progress=True)
    lines = support.summary(cells)
    print("\n".join(lines))
    record("support_full", requests=FULL_REQUESTS, cells=[asdict(c) for c in cells],
           summary=lines)
    _assert_the_datapaths_rounding(
        cells, configs, FULL_REQUESTS, sampler_seed,
        f"python -m pytest tests/test_support.py -m slow --sampler-seed {sampler_seed}")


def test_the_visible_guard_leaves_no_impossible_sample(sampler_seed):
    """With VISIBLE_GUARD the paper configuration emits none on the gate's grid, where without
    it the same requests give some (the check can fire: the count is not zero by accident)."""
    guarded = {"paper": model.PAPER_CONFIG,
               "paper_guard": replace(model.PAPER_CONFIG, visible_guard=True)}
    cells = support.support_table(guarded, support.GATE_ALPHAS, support.GATE_VIEWS_DEGREES,
                                  GATE_REQUESTS, sampler_seed)
    found = {name: sum(c.impossible for c in cells if c.config == name) for name in guarded}
    repro = f"python -m pytest tests/test_support.py --sampler-seed {sampler_seed}"
    assert found["paper_guard"] == 0, (
        f"the guarded paper configuration emitted {found['paper_guard']} impossible samples on "
        f"the grid at {GATE_REQUESTS} a cell, expected 0; reproduce: {repro}")
    assert found["paper"] > 0, (
        f"the unguarded paper configuration emitted none at {GATE_REQUESTS} a cell (session 29 "
        f"measured 2 at seed 1): the grid no longer reaches the cancellation; reproduce: {repro}")
