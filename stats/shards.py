"""Statistics in shards, each a pure function of its arguments, so a run split into tasks
anywhere, in any order, on any machine (env/distributed.py), is the same run: a run's requests
as a hash of (seed, request number) and the chi-square histogram of one shard of RTL
half-vectors at a grid point (stats/chi2_vndf.py), whose integer counts sum to the whole run's
bit for bit; one configuration of the configuration sweep; one N of the discrepancy sweep.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sampler_uvm.dut import fixed_point
from sampler_uvm.dut.model import CONFIGS, SamplerConfig
from sampler_uvm.flow import batch
from sampler_uvm.stats import chi2_vndf, config_sweep, discrepancy

_GOLDEN_GAMMA = np.uint64(0x9E3779B97F4A7C15)
SEEDS = 1 << 24  # a run's seed fills the top 24 bits of the hash's input


def _splitmix64(x: np.ndarray) -> np.ndarray:
    """SplitMix64's finaliser (Steele, Lea and Flood 2014): consecutive inputs to independent-
    looking 64-bit outputs."""
    with np.errstate(over="ignore"):
        z = x + _GOLDEN_GAMMA
        z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
        z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
        return z ^ (z >> np.uint64(31))


def independent_requests(seed: int, start: int, count: int) -> tuple[np.ndarray, np.ndarray]:
    """(sample_index, pixel_id) of requests start .. start + count - 1 of the run `seed`, u32
    each: every request its own pixel and index, hence its own scramble, so the samples are
    independent (as the chi-square test asks)."""
    if not 0 <= seed < SEEDS:
        raise ValueError(f"seed {seed} outside 0 .. 2^24 - 1 (it fills the top bits of the hash)")
    number = np.arange(start, start + count, dtype=np.uint64) | (np.uint64(seed) << np.uint64(40))
    bits = _splitmix64(number)
    return bits & np.uint64(0xFFFFFFFF), bits >> np.uint64(32)


def rtl_histogram(config_name: str, alpha_q31: int, wi_q31: list[int], seed: int, start: int,
                  count: int, build_root: str | None = None) -> list[list[int]]:
    """The chi-square histogram (stats/chi2_vndf.py cells) of the RTL's half-vectors for
    requests start .. start + count - 1 of the run `seed` at one (alpha, wi), from the batch
    runner; a list of lists, so it travels as JSON."""
    config = CONFIGS[config_name]
    index, pixel = independent_requests(seed, start, count)
    h, error = batch.run_batch(index, pixel, np.full(count, alpha_q31),
                               np.tile(np.asarray(wi_q31, dtype=np.int64), (count, 1)), config,
                               build_root=Path(build_root) if build_root else None, workers=1)
    if error.any():
        raise ValueError(f"{int(error.sum())} error responses at alpha_q31 {alpha_q31}, wi_q31 "
                         f"{wi_q31}: not a valid grid point")
    n = chi2_vndf.to_hemisphere(fixed_point.from_q31(h), float(fixed_point.from_q31(alpha_q31)))
    return chi2_vndf.histogram(n).tolist()


def config_sweep_rows(lut_bits: int, interp: int, nr_iters: int, alpha: float,
                      theta_degrees: float, sizes: list[int], pixels: int, seed: int
                      ) -> list[dict]:
    """One configuration's rows of the configuration sweep (stats/config_sweep.py), from a
    generator seeded by (seed, the configuration), so the sweep's configurations run in any
    order, anywhere, with the same rows."""
    config = SamplerConfig(lut_bits, interp, nr_iters)
    rng = np.random.default_rng([seed, lut_bits, interp, nr_iters])
    return [{"config": config.name, "lut_bits": lut_bits, "interp": interp, "N": point.n,
             "T2_excess": point.result.excess, "p_value": point.result.p_value}
            for point in config_sweep.sweep(config, alpha, theta_degrees, sizes, pixels, rng)]


DISCREPANCY_MEASURES = {"L-infinity star (exact)": discrepancy.star_exact,
                        "L2-star (Warnock)": discrepancy.l2_star}


def rtl_point_sets(n: int) -> dict[str, np.ndarray]:
    """The RTL's first n points of each kind, in [0, 1)^2: pseudo-random (sample 0 of pixels
    0 .. n - 1), raw Sobol (axis_sobol), Owen-scrambled (pixel 0's samples 0 .. n - 1)."""
    index = np.arange(n, dtype=np.uint64)
    zeros = np.zeros(n, dtype=np.uint64)
    return {name: fixed_point.from_u32(points) for name, points in (
        ("pseudo-random", np.stack(batch.run_batch_u(zeros, index), -1)),
        ("raw Sobol", batch.run_sobol(0, n)),
        ("Owen-scrambled", np.stack(batch.run_batch_u(index, zeros), -1)))}


def discrepancy_of_prefix(n: int) -> dict[str, dict[str, float]]:
    """Every measure of the first n RTL points of every kind: one point of the discrepancy
    sweep against N (tests/test_sampling_rtl.py), a pure function of n."""
    sets = rtl_point_sets(n)
    return {measure: {name: function(points) for name, points in sets.items()}
            for measure, function in DISCREPANCY_MEASURES.items()}
