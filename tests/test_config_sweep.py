"""Samples per pixel each hardware configuration supports (stats/config_sweep.py): the
nearest-entry sin/cos table is invisible up to N = 2^LUT_BITS and seen by N = 2^(LUT_BITS + 2),
as derived there; interpolation holds well beyond."""

from __future__ import annotations

import numpy as np
import pytest

from sampler_uvm.dut.model import SamplerConfig
from sampler_uvm.stats import chi2_vndf, config_sweep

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
    p_values = {point.n: point.result.p_value for point in points}
    assert config_sweep.largest_accepted(p_values, REJECT) == 1 << 8


SWEEP_SIZES = [1 << k for k in range(6, 17, 2)]
SWEEP_CONFIGS = [SamplerConfig(lut_bits, interp, 3) for lut_bits in (8, 10, 12)
                 for interp in (0, 1)]


def test_sweep_table(sampler_seed, figures, record):
    """The whole table the report shows (LUT_BITS 8/10/12, nearest and interpolated, N = 2^6 ..
    2^16): every nearest-entry table is accepted up to N = 2^LUT_BITS and rejected from
    2^(LUT_BITS + 2) on, as derived; the interpolated tables are measured. Acceptance is judged
    at a Sidak level over the whole table, so that a correct table fails 1 run in 100."""
    rng = np.random.default_rng(sampler_seed)
    accept = chi2_vndf.sidak(0.01, len(SWEEP_SIZES) * len(SWEEP_CONFIGS))
    rows, wrong, largest = [], [], {}
    for config in SWEEP_CONFIGS:
        points = config_sweep.sweep(config, 0.5, 45.0, SWEEP_SIZES, PIXELS, rng)
        for point in points:
            rows.append({"config": config.name, "lut_bits": config.lut_bits,
                         "interp": config.interp, "N": point.n,
                         "T2_excess": point.result.excess, "p_value": point.result.p_value})
            if config.interp == 0 and point.n <= 1 << config.lut_bits and \
                    point.result.rejects(accept):
                wrong.append(f"{config.name} rejected at N = {point.n} (p "
                             f"{point.result.p_value:.1e})")
            if config.interp == 0 and point.n >= 1 << (config.lut_bits + 2) and \
                    not point.result.rejects(REJECT):
                wrong.append(f"{config.name} accepted at N = {point.n} (p "
                             f"{point.result.p_value:.1e})")
        largest[config.name] = config_sweep.largest_accepted(
            {point.n: point.result.p_value for point in points}, REJECT)
        figures.append(f"config sweep {config.name}: largest N accepted "
                       f"{largest[config.name] or 'none'}, "
                       f"T^2 excess at N = {SWEEP_SIZES[-1]}: {points[-1].result.excess:+.1%}")
    record("config_sweep", alpha=0.5, view_deg=45.0, pixels=PIXELS, sizes=SWEEP_SIZES,
           reject_level=REJECT, rows=rows, largest_accepted=largest)
    assert not wrong, "; ".join(wrong) + f"; seed {sampler_seed}"
