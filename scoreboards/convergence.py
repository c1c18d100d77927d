"""Convergence of a VNDF-sampled integral: RMSE against sample count for pseudo-random, raw
Sobol, Owen-scrambled Sobol (float64 golden) and the RTL, with fitted log-log slopes.

The integral is E[f(m)] over visible normals for one (alpha, wi), f a smooth function of the
half-vector; as an integral over u in [0, 1)^2 of f(caps(u)). The caps map has a square-root
edge at u1 = 0, so Gauss-Legendre in u converges only as n^-2 there: the reference is the
1024 x 1024 rule Richardson-extrapolated with the 512 x 512 one (about 1e-9, well below the
RMSE measured here). Each estimate is
the mean of f over the first N samples of one pixel (one scramble); the RMSE is over pixels.
Raw Sobol has no randomisation, so its figure is the absolute error of the one sequence.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sampler_uvm.dut import model
from sampler_uvm.scoreboards import golden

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

    @property
    def slope(self) -> float:
        return float(np.polyfit(np.log(self.counts), np.log(self.rmse), 1)[0])


def _curve(method: str, estimates: np.ndarray, reference: float, counts) -> ConvergenceCurve:
    """estimates: (pixels, N) values of f in sample order."""
    cumulative = np.cumsum(estimates, axis=1)
    means = np.stack([cumulative[:, n - 1] / n for n in counts], axis=1)
    rmse = np.sqrt(np.mean((means - reference) ** 2, axis=0))
    return ConvergenceCurve(method, np.asarray(counts), rmse)


def golden_curves(alpha: float, wi: np.ndarray, log2_max: int, pixels: int, seed: int,
                  reference: float, sampler=golden.vndf_caps) -> list[ConvergenceCurve]:
    """Pseudo-random, raw Sobol and Owen-scrambled Sobol, all through a float64 sampler (the
    caps golden, or one of scoreboards/mistakes.py to show the figures see it)."""
    n = 1 << log2_max
    counts = [1 << k for k in range(2, log2_max + 1)]
    rng = np.random.default_rng(seed)
    tile = np.tile(wi, (n, 1))

    def values(u0, u1):
        return integrand(sampler(u0, u1, alpha, tile))

    random = np.stack([values(rng.random(n), rng.random(n)) for _ in range(pixels)])
    raw = model.sobol_gray(np.arange(n)) / 2.0**32
    raw_values = values(raw[:, 0], raw[:, 1])[None, :]
    index = np.arange(n, dtype=np.uint64)
    owen = np.stack([values(*(u / 2.0**32 for u in model.scrambled_sobol(
        index, np.full(n, pixel, dtype=np.uint64)))) for pixel in range(pixels)])
    return [_curve("pseudo-random", random, reference, counts),
            _curve("raw Sobol", raw_values, reference, counts),
            _curve("Owen-scrambled Sobol (golden)", owen, reference, counts)]


def rtl_curve(h_q31: np.ndarray, reference: float, log2_max: int) -> ConvergenceCurve:
    """The RTL's half-vectors, (pixels, N, 3) Q1.31 in sample-index order per pixel."""
    counts = [1 << k for k in range(2, log2_max + 1)]
    return _curve("RTL", integrand(h_q31 / 2.0**31), reference, counts)
