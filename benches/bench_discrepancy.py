"""Times of the discrepancy kernels beside their baselines on the same points: L2-star
O(N log N) against scipy's O(N^2) at N = 2^14, exact L-infinity star O(N sqrt N) against the
O(N^2) grid counts at N = 2^12 and against the 10 s budget at N = 2^16.

    python -m sampler_uvm.benches.bench_discrepancy [--log2n 14] [--star-log2n 16] [--seed S]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from scipy.stats import qmc

from sampler_uvm.stats import discrepancy

TARGET_SPEEDUP = 100.0
STAR_BUDGET_SECONDS = 10.0
GRID_LOG2N = 12  # star_grid holds (N + 1)^2 counts: 2^12 is 134 MB


def best_time(function, repeats: int = 3) -> tuple[float, float]:
    best, value = float("inf"), 0.0
    for _ in range(repeats):
        start = time.perf_counter()
        value = function()
        best = min(best, time.perf_counter() - start)
    return best, value


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--log2n", type=int, default=14)
    parser.add_argument("--star-log2n", type=int, default=16)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    points = rng.random((1 << args.log2n, 2))
    discrepancy.l2_star(points[:2])  # compiles the kernels, if not yet built
    ours_time, ours = best_time(lambda: discrepancy.l2_star(points))
    scipy_time, theirs = best_time(lambda: qmc.discrepancy(points, method="L2-star"))
    print(f"seed {args.seed}, N = 2^{args.log2n} uniform random points")
    print(f"{'':26s} {'seconds':>10s} {'L2-star':>22s}")
    print(f"{'ours, O(N log N)':26s} {ours_time:10.4f} {ours:22.17f}")
    print(f"{'scipy, O(N^2)':26s} {scipy_time:10.4f} {theirs:22.17f}")
    print(f"speedup {scipy_time / ours_time:.1f}x (target >= {TARGET_SPEEDUP:.0f}x); relative "
          f"difference {ours / theirs - 1:+.1e}")

    grid_points = rng.random((1 << GRID_LOG2N, 2))
    sweep_time, sweep = best_time(lambda: discrepancy.star_exact(grid_points))
    grid_time, grid = best_time(lambda: discrepancy.star_grid(grid_points), repeats=1)
    star_points = rng.random((1 << args.star_log2n, 2))
    large_time, large = best_time(lambda: discrepancy.star_exact(star_points), repeats=1)
    print("\nexact L-infinity star discrepancy, uniform random points")
    print(f"{'':34s} {'seconds':>10s} {'D*':>22s}")
    print(f"{f'ours, O(N sqrt N), N = 2^{GRID_LOG2N}':34s} {sweep_time:10.4f} {sweep:22.17f}")
    print(f"{f'grid counts, O(N^2), N = 2^{GRID_LOG2N}':34s} {grid_time:10.4f} {grid:22.17f}")
    print(f"speedup {grid_time / sweep_time:.1f}x, values {'equal' if sweep == grid else 'DIFFER'}")
    print(f"{f'ours, N = 2^{args.star_log2n}':34s} {large_time:10.4f} {large:22.17f}")
    print(f"budget {STAR_BUDGET_SECONDS:.0f} s: {large_time / STAR_BUDGET_SECONDS:.2f} of it used")


if __name__ == "__main__":
    main()
