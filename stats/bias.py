"""Mean signed error (bias) of each output component of ggx_vndf against the float64 caps method,
with its 99% interval, over random requests.

Noise averages out under Monte Carlo and bias does not: a renderer that sums N samples keeps a
systematic error whole while the random part shrinks as N^-1/2. So the datapath's narrowed
multiplies round half up, and this is the measure that would show a truncation left in (half an
LSB of a narrow operand, about 4e-6 at MUL_NARROW = 18, on every sample).

Requests: u0, u1 uniform; alpha log-uniform in [0.01, 1); views uniform in solid angle from the
normal to 89 degrees. The samples come from the bit-exact model (dut/model.py), which equals the
RTL bit for bit; views exactly along -z, where the reference is undefined, cannot occur here.

    python -m sampler_uvm.stats.bias --count 10000000 --config paper high_precision
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass

import numpy as np

from sampler_uvm.dut import fixed_point, model
from sampler_uvm.dut.model import SamplerConfig
from sampler_uvm.stats import golden

Z_99 = 2.5758293035489  # two-sided 99% normal quantile
CHUNK = 1 << 20
# |bias| + its 99% interval at 10^7 requests may not exceed these (the issue on fitting the
# board: no loss against the datapath before narrowing, which measured 6.6e-7 and 1.3e-8); the
# signed-off configuration has the high-precision table and cap, and its guard moves a mean by
# about 1.4 / N for each answer it replaces, a few in 10^6 (stats/signoff.py holds each cell of
# its grid to 2e-6); the advised one has the paper's table, held to the paper's target
TARGETS = {model.PAPER_CONFIG.name: 2e-6, model.HIGH_PRECISION_CONFIG.name: 1e-7,
           model.SIGNED_OFF_CONFIG.name: 1e-7, model.ADVISED_CONFIG.name: 2e-6}
COMPONENTS = ("m_x", "m_y", "m_z")


@dataclass(frozen=True)
class Bias:
    config: SamplerConfig
    count: int
    mean: np.ndarray  # (3,) mean of m_rtl - m_float64 per component
    half_width: np.ndarray  # (3,) 99% interval half-width of each mean

    @property
    def worst(self) -> float:
        """max over components of |mean| + half-width: how far the bias may reach."""
        return float(np.max(np.abs(self.mean) + self.half_width))


def bias_requests(rng: np.random.Generator, n: int) -> dict[str, np.ndarray]:
    theta = np.arccos(rng.uniform(np.cos(np.radians(89.0)), 1.0, n))
    phi = rng.uniform(0.0, 2.0 * np.pi, n)
    return {"u0": rng.integers(0, 1 << 32, n, dtype=np.uint64),
            "u1": rng.integers(0, 1 << 32, n, dtype=np.uint64),
            "alpha": fixed_point.q31(np.exp(rng.uniform(np.log(0.01), 0.0, n))),
            "wi": fixed_point.q31(fixed_point.direction(theta, phi))}


def measure(config: SamplerConfig, count: int, seed: int, progress: bool = False) -> Bias:
    """Bias of config's datapath over count requests drawn from seed, in chunks of 2^20."""
    rng = np.random.default_rng(seed)
    total = np.zeros(3)
    total_sq = np.zeros(3)
    done = 0
    start = time.monotonic()
    while done < count:
        req = bias_requests(rng, min(CHUNK, count - done))
        m = model.ggx_vndf(req["u0"], req["u1"], req["alpha"], req["wi"], config)
        reference = golden.vndf_caps(fixed_point.from_u32(req["u0"]),
                                     fixed_point.from_u32(req["u1"]),
                                     fixed_point.from_q31(req["alpha"]),
                                     fixed_point.from_q31(req["wi"]))
        error = fixed_point.from_q31(m) - reference
        total += error.sum(axis=0)
        total_sq += (error * error).sum(axis=0)
        done += len(error)
        if progress:
            rate = done / max(time.monotonic() - start, 1e-9)
            print(f"  {config.name}: {done} of {count} requests, {rate:.3g}/s, ETA "
                  f"{(count - done) / rate:.0f} s", file=sys.stderr, flush=True)
    mean = total / done
    variance = np.maximum(total_sq / done - mean * mean, 0.0)
    return Bias(config, done, mean, Z_99 * np.sqrt(variance / done))


def table(results: list[Bias]) -> str:
    lines = [f"{'config':<28}{'requests':>10}  {'component':<10}{'mean':>12}{'99% +-':>11}"
             f"{'|mean|+int':>12}{'target':>9}  met"]
    for result in results:
        target = TARGETS.get(result.config.name)
        for axis, name in enumerate(COMPONENTS):
            reach = abs(result.mean[axis]) + result.half_width[axis]
            met = "-" if target is None else "yes" if reach <= target else "NO"
            lines.append(f"{result.config.name:<28}{result.count:>10}  {name:<10}"
                         f"{result.mean[axis]:>12.3e}{result.half_width[axis]:>11.2e}"
                         f"{reach:>12.3e}{target if target else float('nan'):>9.0e}  {met}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--count", type=int, default=10_000_000)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--config", nargs="*", default=list(model.CONFIGS),
                        choices=list(model.CONFIGS))
    args = parser.parse_args(argv)
    print(f"bias of ggx_vndf against float64 caps (targets hold at 10^7 requests), seed "
          f"{args.seed}; reproduce: python -m "
          f"sampler_uvm.stats.bias --count {args.count} --seed {args.seed} --config "
          f"{' '.join(args.config)}", flush=True)
    results = [measure(model.CONFIGS[name], args.count, args.seed, progress=True)
               for name in args.config]
    print(table(results))
    missed = [r.config.name for r in results
              if r.config.name in TARGETS and r.worst > TARGETS[r.config.name]]
    if missed:
        print(f"target missed: {', '.join(missed)}")
    return 1 if missed else 0


if __name__ == "__main__":
    raise SystemExit(main())
