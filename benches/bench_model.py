"""Throughput of the bit-exact model's sample(), numpy reference and compiled, beside the float64
golden on the same requests.

    python -m sampler_uvm.benches.bench_model [--count N] [--repeats R] [--seed S]

The golden side gets the same u (from the model's scrambled Sobol) as floats and runs the
spherical-caps method in float64, so the rates describe the same work. Single process, one
core (numpy's elementwise kernels and the compiled kernel are single-threaded). Rates are
medians over interleaved repeats, with their spread; the compiled model's results are checked
equal to the numpy model's on the same requests.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable

import numpy as np

from sampler_uvm.benches import figures, timing
from sampler_uvm.dut import fixed_point, model
from sampler_uvm.flow import arguments, compiled_model
from sampler_uvm.sequences import stimulus
from sampler_uvm.stats import golden

TARGET_RATE = 1e7  # samples per second the compiled model must reach (N = 10^6, one core)
BASELINE = "numpy model paper"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=arguments.positive, default=10**6)
    parser.add_argument("--seed", type=arguments.seed, default=1)
    parser.add_argument("--repeats", type=timing.repeats, default=timing.MIN_REPEATS)
    args = parser.parse_args()
    print(f"seed {args.seed}, {args.count} requests, {args.repeats} interleaved repeats; "
          f"reproduce: python -m sampler_uvm.benches.bench_model --count {args.count} "
          f"--repeats {args.repeats} --seed {args.seed}", flush=True)
    req = stimulus.sampler_requests(np.random.default_rng(args.seed), args.count)
    u0, u1 = model.scrambled_sobol(req["sample_index"], req["pixel_id"])
    u0_f, u1_f = fixed_point.from_u32(u0), fixed_point.from_u32(u1)
    alpha_f, wi_f = fixed_point.from_q31(req["alpha"]), fixed_point.from_q31(req["wi"])

    def sample_with(implementation, config: model.SamplerConfig) -> Callable[[], object]:
        return lambda: implementation.sample(req["sample_index"], req["pixel_id"], req["alpha"],
                                             req["wi"], config)

    contenders: dict[str, tuple[Callable[[], object], int]] = {}
    for name, config in model.CONFIGS.items():
        contenders[f"numpy model {name}"] = (sample_with(model, config), args.count)
        contenders[f"compiled model {name}"] = (sample_with(compiled_model, config), args.count)
    contenders["float64 golden vndf_caps"] = (
        lambda: golden.vndf_caps(u0_f, u1_f, alpha_f, wi_f), args.count)
    with np.errstate(all="ignore"):
        timings, outputs = timing.interleaved(contenders, args.repeats)
    for name in model.CONFIGS:
        for expected, got in zip(outputs[f"numpy model {name}"],
                                 outputs[f"compiled model {name}"], strict=True):
            if not np.array_equal(expected, got):
                raise SystemExit(f"the compiled model {name} differs from the numpy model on "
                                 f"these requests; reproduce: python -m pytest "
                                 f"tests/test_compiled_model.py --sampler-seed {args.seed}")
    timing.print_rates(timings, BASELINE, TARGET_RATE)
    print(f"target: compiled model >= {TARGET_RATE:.0e} samples/s on one core")
    golden_name = "float64 golden vndf_caps"
    measured = [figures.rate_figure(f"compiled model {name}", timings[f"compiled model {name}"],
                                    f"numpy model {name}", timings[f"numpy model {name}"],
                                    TARGET_RATE) for name in model.CONFIGS]
    measured += [figures.rate_figure(f"numpy model {name}", timings[f"numpy model {name}"],
                                     golden_name, timings[golden_name])
                 for name in model.CONFIGS]
    figures.record("bench_model", measured, f"python -m sampler_uvm.benches.bench_model --count "
                                            f"{args.count} --repeats {args.repeats} --seed "
                                            f"{args.seed}")


if __name__ == "__main__":
    main()
