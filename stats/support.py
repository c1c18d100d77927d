"""Impossible samples: half-vectors the VNDF gives no density, which the datapath must never
emit. D_wi(h) is G1(wi) max(0, wi . h) D(h) / wi_z, so a half-vector below the horizon
(h_z < 0, where D is 0) or behind the view's terminator (wi . h < 0) is wrong at any sample
count, however well a chi-square on coarse cells accepts the rest.

Each cell of a grid is one (alpha, view angle) pair, the view at the stability maps' azimuth
(general position), sampled through the whole pipeline as a renderer streams it: the bit-exact
compiled model (flow/compiled_model.py) on sample indices 0..n/64-1 of 64 random pixels, so the
points are the hardware's own scrambled Sobol points. The sign of wi . h is taken exactly, on
the Q1.31 integers. Where a configuration emits impossible samples, the table says how many,
how deep (the most negative wi . h) and where in u: the smallest u1 of any of them, since the
cause is the cancellation of h = c + wi_std as u1 -> 1 (ALGORITHMS.md 4), where the cap's point c
nears -wi_std and h's direction is its rounding error.

    python -m sampler_uvm.stats.support [--configs paper high_precision] [--full]
                                        [--requests 4194304] [--seed 1] [--json FILE]

The configuration sweep records every configuration's support on the full grid
(stats/sweep.py), and judges the front and the advice by it.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from sampler_uvm.dut import fixed_point
from sampler_uvm.dut.model import CONFIGS as NAMED_CONFIGS
from sampler_uvm.dut.model import SamplerConfig
from sampler_uvm.flow import arguments, compiled_model
from sampler_uvm.stats import stability

PIXELS = 64  # pixels a cell's requests are spread over, sample indices 0.. in each
# the grid (where the chi-square at 10^7 first put samples in empty cells), and a wider
# one for the full run
GATE_ALPHAS = (0.1, 0.3, 0.7)
GATE_VIEWS_DEGREES = (15.0, 60.0, 85.0)
FULL_ALPHAS = (0.01, 0.05, 0.1, 0.3, 0.7, 1.0)
FULL_VIEWS_DEGREES = (0.0, 15.0, 45.0, 60.0, 75.0, 85.0, 89.0)
ONE = 1 << 31  # Q1.31's 1


@dataclass(frozen=True)
class Cell:
    """One configuration at one (alpha, view): requests sampled, impossible samples among them
    and, where there are any, the deepest (most negative wi . h) and the smallest u1 of one."""

    config: str
    alpha: float
    view_degrees: float
    requests: int
    below_horizon: int
    behind_view: int
    impossible: int  # either or both, each sample once
    deepest: float | None
    smallest_u1: float | None


def impossible_samples(h_q31: np.ndarray, wi_q31: np.ndarray) -> tuple[np.ndarray, np.ndarray,
                                                                        np.ndarray]:
    """(below the horizon, behind the view, wi . h in Q2.62) per sample, exact: the products
    of two Q1.31 components and the partial sums of unit vectors' products stay inside int64
    (Cauchy-Schwarz: |a . b| <= |a| |b| < 2 for vectors of norm below sqrt 2)."""
    h = np.asarray(h_q31, dtype=np.int64)
    wi = np.broadcast_to(np.asarray(wi_q31, dtype=np.int64), h.shape)
    for name, vector in (("h", h), ("wi", wi)):
        squares = (vector.astype(np.float64) / ONE) ** 2
        if (squares.sum(axis=1) >= 2).any():
            raise ValueError(f"{name} holds a vector of norm sqrt(2) or more: not a direction "
                             "in Q1.31 (its dot product could leave int64)")
    dot = h[:, 0] * wi[:, 0] + h[:, 1] * wi[:, 1] + h[:, 2] * wi[:, 2]
    return h[:, 2] < 0, dot < 0, dot


def cell_requests(alpha: float, view_degrees: float, requests: int, seed: int
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(sample_index, pixel_id, alpha_q31, wi_q31 (3,)) of a cell's requests: PIXELS random
    pixels (drawn from the seed and the cell), sample indices 0.. in each."""
    rng = np.random.default_rng([seed, int(alpha * 1e6), int(view_degrees * 1e3)])
    per_pixel = -(-requests // PIXELS)
    pixel_id = np.repeat(rng.integers(0, 1 << 32, PIXELS, dtype=np.uint64), per_pixel)[:requests]
    sample_index = np.tile(np.arange(per_pixel, dtype=np.uint64), PIXELS)[:requests]
    return (sample_index, pixel_id, fixed_point.q31(np.full(requests, alpha)),
            fixed_point.q31(stability.view(view_degrees)))


def cell_samples(config: SamplerConfig, alpha: float, view_degrees: float, requests: int,
                 seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(sample_index, pixel_id, wi_q31, h_q31, error) of a cell through the compiled model."""
    sample_index, pixel_id, alpha_q31, wi_q31 = cell_requests(alpha, view_degrees, requests, seed)
    h_q31, error = compiled_model.sample(sample_index, pixel_id, alpha_q31,
                                         np.broadcast_to(wi_q31, (requests, 3)), config)
    return sample_index, pixel_id, wi_q31, h_q31, error


def measure_cell(config: SamplerConfig, name: str, alpha: float, view_degrees: float,
                 requests: int, seed: int) -> Cell:
    sample_index, pixel_id, wi_q31, h_q31, error = cell_samples(config, alpha, view_degrees,
                                                                requests, seed)
    if error.any():
        raise ValueError(f"{name}: {int(error.sum())} error responses at alpha {alpha}, view "
                         f"{view_degrees} deg: the grid holds only valid requests")
    below, behind, dot = impossible_samples(h_q31, wi_q31)
    bad = below | behind
    deepest = smallest_u1 = None
    if bad.any():
        deepest = float(dot[bad].min()) / ONE / ONE
        _, u1 = compiled_model.scrambled_sobol(sample_index[bad], pixel_id[bad])
        smallest_u1 = float(u1.min()) / 2.0**32
    return Cell(name, alpha, view_degrees, requests, int(below.sum()), int(behind.sum()),
                int(bad.sum()), deepest, smallest_u1)


def support_table(configs: dict[str, SamplerConfig], alphas: tuple[float, ...],
                  views_degrees: tuple[float, ...], requests: int, seed: int,
                  progress: bool = False) -> list[Cell]:
    cells = []
    started = time.perf_counter()
    for done, (name, config) in enumerate(configs.items(), 1):
        cells += [measure_cell(config, name, alpha, view, requests, seed)
                  for alpha in alphas for view in views_degrees]
        if progress:
            print(f"[{done}/{len(configs)}] {name}: "
                  f"{sum(c.impossible for c in cells if c.config == name)} impossible samples "
                  f"({time.perf_counter() - started:.0f} s)", flush=True)
    return cells


def summary(cells: list[Cell]) -> list[str]:
    """One line per configuration: clean, or where its impossible samples are."""
    lines = []
    for name in dict.fromkeys(c.config for c in cells):
        own = [c for c in cells if c.config == name]
        failing = [c for c in own if c.impossible]
        requests = sum(c.requests for c in own)
        if not failing:
            lines.append(f"{name}: no impossible sample in {requests} ({len(own)} cells)")
            continue
        worst = min(failing, key=lambda c: c.deepest or 0.0)
        where = ", ".join(f"alpha {c.alpha:g} view {c.view_degrees:g} deg" for c in failing)
        lines.append(
            f"{name}: {sum(c.impossible for c in failing)} impossible samples in {requests} "
            f"({sum(c.below_horizon for c in failing)} below the horizon), in {len(failing)} of "
            f"{len(own)} cells ({where}); deepest wi.h {worst.deepest:.2e} at alpha "
            f"{worst.alpha:g} view {worst.view_degrees:g} deg; every one at u1 >= "
            f"{min(c.smallest_u1 or 1.0 for c in failing):.6f}")
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--configs", nargs="+", choices=sorted(NAMED_CONFIGS),
                        default=sorted(NAMED_CONFIGS))
    parser.add_argument("--full", action="store_true",
                        help="the full grid (the sweep's) rather than the sign-off's 3 x 3")
    parser.add_argument("--requests", type=arguments.positive, default=1 << 22, help="per cell")
    parser.add_argument("--seed", type=arguments.seed, default=1)
    parser.add_argument("--json", type=Path, help="write the cells here")
    args = parser.parse_args(argv)
    configs = {name: NAMED_CONFIGS[name] for name in args.configs}
    alphas, views = ((FULL_ALPHAS, FULL_VIEWS_DEGREES) if args.full
                     else (GATE_ALPHAS, GATE_VIEWS_DEGREES))
    print(f"seed {args.seed}; {len(configs)} configuration(s) x {len(alphas)} x {len(views)} "
          f"cells x {args.requests} requests")
    cells = support_table(configs, alphas, views, args.requests, args.seed, progress=True)
    for line in summary(cells):
        print(line)
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({"seed": args.seed, "requests": args.requests,
                                         "cells": [asdict(c) for c in cells]}, indent=1))
        print(f"cells: {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
