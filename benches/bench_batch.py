"""Throughput of the batch runner (Verilated RTL) beside the bit-exact model on the same
requests, in one run.

    python -m sampler_uvm.benches.bench_batch [--count N] [--seed S]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from sampler_uvm.dut import batch, model
from sampler_uvm.sequences import stimulus

TARGET_RATE = 2e6  # samples per second the batch runner must reach


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=10**6)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    req = stimulus.sampler_requests(np.random.default_rng(args.seed), args.count)
    arguments = (req["sample_index"], req["pixel_id"], req["alpha"], req["wi"])
    sample_index, pixel_id, alpha, wi = (a[:1000] for a in arguments)
    batch.run_batch(sample_index, pixel_id, alpha, wi)  # build and load outside the timing
    print(f"seed {args.seed}, {args.count} requests, paper configuration")
    rows = []
    for name, function in (("batch runner (RTL)", batch.run_batch), ("model sample()",
                                                                     model.sample)):
        start = time.perf_counter()
        result = function(*arguments)
        rows.append((name, args.count / (time.perf_counter() - start), result))
    same = all(np.array_equal(a, b) for a, b in zip(rows[0][2], rows[1][2], strict=True))
    print(f"{'':24s} {'samples/s':>12s} {'vs model':>9s} {'vs target':>10s}")
    for name, rate, _ in rows:
        print(f"{name:24s} {rate:12.3e} {rate / rows[1][1]:9.2f} {rate / TARGET_RATE:10.2f}")
    print(f"RTL responses equal to the model's: {same}; target: batch >= {TARGET_RATE:.0e}/s")


if __name__ == "__main__":
    main()
