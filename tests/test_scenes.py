"""Scenes (stats/scenes.py): every shipped file loads and draws the requests it declares, the
estimator's measured error falls faster than sigma / sqrt(spp), the reference is good enough to
measure it, and the scene test passes the golden and fails an injected datapath fault."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from sampler_uvm.dut import fixed_point
from sampler_uvm.dut.model import PAPER_CONFIG
from sampler_uvm.stats import scenes

SHIPPED = {path.stem: path for path in scenes.shipped()}


def test_four_scenes_ship_and_load():
    assert {"real_time", "film", "car_paint", "cornell_box"} <= set(SHIPPED)
    for path in SHIPPED.values():
        scene = scenes.load(path)
        assert scene.spp >= 1 and 0 < scene.error_budget < 1 and scene.test_pixels >= 100


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_requests_follow_the_scene(name, sampler_seed):
    scene = scenes.load(SHIPPED[name])
    alpha, view = scenes.draw_requests(scene, 4096, np.random.default_rng(sampler_seed))
    if scene.requests.get("kind") == "histogram":
        surfaces = scene.requests["histogram"]["surfaces"]
        assert set(np.unique(alpha)) <= {s["alpha"] for s in surfaces}
        assert len(np.unique(alpha)) == len(surfaces)
        assert view.min() >= 0 and view.max() <= 90
    else:
        roughness, views = scene.requests["roughness"], scene.requests["view"]
        assert roughness["low"] <= alpha.min() and alpha.max() <= roughness["high"]
        assert views["low_deg"] <= view.min() and view.max() <= views["high_deg"]


def test_the_recorded_histogram_is_the_renderers():
    """The Cornell box's requests come from Mitsuba's camera rays: most of the 256 x 256 hit a
    wall or a box, every surface is seen, and none from behind."""
    histogram = scenes.load(SHIPPED["cornell_box"]).requests["histogram"]
    hits = sum(sum(s["counts"]) for s in histogram["surfaces"])
    assert histogram["rays"] == 256 * 256 and hits > 0.8 * histogram["rays"]
    assert all(sum(s["counts"]) > 0 for s in histogram["surfaces"])
    assert histogram["back_facing"] == 0


def test_owen_error_falls_below_sigma_over_root_spp_and_the_reference_suffices(sampler_seed,
                                                                               figures):
    """At 256 spp the measured RMSE of the golden is several times below sigma / sqrt(spp)
    (sigma the integrand's spread over a pixel's samples), which is why the budget is taken from
    the measured error; and the reference at 32 x spp differs from one at 128 x spp by a small
    fraction of that error."""
    scene = dataclasses.replace(scenes.load(SHIPPED["cornell_box"]), spp=256)
    prepared = scenes.prepare(scene, sampler_seed, pixels=64)
    rng = np.random.default_rng(sampler_seed)
    sigma = []
    for alpha_q31, wi_q31 in zip(prepared.alpha_q31[:16], prepared.wi_q31[:16], strict=True):
        u0, u1 = rng.random(4096), rng.random(4096)
        wi = np.tile(fixed_point.from_q31(wi_q31), (4096, 1))
        alpha = fixed_point.from_q31(alpha_q31)
        m = scenes.golden.vndf_caps(u0, u1, alpha, wi)
        sigma.append(np.std(scene.integrand(wi, m, np.full(4096, alpha))))
    iid_error = float(np.sqrt(np.mean(np.square(sigma)))) / np.sqrt(scene.spp)
    finer = scenes._pixel_means(scene, prepared.alpha_q31, prepared.wi_q31, prepared.pixel_id,
                                128 * scene.spp, scenes.golden_sample)
    reference_error = float(np.sqrt(np.mean((prepared.reference - finer) ** 2)))
    figures.append(f"scene cornell_box at 256 spp: estimator RMSE {prepared.estimator_rmse:.3g}"
                   f" = sigma / sqrt(spp) / {iid_error / prepared.estimator_rmse:.1f}; the "
                   f"reference's own error {reference_error / prepared.estimator_rmse:.1%} of it")
    assert prepared.estimator_rmse < iid_error / 2, (prepared.estimator_rmse, iid_error)
    assert reference_error < 0.1 * prepared.estimator_rmse


def _biased(u0, u1, alpha_q31, wi_q31):
    """A datapath fault: the cap height read one part in 10^3 high."""
    u1_shifted = np.minimum(u1.astype(np.float64) * 1.001, 2.0**32 - 1).astype(np.uint64)
    return scenes.golden_sample(u0, u1_shifted, alpha_q31, wi_q31)


def test_scene_test_passes_the_golden_and_fails_a_fault(sampler_seed, monkeypatch):
    scene = dataclasses.replace(scenes.load(SHIPPED["film"]), spp=1024)
    prepared = scenes.prepare(scene, sampler_seed, pixels=128)
    monkeypatch.setattr(scenes, "config_sample", lambda config: scenes.golden_sample)
    exact = scenes.judge(prepared, PAPER_CONFIG)
    assert exact.datapath_rmse == 0 and exact.passes
    monkeypatch.setattr(scenes, "config_sample", lambda config: _biased)
    faulty = scenes.judge(prepared, PAPER_CONFIG)
    assert not faulty.passes, faulty.describe() + f"; seed {sampler_seed}"
