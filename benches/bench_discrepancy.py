"""Times of the discrepancy kernels beside their baselines on the same points: L2-star
O(N log N) against scipy's O(N^2) at N = 2^14 and against its 0.5 s budget at N = 2^20, exact
L-infinity star O(N sqrt N) against the O(N^2) grid counts at N = 2^12 and against its 10 s
budget at N = 2^18. Times are medians over interleaved repeats (each group's in turn), with
their spread.

    python -m sampler_uvm.benches.bench_discrepancy [--log2n 14] [--l2-budget-log2n 20]
        [--star-log2n 18] [--repeats R] [--seed S]
"""

from __future__ import annotations

import argparse

import numpy as np
from scipy.stats import qmc

from sampler_uvm.benches import figures, timing
from sampler_uvm.flow import arguments
from sampler_uvm.stats import discrepancy

TARGET_SPEEDUP = 100.0
L2_BUDGET_SECONDS = 0.5
STAR_BUDGET_SECONDS = 10.0
GRID_LOG2N = 12  # star_grid holds (N + 1)^2 counts: 2^12 is 134 MB


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--log2n", type=arguments.positive, default=14)
    parser.add_argument("--l2-budget-log2n", type=arguments.positive, default=20)
    parser.add_argument("--star-log2n", type=arguments.positive, default=18)
    parser.add_argument("--seed", type=arguments.seed, default=1)
    parser.add_argument("--repeats", type=timing.repeats, default=timing.MIN_REPEATS)
    args = parser.parse_args()
    print(f"seed {args.seed}, {args.repeats} interleaved repeats; reproduce: python -m "
          f"sampler_uvm.benches.bench_discrepancy --log2n {args.log2n} --l2-budget-log2n "
          f"{args.l2_budget_log2n} --star-log2n {args.star_log2n} --repeats {args.repeats} "
          f"--seed {args.seed}", flush=True)
    rng = np.random.default_rng(args.seed)
    points = rng.random((1 << args.log2n, 2))
    budget_points = rng.random((1 << args.l2_budget_log2n, 2))
    ours, theirs = f"ours, O(N log N), N = 2^{args.log2n}", f"scipy, O(N^2), N = 2^{args.log2n}"
    budget = f"ours, N = 2^{args.l2_budget_log2n}"
    times, values = timing.interleaved(
        {ours: (lambda: discrepancy.l2_star(points), 1),
         theirs: (lambda: qmc.discrepancy(points, method="L2-star"), 1),
         budget: (lambda: discrepancy.l2_star(budget_points), 1)}, args.repeats)
    print("L2-star discrepancy, uniform random points")
    timing.print_seconds(times, values, "L2-star")
    print(f"speedup {times[theirs].median_seconds / times[ours].median_seconds:.1f}x "
          f"(target >= {TARGET_SPEEDUP:.0f}x); relative difference "
          f"{values[ours] / values[theirs] - 1:+.1e}")
    _print_budget(times[budget], L2_BUDGET_SECONDS, args.l2_budget_log2n)
    measured = [
        figures.Figure(f"L2-star, N = 2^{args.log2n}, speedup", times[theirs].median_seconds
                       / times[ours].median_seconds, "x", baseline=theirs,
                       target=TARGET_SPEEDUP),
        _seconds_figure(f"L2-star, N = 2^{args.l2_budget_log2n}", times[budget],
                        L2_BUDGET_SECONDS)]

    grid_points = rng.random((1 << GRID_LOG2N, 2))
    star_points = rng.random((1 << args.star_log2n, 2))
    times, values = timing.interleaved(
        {f"ours, O(N sqrt N), N = 2^{GRID_LOG2N}":
            (lambda: discrepancy.star_exact(grid_points), 1),
         f"grid counts, O(N^2), N = 2^{GRID_LOG2N}":
            (lambda: discrepancy.star_grid(grid_points), 1),
         f"ours, N = 2^{args.star_log2n}": (lambda: discrepancy.star_exact(star_points), 1)},
        args.repeats)
    sweep, grid, large = times
    print("\nexact L-infinity star discrepancy, uniform random points")
    timing.print_seconds(times, values, "D*")
    print(f"speedup {times[grid].median_seconds / times[sweep].median_seconds:.1f}x, values "
          f"{'equal' if values[sweep] == values[grid] else 'DIFFER'}")
    _print_budget(times[large], STAR_BUDGET_SECONDS, args.star_log2n)
    measured += [
        figures.Figure(f"exact star, N = 2^{GRID_LOG2N}, speedup", times[grid].median_seconds
                       / times[sweep].median_seconds, "x", baseline=grid),
        _seconds_figure(f"exact star, N = 2^{args.star_log2n}", times[large],
                        STAR_BUDGET_SECONDS)]
    figures.record("bench_discrepancy", measured,
                   f"python -m sampler_uvm.benches.bench_discrepancy --log2n {args.log2n} "
                   f"--l2-budget-log2n {args.l2_budget_log2n} --star-log2n {args.star_log2n} "
                   f"--repeats {args.repeats} --seed {args.seed}")


def _seconds_figure(name: str, measured: timing.Timing, budget: float) -> figures.Figure:
    return figures.Figure(name, measured.median_seconds, "s",
                          (min(measured.seconds), max(measured.seconds)), target=budget,
                          at_most=True)


def _print_budget(measured: timing.Timing, budget_seconds: float, log2n: int) -> None:
    print(f"budget {budget_seconds:g} s at N = 2^{log2n}: "
          f"{measured.median_seconds / budget_seconds:.2f} of it used (median), "
          f"{max(measured.seconds) / budget_seconds:.2f} (slowest)")


if __name__ == "__main__":
    main()
