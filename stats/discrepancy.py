"""Star discrepancies of two-dimensional point sets in [0, 1)^2 (ALGORITHMS.md section 5).

l2_star: Warnock's closed form, T^2 = 3^-2 - (1 / 2N) sum_i (1 - x_i^2)(1 - y_i^2)
  + (1 / N^2) sum_i sum_j (1 - max(x_i, x_j))(1 - max(y_i, y_j)), returned as sqrt(T^2) like
  scipy.stats.qmc.discrepancy(method='L2-star'). The double sum in O(N log N) by a Fenwick
  tree over the y ranks, in double-double arithmetic (discrepancy_kernels.cpp).
star_exact: the L-infinity star discrepancy sup_b |#{p in [0, b)} / N - vol([0, b))|, exact, by
  a sweep over the open and closed boxes on the grid of point coordinates (plus 1) in
  O(N sqrt N) (discrepancy_kernels.cpp).
star_grid: the same by O(N^2) grid counts in numpy, for checking star_exact to N ~ 4000.
star_brute_force: the same by the definition, O(N^3), for checking both on small sets.

The kernels are C++ compiled by g++ on first use into build/kernels/ (toolchain.compiled_library).
"""

from __future__ import annotations

import ctypes
from functools import cache
from pathlib import Path

import numpy as np

from sampler_uvm.flow import toolchain

KERNELS = Path(__file__).resolve().parent / "discrepancy_kernels.cpp"


def _as_points(points) -> tuple[np.ndarray, np.ndarray]:
    points = np.asarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 2:
        raise ValueError(f"expected an (N, 2) array of points, got shape {points.shape}")
    if np.any((points < 0.0) | (points > 1.0)):
        raise ValueError("star discrepancies are of points in [0, 1]^2; got coordinates from "
                         f"{points.min()} to {points.max()}")
    return points[:, 0], points[:, 1]


@cache
def _kernels() -> ctypes.CDLL:
    library = toolchain.compiled_library(KERNELS, Path("build") / "kernels")
    for function in (library.l2_star_squared, library.star_discrepancy):
        function.restype = ctypes.c_double
        function.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_uint64]
    return library


def _call(kernel: str, points) -> float:
    x, y = (np.ascontiguousarray(c) for c in _as_points(points))
    if len(x) == 0:
        raise ValueError("the discrepancy of an empty point set is undefined")
    return getattr(_kernels(), kernel)(x.ctypes.data, y.ctypes.data, len(x))


def l2_star(points) -> float:
    """L2-star discrepancy (Warnock), as scipy.stats.qmc.discrepancy(method='L2-star')."""
    return float(np.sqrt(max(_call("l2_star_squared", points), 0.0)))


def star_exact(points) -> float:
    """Exact L-infinity star discrepancy in 2-D, O(N sqrt N) (the kernel's blocked sweep)."""
    return _call("star_discrepancy", points)


def star_grid(points) -> float:
    """The exact L-infinity star discrepancy by O(N^2) grid counts, for checking star_exact at
    sizes brute force cannot reach: every box [0, a) x [0, b) with a, b on the grid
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
    """The definition, O(N^3): for checking star_exact and star_grid on small sets."""
    x, y = _as_points(points)
    n = len(x)
    worst = 0.0
    for a in np.append(x, 1.0):
        for b in np.append(y, 1.0):
            open_count = np.sum((x < a) & (y < b))
            closed_count = np.sum((x <= a) & (y <= b))
            worst = max(worst, a * b - open_count / n, closed_count / n - a * b)
    return float(worst)
