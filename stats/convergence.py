"""Convergence of a VNDF-sampled integral: RMSE against sample count for pseudo-random, raw
Sobol, Owen-scrambled Sobol (float64 golden) and the RTL, with fitted log-log slopes.

The integral is E[f(m)] over visible normals for one (alpha, wi), f a smooth function of the
half-vector; as an integral over u in [0, 1)^2 of f(caps(u)). The caps map has a square-root
edge at u1 = 0, so Gauss-Legendre in u converges only as n^-2 there: the reference is the
1024 x 1024 rule Richardson-extrapolated with the 512 x 512 one (about 1e-9, well below the
RMSE measured here). Each estimate is the mean of f over the first N samples of one pixel (one
scramble, pixels drawn at random); the RMSE is over pixels. Raw Sobol has no randomisation, so
its figure is the absolute error of the one sequence. compare() judges a curve (the RTL's, or a
wrong sampler's) against an independent golden one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats

from sampler_uvm.dut import fixed_point, model
from sampler_uvm.stats import golden

QUADRATURE_NODES = (512, 1024)


def integrand(m: np.ndarray) -> np.ndarray:
    """A smooth function of the half-vector: exp of its component along a fixed direction."""
    direction = np.array([0.3, -0.2, 0.9327379053088815])
    return np.exp(m @ direction)


def _gauss(alpha: float, wi: np.ndarray, nodes_count: int) -> float:
    nodes, weights = np.polynomial.legendre.leggauss(nodes_count)
    u = (nodes + 1.0) / 2.0
    w = weights / 2.0
    u0, u1 = np.meshgrid(u, u, indexing="ij")
    m = golden.vndf_caps(u0.ravel(), u1.ravel(), alpha, np.tile(wi, (u0.size, 1)))
    return float(np.sum(np.outer(w, w).ravel() * integrand(m)))


def reference_value(alpha: float, wi: np.ndarray) -> float:
    coarse, fine = (_gauss(alpha, wi, n) for n in QUADRATURE_NODES)
    return fine + (fine - coarse) / 3.0  # Richardson for an n^-2 error


@dataclass
class ConvergenceCurve:
    method: str
    counts: np.ndarray
    rmse: np.ndarray
    pixels: int  # independent scrambles the RMSE is over

    @property
    def slope(self) -> float:
        return float(np.polyfit(np.log(self.counts), np.log(self.rmse), 1)[0])

    def up_to(self, count: int) -> ConvergenceCurve:
        """The curve's points at sample counts up to count: a datapath judged to the spp it is
        meant for."""
        kept = self.counts <= count
        if kept.sum() < 2:
            raise ValueError(f"{self.method}: fewer than two points up to {count} samples")
        return ConvergenceCurve(self.method, self.counts[kept], self.rmse[kept], self.pixels)


def _curve(method: str, estimates: np.ndarray, reference: float, counts) -> ConvergenceCurve:
    """estimates: (pixels, N) values of f in sample order."""
    cumulative = np.cumsum(estimates, axis=1)
    means = np.stack([cumulative[:, n - 1] / n for n in counts], axis=1)
    rmse = np.sqrt(np.mean((means - reference) ** 2, axis=0))
    return ConvergenceCurve(method, np.asarray(counts), rmse, len(estimates))


# Two independent golden sets of 64 pixels at 2^14 samples differ in fitted slope by 0.017
# (standard deviation over 100 pairs): a tolerance of three of those.
SLOPE_TOLERANCE = 0.05


@dataclass
class Comparison:
    slope_difference: float
    mse_ratio: float  # at the largest N
    p_value: float  # of an MSE ratio this large if both converge alike

    def rejects(self, significance: float) -> bool:
        return self.p_value < significance or abs(self.slope_difference) > SLOPE_TOLERANCE


def compare(curve: ConvergenceCurve, golden_curve: ConvergenceCurve) -> Comparison:
    """Does curve converge like golden_curve? Slope within SLOPE_TOLERANCE, and its MSE at the
    largest N not above the golden's: with errors of zero mean and normal across scrambles
    (Owen-scrambled estimates are asymptotically normal, Loh 2003), pixels * MSE / sigma^2 is
    chi-square with `pixels` degrees of freedom, so the MSE ratio is F-distributed."""
    ratio = float((curve.rmse[-1] / golden_curve.rmse[-1]) ** 2)
    p_value = float(stats.f.sf(ratio, curve.pixels, golden_curve.pixels))
    return Comparison(curve.slope - golden_curve.slope, ratio, p_value)


def golden_curves(alpha: float, wi: np.ndarray, log2_max: int, pixels: int, seed: int,
                  reference: float, sampler=golden.vndf_caps) -> list[ConvergenceCurve]:
    """Pseudo-random, raw Sobol and Owen-scrambled Sobol, all through a float64 sampler (the
    caps golden, or one of stats/mistakes.py to show the figures see it)."""
    n = 1 << log2_max
    counts = [1 << k for k in range(2, log2_max + 1)]
    rng = np.random.default_rng(seed)
    tile = np.tile(wi, (n, 1))

    def values(u0, u1):
        return integrand(sampler(u0, u1, alpha, tile))

    random = np.stack([values(rng.random(n), rng.random(n)) for _ in range(pixels)])
    raw = model.sobol_gray(np.arange(n)) / 2.0**32
    raw_values = values(raw[:, 0], raw[:, 1])[None, :]
    return [_curve("pseudo-random", random, reference, counts),
            _curve("raw Sobol", raw_values, reference, counts),
            owen_curve(alpha, wi, log2_max, pixels, rng, reference, sampler)]


def owen_curve(alpha: float, wi: np.ndarray, log2_max: int, pixels: int,
               rng: np.random.Generator, reference: float,
               sampler=golden.vndf_caps) -> ConvergenceCurve:
    """The design's Owen-scrambled Sobol points of random pixels through a float64 sampler."""
    n = 1 << log2_max
    index = np.arange(n, dtype=np.uint64)
    tile = np.tile(wi, (n, 1))
    owen = np.stack([integrand(sampler(*(u / 2.0**32 for u in model.scrambled_sobol(
        index, np.full(n, pixel, dtype=np.uint64))), alpha, tile))
        for pixel in rng.integers(0, 1 << 32, pixels, dtype=np.uint64)])
    return _curve("Owen-scrambled Sobol (golden)", owen, reference,
                  [1 << k for k in range(2, log2_max + 1)])


def rtl_curve(h_q31: np.ndarray, reference: float, log2_max: int) -> ConvergenceCurve:
    """The RTL's half-vectors, (pixels, N, 3) Q1.31 in sample-index order per pixel."""
    counts = [1 << k for k in range(2, log2_max + 1)]
    return _curve("RTL", integrand(fixed_point.from_q31(h_q31)), reference, counts)
