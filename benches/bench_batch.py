"""Throughput of the batch runner (Verilated RTL) beside the bit-exact model on the same
requests, in one run: interleaved repeats, median rate and spread.

    python -m sampler_uvm.benches.bench_batch [--count N] [--repeats R] [--seed S]
"""

from __future__ import annotations

import argparse

import numpy as np

from sampler_uvm.benches import timing
from sampler_uvm.dut import model
from sampler_uvm.flow import batch
from sampler_uvm.sequences import stimulus

TARGET_RATE = 2e6  # samples per second the batch runner must reach


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=timing.positive, default=10**6)
    parser.add_argument("--seed", type=timing.seed, default=1)
    parser.add_argument("--repeats", type=timing.repeats, default=timing.MIN_REPEATS)
    args = parser.parse_args()
    timing.check_repeats(args.repeats)
    req = stimulus.sampler_requests(np.random.default_rng(args.seed), args.count)
    arguments = (req["sample_index"], req["pixel_id"], req["alpha"], req["wi"])
    print(f"seed {args.seed}, {args.count} requests, paper configuration, {args.repeats} "
          f"interleaved repeats; reproduce: python -m sampler_uvm.benches.bench_batch --count "
          f"{args.count} --repeats {args.repeats} --seed {args.seed}", flush=True)
    # the first, untimed call of each builds and loads the Verilated library
    timings, outputs = timing.interleaved(
        {"batch runner (RTL)": (lambda: batch.run_batch(*arguments), args.count),
         "model sample()": (lambda: model.sample(*arguments), args.count)}, args.repeats)
    same = all(np.array_equal(a, b) for a, b in zip(*outputs.values(), strict=True))
    timing.print_rates(timings, "model sample()", TARGET_RATE)
    print(f"RTL responses equal to the model's: {same}; target: batch >= {TARGET_RATE:.0e}/s")
    if not same:
        raise SystemExit("the batch runner's responses differ from the model's on the same "
                         "requests: a throughput without bit-exactness means nothing")


if __name__ == "__main__":
    main()
