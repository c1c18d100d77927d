"""Discrepancy of VNDF samples pulled back to the unit square (ALGORITHMS.md section 5).

The spherical-cap sampler maps a point u of [0, 1)^2 to a half-vector m; pull_back is its
float64 inverse. For a correct sampler the pulled-back samples of one pixel are that pixel's
scrambled Sobol points, and their squared L2-star discrepancy T^2 has the same mean under any
scramble with the gains of Owen's nested uniform one, Matousek's random linear scramble with a
digital shift included (Matousek 1998, J. Complexity 14): scipy's scrambled Sobol, written
independently of ours, gives the reference. Whatever goes wrong between the point and the output
(alpha, a stretch, the u >= 0.5 signed read, a quantised azimuth) moves the pulled-back points
off the net and raises T^2: moving one point by d moves T^2 by at most 3 d / N per coordinate,
and a systematic distortion adds its own discrepancy to every pixel.

The test: a one-sided Welch t-test of the mean T^2 over the pixels against the mean over as many
independent reference scrambles. Over pixels T^2 spreads by under 1% (N = 4096), so shifts of a
few percent are seen with a few dozen pixels.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial

import numpy as np
from scipy import stats
from scipy.stats import qmc

from sampler_uvm.dut import fixed_point
from sampler_uvm.dut.model import SamplerConfig
from sampler_uvm.flow import batch
from sampler_uvm.stats import discrepancy


def pull_back(m: np.ndarray, alpha: float, wi: np.ndarray) -> np.ndarray:
    """The u in [0, 1]^2 that golden.vndf_caps maps to the half-vector m, for (N, 3) m and wi.

    Unstretching m gives the direction d of h = c + ws, with ws the stretched view and c on the
    unit sphere; |t d - ws| = 1 gives t = 2 d.ws, so c = t d - ws, and c's azimuth and height
    are u0 and the cap coordinate z = (1 - u1)(1 + ws_z) - ws_z.
    """
    m = np.asarray(m, dtype=np.float64)
    wi = np.asarray(wi, dtype=np.float64)
    stretched = wi * np.array([alpha, alpha, 1.0])
    ws = stretched / np.linalg.norm(stretched, axis=-1, keepdims=True)
    direction = m / np.array([alpha, alpha, 1.0])
    direction /= np.linalg.norm(direction, axis=-1, keepdims=True)
    c = 2.0 * np.sum(direction * ws, axis=-1, keepdims=True) * direction - ws
    u0 = np.mod(np.arctan2(c[:, 1], c[:, 0]) / (2.0 * np.pi), 1.0)
    u1 = 1.0 - (c[:, 2] + ws[:, 2]) / (1.0 + ws[:, 2])
    return np.clip(np.stack([u0, u1], axis=-1), 0.0, 1.0)


def t_squared(points: np.ndarray, n: int) -> np.ndarray:
    """T^2 of each consecutive block of n points (one pixel's samples each)."""
    blocks = np.asarray(points).reshape(-1, n, 2)
    return np.array([discrepancy.l2_star(block) ** 2 for block in blocks])


def reference_t_squared(n: int, scrambles: int, rng: np.random.Generator) -> np.ndarray:
    """T^2 of the first n points of independently scrambled Sobol sequences (scipy)."""
    return np.array([discrepancy.l2_star(qmc.Sobol(2, scramble=True, seed=rng).random(n)) ** 2
                     for _ in range(scrambles)])


@dataclass
class SampleDiscrepancyResult:
    values: np.ndarray  # T^2 per pixel
    reference: np.ndarray  # T^2 per reference scramble
    p_value: float

    @property
    def mean_t_squared(self) -> float:
        return float(self.values.mean())

    @property
    def reference_mean(self) -> float:
        return float(self.reference.mean())

    @property
    def excess(self) -> float:
        """Relative excess of the mean T^2 over the reference's."""
        return self.mean_t_squared / self.reference_mean - 1.0

    def rejects(self, significance: float) -> bool:
        return self.p_value < significance


def discrepancy_test(values: np.ndarray, reference: np.ndarray) -> SampleDiscrepancyResult:
    """Is the mean of values (T^2 per pixel) above the reference's mean? One-sided Welch."""
    values, reference = np.asarray(values), np.asarray(reference)
    if len(values) < 2 or len(reference) < 2 or np.ptp(values) == np.ptp(reference) == 0:
        raise ValueError(f"a Welch test needs two or more varying values on each side; got "
                         f"{len(values)} values and {len(reference)} reference values")
    p_value = stats.ttest_ind(values, reference, equal_var=False, alternative="greater").pvalue
    return SampleDiscrepancyResult(values, reference, float(p_value))


def pulled_back_samples(sample, alpha: float, theta_degrees: float, pixels: np.ndarray,
                        samples: int) -> np.ndarray:
    """The first `samples` samples of each pixel at one (alpha, view in the x-z plane), from
    sample(sample_index, pixel_id, alpha_q31, wi_q31) -> (h_q31, error) (the batch runner, or
    the model in some configuration), pulled back with the alpha and view it was given (their
    Q1.31 values): (len(pixels) * samples, 2), pixel after pixel."""
    alpha_q31 = int(fixed_point.q31(alpha))
    wi_q31 = fixed_point.view_q31(theta_degrees)
    count = samples * len(pixels)
    h, error = sample(np.tile(np.arange(samples, dtype=np.uint64), len(pixels)),
                      np.repeat(np.asarray(pixels, dtype=np.uint64), samples),
                      np.full(count, alpha_q31), np.tile(wi_q31, (count, 1)))
    if error.any():
        raise AssertionError(f"the sampler flagged {int(error.sum())} of {count} valid requests "
                             f"(alpha {alpha}, view {theta_degrees} deg) as errors")
    m = fixed_point.from_q31(h)
    m /= np.linalg.norm(m, axis=-1, keepdims=True)
    return pull_back(m, float(fixed_point.from_q31(alpha_q31)),
                     np.tile(fixed_point.from_q31(wi_q31), (count, 1)))


def rtl_test(config: SamplerConfig, alpha: float, theta_degrees: float, pixels: np.ndarray,
             samples: int, rng: np.random.Generator) -> SampleDiscrepancyResult:
    """The RTL's (batch runner) pulled-back samples against len(pixels) fresh reference
    scrambles."""
    points = pulled_back_samples(partial(batch.run_batch, config=config), alpha, theta_degrees,
                                 pixels, samples)
    return discrepancy_test(t_squared(points, samples),
                            reference_t_squared(samples, len(pixels), rng))
