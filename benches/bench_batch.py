"""Throughput of the batch runner (Verilated RTL) beside the simulator's ceiling and the
bit-exact models on the same requests, in one run: interleaved repeats, median rate and spread.

    python -m sampler_uvm.benches.bench_batch [--count N] [--repeats R] [--seed S]

The ceiling is the harness's bare C++ loop around the same Verilated library (batch.run_ceiling:
one model per core clocked once per sample, a request offered on every cycle, nothing copied in
or out, no Python), so the batch runner's ratio to it is what its own per-beat work costs. The
two-lane top (axis_vndf_sampler_lanes, two samples a beat) runs the same requests beside them:
its ratio to the one-lane runner is what a second lane costs or saves the simulator per sample.
"""

from __future__ import annotations

import argparse
import os

import numpy as np

from sampler_uvm.benches import figures, timing
from sampler_uvm.dut import model
from sampler_uvm.flow import arguments, batch, compiled_model
from sampler_uvm.sequences import stimulus

TARGET_RATE = 1.5e6  # samples per second the batch runner must reach, paper configuration
TARGET_OF_CEILING = 0.9  # and its share of the simulator's ceiling
CEILING = "simulator ceiling (bare C++ loop)"
BATCH = "batch runner (RTL)"
TWO_LANES = "batch runner (RTL, two lanes)"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=arguments.positive, default=10**6)
    parser.add_argument("--seed", type=arguments.seed, default=1)
    parser.add_argument("--repeats", type=timing.repeats, default=timing.MIN_REPEATS)
    args = parser.parse_args()
    req = stimulus.sampler_requests(np.random.default_rng(args.seed), args.count)
    request_columns = (req["sample_index"], req["pixel_id"], req["alpha"], req["wi"])
    workers = os.cpu_count() or 1
    print(f"seed {args.seed}, {args.count} requests, paper configuration, {workers} models on "
          f"{workers} cores, {args.repeats} interleaved repeats; reproduce: python -m "
          f"sampler_uvm.benches.bench_batch --count {args.count} --repeats {args.repeats} "
          f"--seed {args.seed}", flush=True)
    cycles_each = -(-args.count // workers)
    # the first, untimed call of each builds and loads the Verilated library
    timings, outputs = timing.interleaved(
        {CEILING: (lambda: batch.run_ceiling(cycles_each, workers=workers), cycles_each * workers),
         BATCH: (lambda: batch.run_batch(*request_columns, workers=workers), args.count),
         TWO_LANES: (lambda: batch.run_batch(*request_columns, workers=workers, lanes=2),
                     args.count),
         "numpy model sample()": (lambda: model.sample(*request_columns), args.count),
         "compiled model sample()": (lambda: compiled_model.sample(*request_columns), args.count)},
        args.repeats)
    same = all(np.array_equal(a, b) for runner in (BATCH, TWO_LANES)
               for a, b in zip(outputs[runner], outputs["numpy model sample()"], strict=True))
    timing.print_rates(timings, CEILING, TARGET_RATE)
    share = timings[BATCH].rate / timings[CEILING].rate
    lanes_share = timings[TWO_LANES].rate / timings[BATCH].rate
    print(f"batch runner / ceiling: {share:.2f} (target >= {TARGET_OF_CEILING}); two lanes / "
          f"one lane: {lanes_share:.2f}; RTL responses (both tops) equal to the model's: {same}; "
          f"target: batch >= {TARGET_RATE:.1e}/s")
    if not same:
        raise SystemExit("the batch runner's responses differ from the model's on the same "
                         "requests: a throughput without bit-exactness means nothing")
    ceiling = timings[CEILING].rate
    figures.record("bench_batch", [
        figures.rate_figure(BATCH, timings[BATCH], CEILING, timings[CEILING], TARGET_RATE,
                            reason=f"the simulator's own ceiling for this top is {ceiling:.2e} "
                                   f"samples/s on {workers} cores (the bare C++ loop around "
                                   f"the same build)"
                            if ceiling < TARGET_RATE else None),
        figures.Figure("batch runner / simulator ceiling", share, "ratio",
                       target=TARGET_OF_CEILING),
        figures.rate_figure(CEILING, timings[CEILING]),
        figures.rate_figure(TWO_LANES, timings[TWO_LANES], BATCH, timings[BATCH])],
        f"python -m sampler_uvm.benches.bench_batch --count {args.count} --repeats "
        f"{args.repeats} --seed {args.seed}")


if __name__ == "__main__":
    main()
