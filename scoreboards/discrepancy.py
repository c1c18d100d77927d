"""Star discrepancies of two-dimensional point sets in [0, 1)^2 (ALGORITHMS.md section 5).

l2_star: Warnock's closed form, T^2 = 3^-2 - (1 / 2N) sum_i (1 - x_i^2)(1 - y_i^2)
  + (1 / N^2) sum_i sum_j (1 - max(x_i, x_j))(1 - max(y_i, y_j)), returned as sqrt(T^2) like
  scipy.stats.qmc.discrepancy(method='L2-star'). The double sum is done in O(N log N): with the
  points in x order, every pair i < j meets at exactly one level of a merge-sort tree, where
  max(x) = x_j and j's y is compared with the whole left half by position in the merged order.
star_exact: the L-infinity star discrepancy sup_b |#{p in [0, b)} / N - vol([0, b))|, exact, by
  checking open and closed boxes on the grid of point coordinates (plus 1); O(N^2) memory and
  time, vectorised.
star_brute_force: the same by the definition, O(N^3), for checking star_exact on small sets.
"""

from __future__ import annotations

import numpy as np


def _as_points(points) -> tuple[np.ndarray, np.ndarray]:
    points = np.asarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 2:
        raise ValueError(f"expected an (N, 2) array of points, got shape {points.shape}")
    return points[:, 0], points[:, 1]


def _pair_sum(x: np.ndarray, y: np.ndarray) -> np.longdouble:
    """sum_i sum_j (1 - max(x_i, x_j)) (1 - max(y_i, y_j)) over all ordered pairs.

    Points in x order; at level l the blocks of 2^(l+1) consecutive points are sorted by y (a
    stable sort of two sorted runs, linear), and each point of a block's right half meets the
    whole left half: the left points below it in y contribute 1 - y_j, the others 1 - y_i.
    """
    n = len(x)
    order = np.argsort(x, kind="stable")
    x, y = x[order], y[order]
    y_rank = np.empty(n, dtype=np.int64)
    y_rank[np.argsort(y, kind="stable")] = np.arange(n)
    # T^2 is a small difference of O(1) terms, so the sums run in extended precision
    weight = (1.0 - y).astype(np.longdouble)
    inner = np.zeros(n, dtype=np.longdouble)  # per j: sum over i before j of 1 - max(y_i, y_j)
    perm = np.arange(n)  # points sorted by (block, y); blocks of size 1 to start
    level = 0
    while (1 << level) < n:
        size = 1 << (level + 1)
        block = perm // size
        perm = perm[np.argsort(block * n + y_rank[perm], kind="stable")]
        block = perm // size
        left = ((perm >> level) & 1) == 0
        left_count = np.concatenate([[0], np.cumsum(left)])
        left_weight = np.concatenate([np.zeros(1, dtype=np.longdouble),
                                      np.cumsum(np.where(left, weight[perm], 0))])
        position = np.arange(n)
        start = block * size
        stop = np.minimum(start + size, n)
        right = ~left
        j, p, b0, b1 = perm[right], position[right], start[right], stop[right]
        below = left_count[p] - left_count[b0]
        above_weight = left_weight[b1] - left_weight[p]
        inner[j] += below * weight[j] + above_weight
        level += 1
    x_weight = (1.0 - x).astype(np.longdouble)
    return np.sum(x_weight * weight) + 2 * np.sum(x_weight * inner)


def l2_star(points) -> float:
    """L2-star discrepancy (Warnock), as scipy.stats.qmc.discrepancy(method='L2-star')."""
    x, y = _as_points(points)
    n = len(x)
    single = np.sum((1.0 - x * x).astype(np.longdouble) * (1.0 - y * y))
    t_squared = np.longdouble(1) / 9 - single / (2 * n) + _pair_sum(x, y) / (n * n)
    return float(np.sqrt(max(t_squared, np.longdouble(0))))


def star_exact(points) -> float:
    """Exact L-infinity star discrepancy in 2-D: every box [0, a) x [0, b) with a, b on the grid
    of coordinates plus 1, open (count x < a, y < b: vol - count is largest) and closed (count
    x <= a, y <= b: count - vol is largest)."""
    x, y = _as_points(points)
    n = len(x)
    grid_x = np.append(np.unique(x), 1.0)
    grid_y = np.append(np.unique(y), 1.0)
    # counts[i, j] = #{x < grid_x[i], y < grid_y[j]} (open) and with <= (closed), by 2-D
    # cumulative sums over the grid cells the points fall in
    cell = np.zeros((len(grid_x) + 1, len(grid_y) + 1), dtype=np.int64)
    np.add.at(cell, (np.searchsorted(grid_x, x) + 1, np.searchsorted(grid_y, y) + 1), 1)
    closed = cell.cumsum(axis=0).cumsum(axis=1)
    volume = np.outer(grid_x, grid_y)
    open_counts = closed[:-1, :-1]  # points strictly below both grid values
    closed_counts = closed[1:, 1:]  # points at or below both
    return float(max(np.max(volume - open_counts / n), np.max(closed_counts / n - volume)))


def star_brute_force(points) -> float:
    """The definition, O(N^3): for checking star_exact on small sets."""
    x, y = _as_points(points)
    n = len(x)
    worst = 0.0
    for a in np.append(x, 1.0):
        for b in np.append(y, 1.0):
            open_count = np.sum((x < a) & (y < b))
            closed_count = np.sum((x <= a) & (y <= b))
            worst = max(worst, a * b - open_count / n, closed_count / n - a * b)
    return float(worst)
