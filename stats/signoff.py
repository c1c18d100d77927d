"""Sign-off of the front's best configurations on a grid of roughness and views, not one point:
at every (alpha, view) cell the chi-square of the VNDF accepted at the grid's Sidak threshold,
no impossible sample (below the horizon or behind the view, stats/support.py), and each output
component's bias against the float64 caps method at the same u within the paper top's target
(stats/bias.py: a front top may be no less accurate than the paper's).

The two configurations are chosen from the recorded measurements, not named here: the one the
advisor names for most scenes (the sweep table's advice), and the most accurate one under the
paper top's 80 DSP48E1 budget that emits no impossible sample on the sweep's support grid
(smallest bias reach, then latest N*). Each cell's requests are
random sample indices and pixels, so every sample has its own scramble and the samples are
independent as the chi-square assumes; they go through the bit-exact compiled model (the RTL's
answers bit for bit) and the scrambled Sobol point of each gives the reference's u.

    python -m sampler_uvm.stats.signoff [--configs NAME ...] [--requests 10000000] [--seed 1]

A configuration's name with _guard appended is that configuration with the visible guard
(ggx_vndf.v VISIBLE_GUARD).
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import Counter
from dataclasses import dataclass, replace

import numpy as np

from sampler_uvm.dut import fixed_point
from sampler_uvm.dut.model import PAPER_CONFIG, SamplerConfig
from sampler_uvm.flow import arguments, compiled_model
from sampler_uvm.stats import bias, chi2_vndf, golden, stability, support, sweep

ALPHAS = support.GATE_ALPHAS  # the 3 x 3 grid
VIEWS_DEGREES = support.GATE_VIEWS_DEGREES
SIGNIFICANCE = 0.01  # of the whole grid, Sidak-corrected per cell
DSP_BUDGET = 80  # the paper top's xc7 DSP48E1 budget (flow/synth.py TOP_TARGETS)
BIAS_TARGET = bias.TARGETS[PAPER_CONFIG.name]
SIGNOFF_REQUESTS = 10**7  # per cell


@dataclass(frozen=True)
class Cell:
    config: str
    alpha: float
    view_degrees: float
    requests: int
    p_value: float
    zero_cell_hits: int
    impossible: int
    bias_reach: float  # max over components of |mean error| + its 99% half-width

    def passes(self, threshold: float) -> bool:
        return (self.p_value >= threshold and not self.zero_cell_hits and not self.impossible
                and self.bias_reach <= BIAS_TARGET)


def front_picks(table: dict) -> dict[str, str]:
    """{why: configuration} for the advisor's most named and the most accurate under budget
    among the configurations that emit no impossible sample on the sweep's support grid."""
    advised = Counter(advice["advised"] for advice in table["advice"].values()
                      if advice.get("advised"))
    if not advised:
        raise LookupError("the sweep table holds no scene advice (nox -s advise)")
    rows = [r for r in sweep.rows(table) if r["DSP48E1"] is not None
            and r["bias_worst"] is not None and r["DSP48E1"] < DSP_BUDGET
            and r["impossible"] == 0]
    if not rows:
        raise LookupError(f"no current sweep row under {DSP_BUDGET} DSP48E1 without impossible "
                          "samples (nox -s sweep)")
    accurate = min(rows, key=lambda r: (r["bias_worst"], -sweep.detect_rank(r)))
    return {"the advisor's pick for most scenes": advised.most_common(1)[0][0],
            f"the most accurate under {DSP_BUDGET} DSP48E1": accurate["config"]}


