"""Throughput of the bit-exact model's sample() beside the float64 golden on the same requests.

    python -m sampler_uvm.benches.bench_model [--count N] [--repeats R] [--seed S]

The golden side gets the same u (from the model's scrambled Sobol) as floats and runs the
spherical-caps method in float64, so the two rates describe the same work. Single process;
numpy's elementwise kernels use one core. Rates are medians over interleaved repeats, with
their spread.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable

import numpy as np

from sampler_uvm.benches import timing
from sampler_uvm.dut import fixed_point, model
from sampler_uvm.sequences import stimulus
from sampler_uvm.stats import golden

TARGET_RATE = 5e6  # samples per second the model must reach (N = 10^6, one core)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=10**6)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--repeats", type=int, default=timing.MIN_REPEATS)
    args = parser.parse_args()
    print(f"seed {args.seed}, {args.count} requests, {args.repeats} interleaved repeats; "
          f"reproduce: python -m sampler_uvm.benches.bench_model --count {args.count} "
          f"--repeats {args.repeats} --seed {args.seed}", flush=True)
    req = stimulus.sampler_requests(np.random.default_rng(args.seed), args.count)
    u0, u1 = model.scrambled_sobol(req["sample_index"], req["pixel_id"])
    u0_f, u1_f = fixed_point.from_u32(u0), fixed_point.from_u32(u1)
    alpha_f, wi_f = fixed_point.from_q31(req["alpha"]), fixed_point.from_q31(req["wi"])

    def sample_with(config: model.SamplerConfig) -> Callable[[], object]:
        return lambda: model.sample(req["sample_index"], req["pixel_id"], req["alpha"],
                                    req["wi"], config)

    contenders: dict[str, tuple[Callable[[], object], int]] = {
        f"model sample() {name}": (sample_with(config), args.count)
        for name, config in model.CONFIGS.items()}
    contenders["float64 golden vndf_caps"] = (
        lambda: golden.vndf_caps(u0_f, u1_f, alpha_f, wi_f), args.count)
    with np.errstate(all="ignore"):
        timings, _ = timing.interleaved(contenders, args.repeats)
    timing.print_rates(timings, "float64 golden vndf_caps", TARGET_RATE)
    print(f"target: model >= {TARGET_RATE:.0e} samples/s")


if __name__ == "__main__":
    main()
