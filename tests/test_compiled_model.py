"""The compiled model (flow/compiled_model.cpp) equals the numpy reference (dut/model.py) bit for
bit: on the golden vectors, the corner corpus, and 10^6 random requests (with the stimulus'
corners and error requests) per configuration of the sweep, through both entry points."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from sampler_uvm.dut import model
from sampler_uvm.flow import compiled_model
from sampler_uvm.sequences import corpus, stimulus
from sampler_uvm.stats import sweep
from tests import golden_vectors

RANDOM_REQUESTS = 10**6
CONFIGS = {config.name: config for config in
           [*model.CONFIGS.values(), model.NARROW_WIDTHS_CONFIG, *sweep.CONFIGS,
            replace(model.PAPER_CONFIG, visible_guard=True)]}


def _assert_same(expected: tuple[np.ndarray, np.ndarray], got: tuple[np.ndarray, np.ndarray],
                 requests: dict[str, np.ndarray], what: str, reproduce: str) -> None:
    (h, error), (h_compiled, error_compiled) = expected, got
    differ = np.flatnonzero((h != h_compiled).any(axis=1) | (error != error_compiled))
    if len(differ):
        first = differ[0]
        request = {name: values[first].tolist() for name, values in requests.items()}
        raise AssertionError(
            f"{what}: the compiled model differs from dut/model.py on {len(differ)} of "
            f"{len(h)} requests; first {request}: expected h {h[first].tolist()} error "
            f"{bool(error[first])}, compiled h {h_compiled[first].tolist()} error "
            f"{bool(error_compiled[first])}\nreproduce: {reproduce}")


def _ggx_both(requests: dict[str, np.ndarray], config: model.SamplerConfig):
    arguments = (requests["u0"], requests["u1"], requests["alpha"], requests["wi"])
    return ((model.ggx_vndf(*arguments, config), model.ggx_vndf_error(*arguments[2:], config)),
            compiled_model.ggx_vndf_with_error(*arguments, config))


def _sample_both(requests: dict[str, np.ndarray], config: model.SamplerConfig):
    arguments = (requests["sample_index"], requests["pixel_id"], requests["alpha"],
                 requests["wi"])
    return model.sample(*arguments, config), compiled_model.sample(*arguments, config)


@pytest.mark.parametrize("config", CONFIGS.values(), ids=CONFIGS.keys())
def test_random_requests_are_bit_exact(config, sampler_seed, request):
    reproduce = f"python -m pytest '{request.node.nodeid}' --sampler-seed {sampler_seed}"
    rng = np.random.default_rng(sampler_seed)
    ggx = stimulus.ggx_requests(rng, RANDOM_REQUESTS)
    _assert_same(*_ggx_both(ggx, config), ggx, f"ggx_vndf {config.name}", reproduce)
    top = stimulus.sampler_requests(rng, RANDOM_REQUESTS)
    _assert_same(*_sample_both(top, config), top, f"sample {config.name}", reproduce)


@pytest.mark.parametrize("config", [model.PAPER_CONFIG, model.HIGH_PRECISION_CONFIG],
                         ids=lambda config: config.name)
def test_the_corner_corpus_is_bit_exact(config, request):
    """Every entry of the corpus, of both kinds (the top kind is empty while no search of the
    RTL against the model has found a failure)."""
    entries = corpus.load()
    assert entries["ggx"], f"{corpus.CORPUS_FILE} has no ggx entries"
    reproduce = f"python -m pytest '{request.node.nodeid}'"
    compare = {"ggx": _ggx_both, "top": _sample_both}
    names = {"ggx": ("u0", "u1", "alpha", "wi"), "top": ("sample_index", "pixel_id", "alpha", "wi")}
    for kind, fields in corpus.FIELDS.items():
        if not entries[kind]:
            continue
        requests = {name: np.array([e[field] for e in entries[kind]])
                    for name, field in zip(names[kind], fields, strict=True)}
        _assert_same(*compare[kind](requests, config), requests, f"corpus {kind} {config.name}",
                     reproduce)


def test_the_golden_vectors_are_bit_exact():
    vectors = golden_vectors.load()
    rows = vectors["vndf_spherical_caps"]
    ggx = {"u0": np.array([r["u0_u32"] for r in rows]), "u1": np.array([r["u1_u32"] for r in rows]),
           "alpha": np.array([r["alpha_q31"] for r in rows]),
           "wi": np.array([r["wi_q31"] for r in rows])}
    reproduce = "python -m pytest tests/test_compiled_model.py -k golden"
    for config in model.CONFIGS.values():
        _assert_same(*_ggx_both(ggx, config), ggx, f"golden vndf {config.name}", reproduce)
    index = np.array([r["index"] for r in vectors["sobol_natural"]], dtype=np.uint32)
    pixel = np.arange(len(index), dtype=np.uint32)
    for expected, got in zip(model.scrambled_sobol(index, pixel),
                             compiled_model.scrambled_sobol(index, pixel), strict=True):
        np.testing.assert_array_equal(got, expected)


@pytest.mark.parametrize(("field", "value"), [("sample_index", -1), ("pixel_id", 1 << 32),
                                              ("alpha_q31", 1 << 31), ("wi_q31", -(1 << 31) - 1)])
def test_a_word_outside_its_port_is_refused(field, value):
    requests = {"sample_index": np.zeros(2, dtype=np.int64),
                "pixel_id": np.zeros(2, dtype=np.int64),
                "alpha_q31": np.full(2, 1 << 30, dtype=np.int64),
                "wi_q31": np.tile(np.array([0, 0, model.Q31_ONE], dtype=np.int64), (2, 1))}
    requests[field] = requests[field].copy()
    requests[field].flat[1] = value
    with pytest.raises(ValueError, match=f"{field}: values must lie in"):
        compiled_model.sample(*requests.values())


def test_a_wrong_shape_is_refused():
    with pytest.raises(ValueError, match=r"wi_q31: expected shape \(3, 3\)"):
        compiled_model.ggx_vndf(np.zeros(3, dtype=np.uint32), np.zeros(3, dtype=np.uint32),
                                np.ones(3, dtype=np.int32), np.zeros((3, 2), dtype=np.int32))
