"""Hypothesis-driven corner searches: inputs chosen by search, not by uniform sampling.

- The ggx_vndf model's angle to float64 caps against its derived per-sample bound, with
  hypothesis.target steering towards the largest error / bound (where a bound would break first).
- The RTL (batch runner) against the model on requests from the whole input space, Q1.31 extremes
  included (hypothesis tries 0, -1, the limits and their neighbours first).
Each search runs from --sampler-seed (hypothesis.seed), so a failure reproduces with it; the
example database is off, so nothing carries over between runs: what a search finds (its worst
case, a failure after shrinking) goes to the corner corpus (sequences/corpus.py), which every
regression run replays and the batch runner replays here.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, seed, settings, target
from hypothesis import strategies as st

from sampler_uvm.dut import fixed_point, model
from sampler_uvm.flow import batch
from sampler_uvm.sequences import corpus, library
from sampler_uvm.stats import accuracy

U32 = st.integers(0, (1 << 32) - 1)
Q31 = st.integers(-(1 << 31), (1 << 31) - 1)
ANGLES = {"theta": st.floats(0.0, np.pi / 2), "phi": st.floats(0.0, 2 * np.pi),
          "length": st.floats(0.5, 1.0)}


def _view_q31(theta: float, phi: float, length: float) -> np.ndarray:
    return fixed_point.q31([length * np.sin(theta) * np.cos(phi),
                         length * np.sin(theta) * np.sin(phi), length * np.cos(theta)])


# requests for the RTL: half from the whole Q1.31 space (mostly error cases: alpha <= 0 is half
# of it), half valid by construction
ALPHAS = st.one_of(Q31, st.integers(1, (1 << 31) - 1))
VIEWS = st.one_of(st.tuples(Q31, Q31, Q31),
                  st.builds(lambda **angles: tuple(_view_q31(**angles).tolist()), **ANGLES))


def _bound_search(config: model.SamplerConfig, search_seed: int, bound_scale: float = 1.0,
                  examples: int = 1500) -> dict:
    """Search for a request whose angle error exceeds bound_scale x its derived bound; returns
    the worst error / bound seen and where, and at the first violation (after hypothesis has
    shrunk it) raises AssertionError with the violating request in "failing"."""
    worst: dict = {"ratio": 0.0, "at": None, "failing": None}

    @seed(search_seed)
    @settings(max_examples=examples, deadline=None, database=None)
    @given(u0=U32, u1=U32, alpha_q31=st.integers(1, (1 << 31) - 1), **ANGLES)
    def search(u0, u1, alpha_q31, theta, phi, length):
        wi = _view_q31(theta, phi, length)[None, :]
        u0_a, u1_a = np.array([u0], dtype=np.uint64), np.array([u1], dtype=np.uint64)
        alpha = np.array([alpha_q31], dtype=np.int64)
        if model.ggx_vndf_error(alpha, wi, config)[0]:
            return  # flagged requests answer (0, 0, 1); test_rtl checks that
        m = model.ggx_vndf(u0_a, u1_a, alpha, wi, config)
        error = accuracy.ggx_angle_error(u0_a, u1_a, alpha, wi, m)[0]
        bound = bound_scale * accuracy.ggx_angle_bound(u0_a, u1_a, alpha, wi, config)[0]
        ratio = error / bound
        target(ratio, label="angle error / bound")
        request = {"u0_u32": u0, "u1_u32": u1, "alpha_q31": alpha_q31,
                   "wi_q31": wi[0].tolist()}
        if ratio > worst["ratio"]:
            worst.update(ratio=ratio, at=request)
        if error > bound:
            worst["failing"] = request  # the last one is hypothesis' shrunk example
        assert error <= bound, (f"u0={u0} u1={u1} alpha={alpha_q31} wi={wi[0].tolist()}: "
                                f"angle {error:.3e} > bound {bound:.3e}; seed {search_seed}")

    try:
        search()
    except AssertionError as violation:
        violation.failing = worst["failing"]  # type: ignore[attr-defined]
        raise
    return worst


@pytest.mark.parametrize("config_name", list(model.CONFIGS))
def test_ggx_bound_holds_where_search_pushes_hardest(config_name, sampler_seed, figures,
                                                     request):
    config = model.CONFIGS[config_name]
    found_by = f"{request.node.nodeid} --sampler-seed {sampler_seed}"
    try:
        worst = _bound_search(config, sampler_seed)
    except AssertionError as violation:
        corpus.add("ggx", [violation.failing], found_by,  # type: ignore[attr-defined]
                   f"{config.name}: angle error over its derived bound (shrunk)")
        raise
    added = corpus.add("ggx", [worst["at"]], found_by,
                       f"{config.name}: largest angle error / bound found, {worst['ratio']:.3f}")
    figures.append(f"corner search ggx_vndf {config.name}: worst error/bound {worst['ratio']:.3f} "
                   f"at (u0, u1, alpha, wi) = {worst['at']} ({added} new in the corpus)")


def test_search_breaks_a_bound_too_tight(sampler_seed):
    """The same search against 0.6 x the paper configuration's bound (its errors reach 0.71 of
    it) must find a violation: the search reaches the corners that matter."""
    with pytest.raises(AssertionError, match="> bound"):
        _bound_search(model.PAPER_CONFIG, sampler_seed, bound_scale=0.6)


@pytest.mark.rtl
def test_rtl_equals_model_on_searched_requests(sampler_seed, figures, request):
    searched = []
    failing: list[dict] = []

    @seed(sampler_seed)
    @settings(max_examples=300, deadline=None, database=None)
    @given(sample_index=U32, pixel_id=U32, alpha_q31=ALPHAS, wi=VIEWS)
    def search(sample_index, pixel_id, alpha_q31, wi):
        request = (np.array([sample_index], dtype=np.uint64), np.array([pixel_id], np.uint64),
                   np.array([alpha_q31], dtype=np.int64), np.array([wi], dtype=np.int64))
        h, error = batch.run_batch(*request, workers=1)
        expected_h, expected_error = model.sample(*request)
        searched.append(bool(expected_error[0]))
        if not (np.array_equal(h, expected_h) and error[0] == expected_error[0]):
            failing[:] = [{"sample_index": sample_index, "pixel_id": pixel_id,
                           "alpha_q31": alpha_q31, "wi_q31": list(wi)}]
        assert np.array_equal(h, expected_h) and error[0] == expected_error[0], (
            f"request (sample_index {sample_index}, pixel_id {pixel_id}, alpha {alpha_q31}, wi "
            f"{list(wi)}): RTL {h[0].tolist()} error {error[0]}, model {expected_h[0].tolist()} "
            f"error {expected_error[0]}; seed {sampler_seed}")

    try:
        search()
    except AssertionError:
        corpus.add("top", failing, f"{request.node.nodeid} --sampler-seed {sampler_seed}",
                   "RTL and model disagree (shrunk)")
        raise
    figures.append(f"corner search RTL = model: {len(searched)} searched requests, "
                   f"{sum(searched)} of them error cases")


@pytest.mark.rtl
def test_batch_runner_replays_the_corpus(sampler_seed):
    """Every corner the searches found, through the Verilated top, against the model."""
    arrays = library.corpus_requests(level_u_given=False)
    request = (arrays["sample_index"], arrays["pixel_id"], arrays["alpha"], arrays["wi"])
    assert len(request[0]), f"the corpus {corpus.CORPUS_FILE} is empty"
    h, error = batch.run_batch(*request)
    expected_h, expected_error = model.sample(*request)
    wrong = np.flatnonzero((h != expected_h).any(axis=1) | (error != expected_error))
    first = wrong[0] if len(wrong) else 0
    assert not len(wrong), (
        f"{len(wrong)} of {len(h)} corpus requests differ from the model, the first (sample_index "
        f"{request[0][first]}, pixel_id {request[1][first]}, alpha {request[2][first]}, wi "
        f"{request[3][first].tolist()}): RTL {h[first].tolist()} error {error[first]}, model "
        f"{expected_h[first].tolist()} error {expected_error[first]}; reproduce: python -m "
        f"pytest tests/test_corner_search.py -k replays_the_corpus")
