"""Chi-square goodness of fit of sampled GGX visible normals, in the manner of Mitsuba 3's
chi2 test (ALGORITHMS.md section 5), on the alpha-independent hemisphere stage.

Each half-vector m is mapped back to the stretched frame, n = normalize(m_x / alpha, m_y /
alpha, m_z), whose density is p(n) = 2 max(0, ws.n) / (pi (1 + ws_z)) for n_z > 0 and 0 below
(ws the stretched view). That density is smooth, so a fixed 4 x 4 Gauss-Legendre rule per cell
integrates it accurately for every alpha, where integrating the VNDF itself fails for alpha
<= 0.05 (a spike). Cells: phi in [-pi, pi] x cos(theta) in [-1, 1], area preserving; cells
expected below 5 are pooled (sorted by expectation) until the pool reaches 5; dof = terms - 1;
any sample in a zero-expectation cell rejects outright.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.stats import chi2

PHI_CELLS = 64
COS_CELLS = 128
CELL_AREA = (2 * np.pi / PHI_CELLS) * (2.0 / COS_CELLS)  # steradians: the cells preserve area
POOL_MINIMUM = 5.0
GAUSS_NODES = 4  # per cell and axis
# the bounded VNDF's density jumps to 0 at its cut, inside the cells it crosses: 4 nodes leave
# 0.4% of the mass there (alpha 1 at normal incidence), 16 nodes 0.1%
BOUNDED_GAUSS_NODES = 16


@dataclass
class Chi2Result:
    statistic: float
    dof: int
    p_value: float
    observed: np.ndarray  # (COS_CELLS, PHI_CELLS) counts
    expected: np.ndarray  # same shape, N x cell integral
    zero_cell_hits: int

    def rejects(self, significance: float) -> bool:
        return self.zero_cell_hits > 0 or self.p_value < significance


def stretched_view(alpha: float, wi: np.ndarray) -> np.ndarray:
    ws = np.array([alpha * wi[0], alpha * wi[1], wi[2]], dtype=np.float64)
    return ws / np.linalg.norm(ws)


def to_hemisphere(m: np.ndarray, alpha: float) -> np.ndarray:
    """Half-vectors (N, 3) to stretched-frame directions n = normalize(m_xy / alpha, m_z)."""
    n = np.asarray(m, dtype=np.float64) / np.array([alpha, alpha, 1.0])
    return n / np.linalg.norm(n, axis=1, keepdims=True)


def hemisphere_pdf(n: np.ndarray, ws: np.ndarray, lower_scale: float = 1.0) -> np.ndarray:
    """p(n) = 2 max(0, ws.n) / (pi (1 + ws_z)) on n_z > 0, 0 below; integrates to 1. With
    lower_scale k < 1, the bounded VNDF's (Eto & Tokuyoshi 2023): the cap cut at z = -k ws_z,
    p(n) = 2 max(0, ws.n) / (pi (1 + k ws_z)) where the cap point behind n, c = 2 (n.ws) n -
    ws, has c_z >= -k ws_z, 0 elsewhere (for k = 1 that is n_z > 0 again)."""
    cos_n_ws = n @ ws
    inside = (n[..., 2] > 0) & (2.0 * cos_n_ws * n[..., 2] - ws[2] >= -lower_scale * ws[2])
    return np.where(inside, 2.0 * np.maximum(0.0, cos_n_ws) / (np.pi * (1.0 + lower_scale * ws[2])),
                    0.0)


def histogram(n: np.ndarray) -> np.ndarray:
    phi = np.arctan2(n[:, 1], n[:, 0])
    phi_index = np.clip(((phi + np.pi) / (2 * np.pi) * PHI_CELLS).astype(int), 0, PHI_CELLS - 1)
    cos_index = np.clip(((n[:, 2] + 1.0) / 2.0 * COS_CELLS).astype(int), 0, COS_CELLS - 1)
    return np.bincount(cos_index * PHI_CELLS + phi_index, minlength=COS_CELLS * PHI_CELLS
                       ).astype(np.int64).reshape(COS_CELLS, PHI_CELLS)


def cell_points(nodes: np.ndarray) -> np.ndarray:
    """Directions at the given relative positions (in [0, 1]) of every cell, both axes:
    shape (COS, PHI, k, k, 3)."""
    phi_edges = np.linspace(-np.pi, np.pi, PHI_CELLS + 1)
    cos_edges = np.linspace(-1.0, 1.0, COS_CELLS + 1)
    phi = phi_edges[:-1, None] + np.diff(phi_edges)[0] * nodes[None, :]  # (PHI, k)
    cos = cos_edges[:-1, None] + np.diff(cos_edges)[0] * nodes[None, :]  # (COS, k)
    sin = np.sqrt(np.maximum(0.0, 1.0 - cos**2))
    return np.stack(np.broadcast_arrays(
        sin[:, None, :, None] * np.cos(phi)[None, :, None, :],
        sin[:, None, :, None] * np.sin(phi)[None, :, None, :],
        cos[:, None, :, None] + 0 * phi[None, :, None, :]), axis=-1)


def cell_integrals(ws: np.ndarray, gauss_nodes: int = GAUSS_NODES, lower_scale: float = 1.0
                   ) -> tuple[np.ndarray, np.ndarray]:
    """(integral of p over each (cos theta, phi) cell by gauss_nodes^2-point Gauss-Legendre,
    and the cells where p is zero throughout: below the horizon, or behind the terminator with
    a margin).

    A cell the terminator only clips can get a zero Gauss estimate while holding some mass;
    such cells are not called zero (they are pooled), so a sample there is no rejection."""
    nodes, node_weights = np.polynomial.legendre.leggauss(gauss_nodes)
    n = cell_points((1 + nodes) / 2)
    weights = node_weights[:, None] * node_weights[None, :] / 4 * CELL_AREA
    integrals = np.sum(hemisphere_pdf(n, ws, lower_scale) * weights, axis=(2, 3))
    # ws.n is linear in n; on a 9 x 9 grid over each cell it cannot rise by more than ~1e-4
    # between grid points, so a maximum below -0.01 means the whole cell is behind it
    grid = cell_points(np.linspace(0.0, 1.0, 9))
    below_horizon = (np.linspace(-1.0, 1.0, COS_CELLS + 1)[1:] <= 0)[:, None]
    behind = np.max(grid @ ws, axis=(2, 3)) < -0.01
    return integrals, below_horizon | behind


def chi2_test(m: np.ndarray, alpha: float, wi: np.ndarray, lower_scale: float = 1.0
              ) -> Chi2Result:
    """Chi-square test of half-vectors m (N, 3, floats) sampled for one (alpha, wi); with
    lower_scale k < 1 against the bounded VNDF cut at k (hemisphere_pdf)."""
    return chi2_of_counts(histogram(to_hemisphere(m, alpha)), alpha, wi, lower_scale)


def chi2_of_counts(observed: np.ndarray, alpha: float, wi: np.ndarray,
                   lower_scale: float = 1.0) -> Chi2Result:
    """The test of a histogram (COS_CELLS, PHI_CELLS) of samples for one (alpha, wi): the sum
    of the histograms of a run's shards tests the whole run."""
    ws = stretched_view(alpha, np.asarray(wi, dtype=np.float64))
    nodes = GAUSS_NODES if lower_scale >= 1.0 else BOUNDED_GAUSS_NODES
    integrals, zero = cell_integrals(ws, nodes, lower_scale)
    expected = integrals * int(observed.sum())
    zero_hits = int(observed[zero].sum())
    order = np.argsort(expected[~zero], kind="stable")
    exp_sorted, obs_sorted = expected[~zero][order], observed[~zero][order]
    terms, pool_e, pool_o, statistic = 0, 0.0, 0.0, 0.0
    for e, o in zip(exp_sorted.tolist(), obs_sorted.tolist(), strict=True):
        if pool_e > 0 or e < POOL_MINIMUM:  # pool the small cells, smallest first
            pool_e += e
            pool_o += o
            if pool_e >= POOL_MINIMUM:
                statistic += (pool_o - pool_e) ** 2 / pool_e
                terms += 1
                pool_e = pool_o = 0.0
            continue
        statistic += (o - e) ** 2 / e
        terms += 1
    if pool_e > 0:
        statistic += (pool_o - pool_e) ** 2 / pool_e
        terms += 1
    dof = max(terms - 1, 1)
    return Chi2Result(statistic, dof, float(chi2.sf(statistic, dof)), observed, expected,
                      zero_hits)


def sidak(significance: float, tests: int) -> float:
    """Per-test significance so that `tests` independent tests reject with `significance`."""
    return 1.0 - (1.0 - significance) ** (1.0 / tests)
