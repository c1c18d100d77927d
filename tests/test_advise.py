"""The precision advisor (stats/advise.py) on a tiny synthetic sweep and one scene at small N:
it judges the costed configurations cheapest first, advises the first that passes, shows the
next cheaper failing, and says when the cheapest passes."""

from __future__ import annotations

import dataclasses

from sampler_uvm.dut.model import HIGH_PRECISION_CONFIG, PAPER_CONFIG, SamplerConfig
from sampler_uvm.stats import advise, scenes

NARROW = SamplerConfig(8, 0, 1)
CONFIGS = {c.name: c for c in (NARROW, PAPER_CONFIG, HIGH_PRECISION_CONFIG)}


def _rows(n_star_paper: int | None = None, narrow_impossible: int = 0) -> list[dict]:
    def row(config, dsp, lut, n_star=None, impossible=0):
        return {"config": config.name, "DSP48E1": dsp, "LUT": lut, "bias_worst": 1e-6,
                "n_star": n_star, "largest_spp": 1024, "impossible": impossible,
                "impossible_cells": min(impossible, 1), "visible_proven": False}
    return [row(HIGH_PRECISION_CONFIG, 90, 11000), row(NARROW, 40, 9000,
                                                      impossible=narrow_impossible),
            row(PAPER_CONFIG, 76, 10000, n_star_paper),
            {"config": "not synthesised", "DSP48E1": None, "LUT": None, "bias_worst": None,
             "n_star": None, "largest_spp": None, "impossible": None,
             "impossible_cells": None, "visible_proven": False}]


def _car_paint(spp: int) -> scenes.Scene:
    return dataclasses.replace(scenes.load(scenes.SCENES_DIR / "car_paint.toml"), spp=spp)


def test_advises_the_first_that_passes_and_shows_the_cheaper_failing(sampler_seed):
    advice = advise.advise(_car_paint(1024), _rows(), CONFIGS, sampler_seed, pixels=160)
    text = advise.report(advice, sampler_seed)
    assert [j.row["config"] for j in advice.judged] == [NARROW.name, PAPER_CONFIG.name], text
    assert advice.advised.row["config"] == PAPER_CONFIG.name, text
    assert not advice.next_cheaper.passes, text
    assert advice.next_cheaper_on_front.row["config"] == NARROW.name, text
    assert "the next cheaper, lut8_interp0_nr1, fails" in text
    assert "not synthesised" in text and f"seed {sampler_seed}" in text


def test_chi_square_detectability_at_the_scene_spp_fails_a_configuration(sampler_seed):
    """The paper configuration's image error is in budget, but a (synthetic) N* of 512 lies
    below the scene's 1024 spp: it is passed over for the next in cost order."""
    advice = advise.advise(_car_paint(1024), _rows(n_star_paper=512), CONFIGS, sampler_seed,
                           pixels=160)
    paper = advice.judged[1]
    assert paper.verdict.passes and not paper.detect_ok and not paper.passes
    assert advice.advised.row["config"] == HIGH_PRECISION_CONFIG.name


def test_says_when_the_cheapest_passes(sampler_seed):
    advice = advise.advise(_car_paint(4), _rows(), CONFIGS, sampler_seed, pixels=160)
    assert advice.advised.row["config"] == NARROW.name and advice.next_cheaper is None
    assert "every configuration passes this scene" in advise.report(advice, sampler_seed)


def test_a_configuration_with_impossible_samples_is_not_a_candidate(sampler_seed):
    """The narrow configuration passes a 4 spp scene (above), but once it emits impossible
    samples it is not judged at all: the paper configuration is advised, and the report says
    why the cheaper one was left out."""
    advice = advise.advise(_car_paint(4), _rows(narrow_impossible=2), CONFIGS, sampler_seed,
                           pixels=160)
    text = advise.report(advice, sampler_seed)
    assert [j.row["config"] for j in advice.judged] == [PAPER_CONFIG.name], text
    assert advice.unsupported == [NARROW.name], text
    assert f"impossible samples on the support grid, or its row stale: nox -s sweep): " \
           f"{NARROW.name}" in text
    assert "every cheaper configuration emits impossible samples" in text
