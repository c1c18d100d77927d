"""Throughput of the bit-exact model's sample() beside the float64 golden on the same requests.

    python -m sampler_uvm.benches.bench_model [--count N] [--seed S]

The golden side gets the same u (from the model's scrambled Sobol) as floats and runs the
spherical-caps method in float64, so the two rates describe the same work. Single process;
numpy's elementwise kernels use one core.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from sampler_uvm.dut import fixed_point, model
from sampler_uvm.sequences import stimulus
from sampler_uvm.stats import golden

TARGET_RATE = 5e6  # samples per second the model must reach (N = 10^6, one core)


def best_rate(function, count: int, repeats: int) -> float:
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        best = min(best, time.perf_counter() - start)
    return count / best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=10**6)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    print(f"seed {args.seed}, {args.count} requests, best of {args.repeats}")
    req = stimulus.sampler_requests(np.random.default_rng(args.seed), args.count)
    u0, u1 = model.scrambled_sobol(req["sample_index"], req["pixel_id"])
    u0_f, u1_f = fixed_point.from_u32(u0), fixed_point.from_u32(u1)
    alpha_f, wi_f = fixed_point.from_q31(req["alpha"]), fixed_point.from_q31(req["wi"])
    rows = []
    for config_name, config in model.CONFIGS.items():
        rate = best_rate(lambda c=config: model.sample(req["sample_index"], req["pixel_id"],
                                                       req["alpha"], req["wi"], c),
                         args.count, args.repeats)
        rows.append((f"model sample() {config_name}", rate))
    with np.errstate(all="ignore"):
        golden_rate = best_rate(lambda: golden.vndf_caps(u0_f, u1_f, alpha_f, wi_f), args.count,
                                args.repeats)
    rows.append(("float64 golden vndf_caps", golden_rate))
    print(f"{'':32s} {'samples/s':>12s} {'vs golden':>10s} {'vs target':>10s}")
    for name, rate in rows:
        print(f"{name:32s} {rate:12.3e} {rate / golden_rate:10.2f} {rate / TARGET_RATE:10.2f}")
    print(f"target: model >= {TARGET_RATE:.0e} samples/s")


if __name__ == "__main__":
    main()
