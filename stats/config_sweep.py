"""How many samples per pixel each hardware configuration supports, by the pulled-back
discrepancy test (sample_discrepancy.py) at growing N.

Every stage after the point moves it a little; the nearest-entry sin/cos table moves u0 to the
centre of its 1 / 2^LUT_BITS bin. While N <= 2^LUT_BITS each bin lies inside one elementary
interval of width 1/N, so the snapped points are still a (0,m,2)-net and the test cannot see the
table; from N = 2^(LUT_BITS + 1) on, boxes narrower than a bin are filled wrongly and T^2 grows
as (N / 2^LUT_BITS)^2. An interpolated table moves u0 by at most (2 pi / 2^LUT_BITS)^2 / (16 pi),
which stays invisible to much larger N. The sweep measures, per configuration, T^2's excess over
the reference at each N and the largest N the test accepts.

The samples come from the bit-exact model (dut/model.py): it equals the RTL bit for bit in both
configurations the RTL tests run, and is the RTL's arithmetic for every other parameter set.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial

import numpy as np

from sampler_uvm.dut import model
from sampler_uvm.dut.model import SamplerConfig
from sampler_uvm.stats import sample_discrepancy


@dataclass
class SweepPoint:
    config: SamplerConfig
    n: int
    result: sample_discrepancy.SampleDiscrepancyResult


def sweep(config: SamplerConfig, alpha: float, theta_degrees: float, sizes: list[int],
          pixels: int, rng: np.random.Generator) -> list[SweepPoint]:
    """The pulled-back discrepancy test of config's first n samples of `pixels` random pixels,
    for each n in sizes (prefixes of the same samples), each against fresh reference scrambles."""
    n_max = max(sizes)
    pixel = rng.integers(0, 1 << 32, pixels, dtype=np.uint64)
    points = sample_discrepancy.pulled_back_samples(partial(model.sample, config=config), alpha,
                                                    theta_degrees, pixel, n_max)
    points = points.reshape(pixels, n_max, 2)
    return [SweepPoint(config, n, sample_discrepancy.discrepancy_test(
        sample_discrepancy.t_squared(points[:, :n].reshape(-1, 2), n),
        sample_discrepancy.reference_t_squared(n, pixels, rng))) for n in sizes]


def largest_accepted(p_values: dict[int, float], significance: float) -> int | None:
    """The largest N up to which every tested N (a key, its p-value the value) is accepted
    (None if the first is rejected)."""
    accepted = None
    for n in sorted(p_values):
        if p_values[n] < significance:
            break
        accepted = n
    return accepted