def measure_cell(config: SamplerConfig, alpha: float, view_degrees: float, requests: int,
                 seed: int) -> Cell:
    rng = np.random.default_rng([seed, int(alpha * 1e6), int(view_degrees * 1e3)])
    sample_index = rng.integers(0, 1 << 32, requests, dtype=np.uint64)
    pixel_id = rng.integers(0, 1 << 32, requests, dtype=np.uint64)
    alpha_q31 = int(fixed_point.q31(alpha))
    wi_q31 = fixed_point.q31(stability.view(view_degrees))  # the maps' azimuth: general position
    h_q31, error = compiled_model.sample(sample_index, pixel_id,
                                         np.full(requests, alpha_q31, dtype=np.int64),
                                         np.broadcast_to(wi_q31, (requests, 3)), config)
    if error.any():
        raise ValueError(f"{config.name}: {int(error.sum())} error responses at alpha {alpha}, "
                         f"view {view_degrees} deg: the grid holds only valid requests")
    alpha_float, wi = float(fixed_point.from_q31(alpha_q31)), fixed_point.from_q31(wi_q31)
    h = fixed_point.from_q31(h_q31)
    chi2 = chi2_vndf.chi2_test(h, alpha_float, wi)
    below, behind, _ = support.impossible_samples(h_q31, wi_q31)
    u0, u1 = compiled_model.scrambled_sobol(sample_index, pixel_id)
    deviation = h - golden.vndf_caps(fixed_point.from_u32(u0), fixed_point.from_u32(u1),
                                     alpha_float, np.broadcast_to(wi, (requests, 3)))
    half_width = bias.Z_99 * deviation.std(axis=0) / np.sqrt(requests)
    reach = float(np.max(np.abs(deviation.mean(axis=0)) + half_width))
    return Cell(config.name, alpha, view_degrees, requests, chi2.p_value, chi2.zero_cell_hits,
                int((below | behind).sum()), reach)


def signoff(configs: list[SamplerConfig], requests: int, seed: int, progress: bool = False
            ) -> list[Cell]:
    cells = []
    started = time.perf_counter()
    grid = [(alpha, view) for alpha in ALPHAS for view in VIEWS_DEGREES]
    for config in configs:
        for done, (alpha, view) in enumerate(grid, 1):
            cells.append(measure_cell(config, alpha, view, requests, seed))
            if progress:
                print(f"  {config.name}: cell {done} of {len(grid)} "
                      f"({time.perf_counter() - started:.0f} s)", file=sys.stderr, flush=True)
    return cells


def threshold() -> float:
    return chi2_vndf.sidak(SIGNIFICANCE, len(ALPHAS) * len(VIEWS_DEGREES))


def table(cells: list[Cell]) -> str:
    limit = threshold()
    lines = [f"{'config':<22}{'alpha':>6}{'view':>6}{'requests':>10}{'p':>10}{'zero-cell':>10}"
             f"{'impossible':>11}{'bias reach':>12}  signed off"]
    for c in cells:
        lines.append(f"{c.config:<22}{c.alpha:>6g}{c.view_degrees:>6g}{c.requests:>10}"
                     f"{c.p_value:>10.2e}{c.zero_cell_hits:>10}{c.impossible:>11}"
                     f"{c.bias_reach:>12.2e}  {'yes' if c.passes(limit) else 'NO'}")
    return "\n".join(lines)


def configurations() -> dict[str, SamplerConfig]:
    """The configurations the sign-off takes by name: the sweep's, and each with the visible
    guard (its name ending _guard)."""
    return {c.name: c for config in sweep.CONFIGS
            for c in (config, replace(config, visible_guard=True))}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    by_name = configurations()
    parser.add_argument("--configs", nargs="+", choices=list(by_name),
                        help="default: the front's two picks from the recorded measurements")
    parser.add_argument("--requests", type=arguments.positive, default=SIGNOFF_REQUESTS,
                        help="per cell")
    parser.add_argument("--seed", type=arguments.seed, default=1)
    args = parser.parse_args(argv)
    chosen = args.configs
    if not chosen:
        try:
            picks = front_picks(sweep.load_table())
        except LookupError as error:
            print(f"signoff: {error}", file=sys.stderr)
            return 2
        chosen = list(dict.fromkeys(picks.values()))
        for why, name in picks.items():
            print(f"{why}: {name}")
    print(f"sign-off on alpha {ALPHAS} x view {VIEWS_DEGREES} deg, {args.requests} requests a "
          f"cell, seed {args.seed}: chi-square p >= {threshold():.2e} (Sidak of "
          f"{SIGNIFICANCE} over the grid), no impossible sample, bias reach <= {BIAS_TARGET:g};"
          f" reproduce: python -m sampler_uvm.stats.signoff --configs {' '.join(chosen)} "
          f"--requests {args.requests} --seed {args.seed}", flush=True)
    cells = signoff([by_name[name] for name in chosen], args.requests, args.seed, progress=True)
    print(table(cells))
    limit = threshold()
    failed = sorted({c.config for c in cells if not c.passes(limit)})
    for name in chosen:
        print(f"{name}: {'NOT signed off' if name in failed else 'signed off'}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
