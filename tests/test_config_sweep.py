"""Samples per pixel each hardware configuration supports (stats/config_sweep.py): the
nearest-entry sin/cos table is invisible up to N = 2^LUT_BITS and seen by N = 2^(LUT_BITS + 2),
as derived there; interpolation holds well beyond."""

from __future__ import annotations

import numpy as np
import pytest

from sampler_uvm.dut.model import SamplerConfig
from sampler_uvm.stats import config_sweep

PIXELS = 32
ACCEPT, REJECT = 0.001, 0.01  # accept strictly (a false rejection is 1 in 1000), reject clearly


@pytest.mark.parametrize("lut_bits", [8, 10])
def test_nearest_entry_table_is_seen_past_its_bins(lut_bits, sampler_seed, figures):
    rng = np.random.default_rng(sampler_seed)
    below, beyond = config_sweep.sweep(SamplerConfig(lut_bits, 0, 3), 0.5, 45.0,
                                       [1 << lut_bits, 1 << (lut_bits + 2)], PIXELS, rng)
    figures.append(f"config sweep lut{lut_bits} nearest: T^2 excess {below.result.excess:+.1%} "
                   f"at N = 2^{lut_bits} (p {below.result.p_value:.2f}), "
                   f"{beyond.result.excess:+.1%} at 2^{lut_bits + 2} "
                   f"(p {beyond.result.p_value:.0e})")
    assert not below.result.rejects(ACCEPT), (below.n, below.result, f"seed {sampler_seed}")
    assert beyond.result.rejects(REJECT), (beyond.n, beyond.result, f"seed {sampler_seed}")
    assert beyond.result.excess > 0.1


def test_interpolated_table_holds_where_nearest_fails(sampler_seed, figures):
    """LUT_BITS 8 with interpolation at N = 2^10, where the 8-bit nearest table is seen (+55%).
    Its u0 error, under 1.2e-5, starts to show from about 2^11 (+0.3% there, p down to 0.01)."""
    rng = np.random.default_rng(sampler_seed)
    (point,) = config_sweep.sweep(SamplerConfig(8, 1, 3), 0.5, 45.0, [1 << 10], PIXELS, rng)
    figures.append(f"config sweep lut8 interpolated: T^2 excess {point.result.excess:+.1%} at "
                   f"N = 2^10 (p {point.result.p_value:.2f})")
    assert not point.result.rejects(ACCEPT), (point.result, f"seed {sampler_seed}")


def test_largest_accepted_stops_at_the_first_rejection(sampler_seed):
    rng = np.random.default_rng(sampler_seed)
    points = config_sweep.sweep(SamplerConfig(8, 0, 3), 0.5, 45.0, [1 << 6, 1 << 8, 1 << 12],
                                PIXELS, rng)
    assert config_sweep.largest_accepted(points, REJECT) == 1 << 8
