"""Time of the O(N log N) L2-star discrepancy beside scipy's O(N^2) one on the same points.

    python -m sampler_uvm.scoreboards.bench_discrepancy [--log2n 14] [--seed S]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from scipy.stats import qmc

from sampler_uvm.scoreboards import discrepancy

TARGET_SPEEDUP = 100.0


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
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    points = np.random.default_rng(args.seed).random((1 << args.log2n, 2))
    ours_time, ours = best_time(lambda: discrepancy.l2_star(points))
    scipy_time, theirs = best_time(lambda: qmc.discrepancy(points, method="L2-star"))
    print(f"seed {args.seed}, N = 2^{args.log2n} uniform random points")
    print(f"{'':26s} {'seconds':>10s} {'L2-star':>22s}")
    print(f"{'ours, O(N log N)':26s} {ours_time:10.4f} {ours:22.17f}")
    print(f"{'scipy, O(N^2)':26s} {scipy_time:10.4f} {theirs:22.17f}")
    print(f"speedup {scipy_time / ours_time:.1f}x (target >= {TARGET_SPEEDUP:.0f}x); relative "
          f"difference {ours / theirs - 1:+.1e}")


if __name__ == "__main__":
    main()
