"""The batch runner (Verilated top behind one numpy function) against the bit-exact model."""

from __future__ import annotations

import os

import numpy as np
import pytest

from sampler_uvm.dut import model
from sampler_uvm.flow import batch
from sampler_uvm.sequences import stimulus


def _assert_model_answers(req, h, error, config, reproduce, lanes=1):
    """Every response equal to the bit-exact model's answer to its request."""
    expected_h, expected_error = model.sample(req["sample_index"], req["pixel_id"],
                                              req["alpha"], req["wi"], config)
    assert h.shape == expected_h.shape, f"{len(h)} responses to {len(expected_h)} requests"
    bad = np.nonzero(np.any(h != expected_h, axis=1) | (error != expected_error))[0]
    assert len(bad) == 0, (
        f"{len(bad)} of {len(h)} responses differ, first {bad[0]} (lane {bad[0] % lanes}): "
        f"expected {expected_h[bad[0]].tolist()} error {expected_error[bad[0]]}, got "
        f"{h[bad[0]].tolist()} error {error[bad[0]]}; reproduce: python -m pytest "
        f"tests/test_batch.py {reproduce}")


@pytest.mark.rtl
@pytest.mark.parametrize("config_name", list(model.CONFIGS))
@pytest.mark.parametrize("stall_probability", [0.0, 0.3])
def test_batch_runner_matches_model(config_name, stall_probability, sampler_seed):
    config = model.CONFIGS[config_name]
    req = stimulus.sampler_requests(np.random.default_rng(sampler_seed), 100_000)
    h, error, cycles = batch.stream_batch(req["sample_index"], req["pixel_id"], req["alpha"],
                                          req["wi"], config, stall_probability=stall_probability,
                                          seed=sampler_seed)
    _assert_model_answers(req, h, error, config, f"--sampler-seed {sampler_seed}")
    if stall_probability == 0.0:  # gap-free: one response per clock after the pipeline fills
        # the fill: one request alone takes the pipeline's latency and the harness's handshake
        _, _, fill = batch.stream_batch(req["sample_index"][:1], req["pixel_id"][:1],
                                        req["alpha"][:1], req["wi"][:1], config,
                                        stall_probability=0.0, seed=sampler_seed)
        share = -(-len(h) // (os.cpu_count() or 1))  # the longest share, one per core
        assert cycles <= fill + share - 1, (
            f"{cycles} cycles for the longest share of {share} gap-free requests: the pipeline "
            f"lost throughput (expected at most {fill + share - 1}: {fill} for the first, one "
            f"per clock after it); reproduce: python -m pytest tests/test_batch.py "
            f"--sampler-seed {sampler_seed}")


@pytest.mark.rtl
@pytest.mark.parametrize("stall_probability", [0.0, 0.3])
def test_two_lane_batch_matches_model(stall_probability, sampler_seed):
    """The lanes top (two requests a beat, one handshake), an odd count so the last beat is
    padded: every lane's responses equal the model's, in request order; gap-free, a beat (two
    samples) per clock after the pipeline fills."""
    config = model.HIGH_PRECISION_CONFIG
    req = stimulus.sampler_requests(np.random.default_rng(sampler_seed), 20_001)
    h, error, cycles = batch.stream_batch(req["sample_index"], req["pixel_id"], req["alpha"],
                                          req["wi"], config, stall_probability=stall_probability,
                                          seed=sampler_seed, lanes=2)
    reproduce = f"-k two_lane --sampler-seed {sampler_seed}"
    _assert_model_answers(req, h, error, config, reproduce, lanes=2)
    if stall_probability == 0.0:
        _, _, fill = batch.stream_batch(req["sample_index"][:2], req["pixel_id"][:2],
                                        req["alpha"][:2], req["wi"][:2], config, lanes=2)
        beats = -(-len(h) // 2)
        share = -(-beats // (os.cpu_count() or 1))  # the longest share's beats, one per core
        assert cycles <= fill + share - 1, (
            f"{cycles} cycles for the longest share of {share} gap-free beats: the lanes top "
            f"lost throughput (expected at most {fill + share - 1}); reproduce: python -m pytest "
            f"tests/test_batch.py {reproduce}")


@pytest.mark.rtl
@pytest.mark.parametrize("start, count", [(0, 1 << 16), ((1 << 32) - 5, 10), (12345, 1)])
def test_sobol_batch_matches_model(start, count):
    """axis_sobol through its batch harness: Gray-order points, across the index wrap too."""
    points = batch.run_sobol(start, count)
    index = (start + np.arange(count, dtype=np.uint64)) % (1 << 32)
    expected = model.sobol_gray(index)
    bad = np.nonzero(np.any(points != expected, axis=1))[0]
    assert len(bad) == 0, (f"{len(bad)} of {count} points differ, first index {index[bad[0]]}: "
                           f"expected {expected[bad[0]].tolist()}, got {points[bad[0]].tolist()}; "
                           f"reproduce: python -m pytest tests/test_batch.py -k sobol")


def test_sobol_batch_rejects_empty_command():
    with pytest.raises(ValueError, match="1 to 2"):
        batch.run_sobol(0, 0)


def test_the_ceiling_clocks_every_worker_model_the_cycles_asked():
    """The bench's ceiling runs the batch library's bare loop once per worker, on the same
    build as run_batch; what it returns is the cycles the bench divides by its time."""
    assert batch.run_ceiling(1000, workers=2) == 2000
