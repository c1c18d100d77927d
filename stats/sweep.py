"""The configuration sweep: every hardware configuration's cost and accuracy in one row, the
Pareto front over them, and which configuration to build for which sample budget.

    python -m sampler_uvm.stats.sweep [--configs NAME ...] [--no-cost] [--no-accuracy] [--jobs N]
    python -m sampler_uvm.stats.sweep --table          # the committed rows, no run

Cost is ggx_vndf's, synthesised per configuration (flow/synth.py's flow, one nextpnr seed): it is
the only block the parameters change, and it holds every multiplier of the top (the Sobol
generator, the scrambler, the seed hash and the AXI-Stream shells are the same in every
configuration; their figures are synth's own rows). Throughput is its Fmax x 1 sample per clock.

Accuracy, from the bit-exact model (it equals the RTL bit for bit, dut/model.py):
- the angle to the float64 caps method (median, p99.9, max) and the mean signed error of each
  component with its 99% interval, over random requests (stats/bias.py's distribution);
- the largest samples per pixel the pulled-back discrepancy test accepts (stats/config_sweep.py);
- the chi-square detectability N*: the smallest N, doubling, at which the VNDF chi-square
  rejects the configuration's samples at one fixed (alpha, view). The float64 golden runs on the
  same uniforms and is tested at every N too, because the cell quadrature's own bias grows with
  N: an N* is believed only where the golden is accepted at that N.
- the grid N*: the same doubling in each cell of a 3 x 3 grid of roughness and views (the
  sign-off's), through the compiled model, each cell only as far as the golden is accepted
  there; the front and the budgets rank by the earlier of the point's and the grid's N*.
- the support: impossible samples (half-vectors the VNDF gives no density, stats/support.py)
  on its full grid of roughness and views, through the compiled model; a failure at any N, so a
  configuration that emits one is never a budget's pick nor a scene's (stats/advise.py). With
  the visible guard none behind the view is proven, not only unseen (dut/model.py).

Every row is cached in measurements/sweep_table.json under a key: the cost's is synth's key (the
RTL, the parameters, the flow), the accuracy's a hash of the model's and the measures' sources and
sizes, the support's and the grid N*'s a hash of the compiled model's and the measure's sources
and its grid. A rerun measures only what changed, and a fresh clone's report shows the committed
rows.
"""

from __future__ import annotations

import argparse
import csv
import fcntl
import hashlib
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sampler_uvm.dut import fixed_point, model, roms
from sampler_uvm.dut.model import (
    ADVISED_CONFIG,
    HIGH_PRECISION_CONFIG,
    PAPER_CONFIG,
    SIGNED_OFF_CONFIG,
    SamplerConfig,
)
from sampler_uvm.flow import arguments, compiled_model, synth, toolchain
from sampler_uvm.stats import (
    bias,
    chi2_vndf,
    config_sweep,
    golden,
    sample_discrepancy,
    scenes,
    stability,
    support,
)

TABLE_FILE = toolchain.MEASUREMENTS_DIR / "sweep_table.json"
CHUNK = 1 << 20
# LUT_BITS x INTERP x NR_ITERS at the default widths, then the widths: the narrower wide operand
# and the wide cap lengths, on the configurations that would take them; last the visible guard:
# the signed-off top's, and the guarded forms of the cheap configurations the scenes were
# advised before the support was judged (every configuration without the guard emits
# impossible samples on the support grid, so only guarded ones can be advised)
CONFIGS = [SamplerConfig(lut_bits, interp, nr_iters) for lut_bits in (8, 10, 12)
           for interp in (0, 1) for nr_iters in (1, 2, 3)] + [
    SamplerConfig(10, 0, 3, mul_wide=22),
    SamplerConfig(8, 1, 2, mul_wide=22),
    SamplerConfig(12, 1, 3, mul_wide=22),
    SamplerConfig(10, 0, 3, cap_width=25),
    SamplerConfig(12, 1, 2, cap_width=25),
    HIGH_PRECISION_CONFIG,
    SIGNED_OFF_CONFIG,
    ADVISED_CONFIG,
    SamplerConfig(12, 0, 1, visible_guard=True),
]


@dataclass(frozen=True)
class Sizes:
    """How much each accuracy measure samples; part of the accuracy key."""

    requests: int = 1 << 20  # angle error and bias
    seed: int = 1
    spp_sizes: tuple[int, ...] = tuple(1 << k for k in range(6, 17, 2))  # pulled-back test
    spp_pixels: int = 32
    detect_log2: tuple[int, ...] = tuple(range(10, 28))  # N* doubling: 2^10 .. 2^27 (1.3e8)


FULL = Sizes()
# The chi-square point of N*: glossy and oblique, where the view's stretch and the azimuth table
# both shape the histogram, and where the golden stays accepted to 2^27 (measured).
DETECT_ALPHA, DETECT_VIEW_DEG = 0.05, 60.0
# Family-wise levels: the pulled-back test's over the sizes (as tests/test_config_sweep.py), the
# chi-square's over the doublings, so a correct configuration gets an N* 1 time in 100.
SPP_REJECT = 0.01
DETECT_SIGNIFICANCE = 0.01
# Bump when this module's measures change (angle_and_bias, largest_spp, detectability,
# measure_accuracy): every cached accuracy row is redone. The modules they call are hashed.
ACCURACY_VERSION = 1
# the sources every accuracy figure is computed by
_ACCURACY_SOURCES = (model.__file__, fixed_point.__file__, golden.__file__,
                     chi2_vndf.__file__, bias.__file__, config_sweep.__file__,
                     sample_discrepancy.__file__)


def _row_key(sources: tuple[str | Path, ...], config: SamplerConfig | None,
             settings: dict) -> str:
    """sha256 over the sources' names and text, the ROM images config reads (not the
    generator's text) and the measure's settings: a row's key."""
    digest = hashlib.sha256()
    for source in sources:
        path = Path(source)
        digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    if config is not None:
        digest.update(roms.images_digest(config.lut_bits, config.interp))
    digest.update(json.dumps(settings, sort_keys=True).encode())
    return digest.hexdigest()[:16]


def accuracy_key(config: SamplerConfig | None, sizes: Sizes) -> str:
    """The key of a configuration's accuracy row (None: of the golden's chi-square p-values)."""
    return _row_key(_ACCURACY_SOURCES, config,
                    {"config": config.parameters if config else "float64 golden",
                     "sizes": sizes.__dict__,
                     "detect": [DETECT_ALPHA, DETECT_VIEW_DEG, DETECT_SIGNIFICANCE],
                     "spp_reject": SPP_REJECT, "version": ACCURACY_VERSION})


# The support's grid is support.py's full one (6 roughness x 7 views), 2^20 requests a cell:
# about 6 s a configuration; every unguarded configuration of the sweep shows impossible samples
# at this size (measured: 6 to 522 in 44 million)
SUPPORT_REQUESTS = 1 << 20
SUPPORT_SEED = 1
_SUPPORT_SOURCES = (model.__file__, fixed_point.__file__, compiled_model.__file__,
                    compiled_model.KERNEL, stability.__file__, support.__file__)


def support_key(config: SamplerConfig) -> str:
    """The key of a configuration's support row."""
    return _row_key(_SUPPORT_SOURCES, config,
                    {"config": config.parameters, "requests": SUPPORT_REQUESTS,
                     "seed": SUPPORT_SEED, "alphas": support.FULL_ALPHAS,
                     "views_degrees": support.FULL_VIEWS_DEGREES})


# N* on a grid beside the point's: the sign-off's 3 x 3 cells (support.GATE_ALPHAS x
# GATE_VIEWS_DEGREES), each doubling over FULL.detect_log2 through the compiled model (the model's
# bits at about 5x its speed) at a Sidak level over every cell and doubling, so a correct
# configuration gets a grid N* 1 time in 100. Cell k draws its uniforms from seed FULL.seed + k,
# the golden the same ones; a cell's doubling ends where the golden is first rejected there
# (the cell quadrature's bias, not the configuration's), so every grid N* is believed.
GRID_ALPHAS = support.GATE_ALPHAS
GRID_VIEWS_DEGREES = support.GATE_VIEWS_DEGREES
GRID_VERSION = 1  # bump when detect_grid's measure changes
_GRID_SOURCES = (model.__file__, fixed_point.__file__, compiled_model.__file__,
                 compiled_model.KERNEL, golden.__file__, chi2_vndf.__file__)


def grid_cells() -> list[tuple[float, float]]:
    return [(alpha, view) for alpha in GRID_ALPHAS for view in GRID_VIEWS_DEGREES]


def grid_level() -> float:
    """The per-test level of the grid's chi-squares: every cell's every doubling in one family."""
    return chi2_vndf.sidak(DETECT_SIGNIFICANCE, len(grid_cells()) * len(FULL.detect_log2))


def grid_key(config: SamplerConfig | None) -> str:
    """The key of a configuration's grid N* row (None: of the golden's grid)."""
    return _row_key(_GRID_SOURCES, config,
                    {"config": config.parameters if config else "float64 golden",
                     "cells": grid_cells(), "log2": FULL.detect_log2, "seed": FULL.seed,
                     "significance": DETECT_SIGNIFICANCE, "version": GRID_VERSION})


def _grid_cell(config: SamplerConfig | None, index: int, log2_sizes: tuple[int, ...]) -> dict:
    """The chi-square doubling in grid cell `index` of config (None: the golden)."""
    alpha, view = grid_cells()[index]
    sample = (scenes.golden_sample if config is None
              else scenes.config_sample(config, compiled=True))
    name = "float64 golden" if config is None else config.name
    return detectability(sample, log2_sizes, FULL.seed + index, alpha, view, level=grid_level(),
                         label=f"{name} at {alpha:g}/{view:g} deg")


def _grid_cells(config: SamplerConfig | None, sizes: list[tuple[int, ...]], jobs: int
                ) -> list[dict]:
    """Every cell's doubling over its sizes, `jobs` cells at once (processes: the compiled
    model and the histogram each hold a core)."""
    if jobs == 1:
        return [_grid_cell(config, index, log2) for index, log2 in enumerate(sizes)]
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        return list(pool.map(_grid_cell, [config] * len(sizes), range(len(sizes)), sizes))


def measure_golden_grid(jobs: int = 1) -> dict:
    """The golden's chi-square in every grid cell, doubling until it is first rejected: each
    cell's reach, the largest N where the test still accepts the float64 method."""
    started, cells = time.monotonic(), []
    found = _grid_cells(None, [FULL.detect_log2] * len(grid_cells()), jobs)
    for (alpha, view), cell in zip(grid_cells(), found, strict=True):
        tested = [int(n) for n in cell["p_values"] if int(n) != cell["n_star"]]
        cells.append({"alpha": alpha, "view_deg": view, "p_values": cell["p_values"],
                      "reach": max(tested, default=None)})
        _progress(f"  golden at alpha {alpha}, view {view:g} deg: accepted to N = "
                  f"{cells[-1]['reach']}")
    return {"key": grid_key(None), "cells": cells, "seconds": round(time.monotonic() - started)}


def measure_detect_grid(config: SamplerConfig, golden_grid: dict, jobs: int = 1) -> dict:
    """config's N* in every grid cell within the golden's reach there, and the grid's N*: the
    smallest over the cells, with the cell that gives it (None: no cell rejects)."""
    started = time.monotonic()
    reaches = [cell["reach"] or 0 for cell in golden_grid["cells"]]
    sizes = [tuple(k for k in FULL.detect_log2 if 1 << k <= reach) for reach in reaches]
    found = _grid_cells(config, sizes, jobs)
    cells = [{"alpha": alpha, "view_deg": view, "n_star": cell["n_star"], "reach": reach,
              "p_values": cell["p_values"]}
             for (alpha, view), cell, reach in zip(grid_cells(), found, reaches, strict=True)]
    detected = [c for c in cells if c["n_star"] is not None]
    first = min(detected, key=lambda c: c["n_star"], default=None)
    return {"key": grid_key(config), "cells": cells,
            "n_star": first["n_star"] if first else None,
            "n_star_at": [first["alpha"], first["view_deg"]] if first else None,
            "reach": min(reaches), "level": grid_level(),
            "seconds": round(time.monotonic() - started)}


def measure_support(config: SamplerConfig) -> dict:
    """A configuration's impossible samples on the support grid: how many, of which kind, in
    which cells (alpha, view degrees, count) and the deepest wi . h."""
    started = time.monotonic()
    cells = support.support_table({config.name: config}, support.FULL_ALPHAS,
                                  support.FULL_VIEWS_DEGREES, SUPPORT_REQUESTS, SUPPORT_SEED)
    failing = [c for c in cells if c.impossible]
    return {"key": support_key(config), "requests": sum(c.requests for c in cells),
            "cells": len(cells), "impossible": sum(c.impossible for c in cells),
            "below_horizon": sum(c.below_horizon for c in cells),
            "behind_view": sum(c.behind_view for c in cells),
            "failing_cells": [[c.alpha, c.view_degrees, c.impossible] for c in failing],
            "deepest": min((c.deepest for c in failing if c.deepest is not None), default=None),
            "seconds": round(time.monotonic() - started)}


def cost_block(config: SamplerConfig) -> synth.Block:
    return synth.Block(f"ggx_vndf_{config.name}", "ggx_vndf", config.parameters, config,
                       seeds=(1,))


def _progress(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


def angle_and_bias(config: SamplerConfig, requests: int, seed: int) -> dict:
    """Angle error against the float64 caps method and the mean signed error per component with
    its 99% interval, over `requests` random requests drawn from seed."""
    rng = np.random.default_rng(seed)
    angles, total, total_sq, done = [], np.zeros(3), np.zeros(3), 0
    while done < requests:
        req = bias.bias_requests(rng, min(CHUNK, requests - done))
        m = fixed_point.from_q31(model.ggx_vndf(req["u0"], req["u1"], req["alpha"], req["wi"],
                                                config))
        reference = golden.vndf_caps(fixed_point.from_u32(req["u0"]),
                                     fixed_point.from_u32(req["u1"]),
                                     fixed_point.from_q31(req["alpha"]),
                                     fixed_point.from_q31(req["wi"]))
        error = m - reference
        total += error.sum(axis=0)
        total_sq += (error * error).sum(axis=0)
        angles.append(golden.angle_between(m, reference))
        done += len(error)
    angle = np.concatenate(angles)
    mean = total / done
    half_width = bias.Z_99 * np.sqrt(np.maximum(total_sq / done - mean**2, 0.0) / done)
    return {"angle_median_rad": float(np.median(angle)),
            "angle_p999_rad": float(np.quantile(angle, 0.999)),
            "angle_max_rad": float(np.max(angle)),
            "bias": [float(v) for v in mean], "bias_half_width": [float(v) for v in half_width],
            "bias_worst": float(np.max(np.abs(mean) + half_width))}


def largest_spp(config: SamplerConfig, sizes: Sizes) -> dict:
    rng = np.random.default_rng(sizes.seed)
    points = config_sweep.sweep(config, 0.5, 45.0, list(sizes.spp_sizes), sizes.spp_pixels, rng)
    p_values = {point.n: point.result.p_value for point in points}
    level = chi2_vndf.sidak(SPP_REJECT, len(sizes.spp_sizes))
    return {"largest_spp": config_sweep.largest_accepted(p_values, level),
            "spp_p_values": {str(n): p for n, p in p_values.items()}}


def _uniforms(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    return (rng.integers(0, 1 << 32, n, dtype=np.uint64),
            rng.integers(0, 1 << 32, n, dtype=np.uint64))


def detectability(sample, log2_sizes: tuple[int, ...], seed: int, alpha: float = DETECT_ALPHA,
                  view_deg: float = DETECT_VIEW_DEG, stop_at_rejection: bool = True,
                  label: str = "", level: float | None = None) -> dict:
    """The chi-square at N = 2^k for k in log2_sizes, on cumulative iid samples at one (alpha,
    view): `sample(u0_u32, u1_u32, alpha_q31, wi_q31)` gives half-vectors as floats (n, 3).
    Returns N* (the first N rejected at the per-test level, by default the family-wise one over
    the sizes; None if none) and every tested N with its p-value; with stop_at_rejection the
    doubling ends at N*."""
    rng = np.random.default_rng(seed)
    alpha_q31 = int(fixed_point.q31(alpha))
    wi_q31 = fixed_point.view_q31(view_deg)
    alpha_value, wi_value = float(fixed_point.from_q31(alpha_q31)), fixed_point.from_q31(wi_q31)
    if level is None:
        level = chi2_vndf.sidak(DETECT_SIGNIFICANCE, len(log2_sizes))
    counts = np.zeros((chi2_vndf.COS_CELLS, chi2_vndf.PHI_CELLS), dtype=np.int64)
    done, tested, n_star = 0, {}, None
    started = time.monotonic()
    for log2 in log2_sizes:
        while done < 1 << log2:
            n = min(CHUNK, (1 << log2) - done)
            u0, u1 = _uniforms(rng, n)
            m = sample(u0, u1, np.full(n, alpha_q31), np.tile(wi_q31, (n, 1)))
            counts += chi2_vndf.histogram(chi2_vndf.to_hemisphere(m, alpha_value))
            done += n
        result = chi2_vndf.chi2_of_counts(counts, alpha_value, wi_value)
        tested[str(done)] = result.p_value if not result.zero_cell_hits else 0.0
        if label and done >= 1 << 22:
            _progress(f"  {label}: N = 2^{log2}, p {tested[str(done)]:.2g} "
                      f"({time.monotonic() - started:.0f} s)")
        if result.rejects(level) and n_star is None:
            n_star = done
            if stop_at_rejection:
                break
    return {"n_star": n_star, "p_values": tested, "level": level}


def measure_accuracy(config: SamplerConfig, sizes: Sizes, golden_p_values: dict[str, float]
                     ) -> dict:
    """Every accuracy figure of one configuration; golden_p_values are the golden's chi-square
    p-values at each N on the same uniforms (detectability(golden_sampler, ...))."""
    started = time.monotonic()
    row = {"key": accuracy_key(config, sizes), **angle_and_bias(config, sizes.requests,
                                                                  sizes.seed)}
    row.update(largest_spp(config, sizes))
    detect = detectability(scenes.config_sample(config), sizes.detect_log2, sizes.seed,
                           label=config.name)
    row["n_star"] = detect["n_star"]
    row["detect_p_values"] = detect["p_values"]
    # the golden's p-value at N*, or at the largest N where the configuration was never
    # rejected; N* is believed where the golden is accepted by the same test at the same N
    largest = 1 << max(sizes.detect_log2)
    row["golden_p_at_n_star"] = golden_p_values.get(str(detect["n_star"] or largest))
    row["n_star_believed"] = (detect["n_star"] is None
                              or (row["golden_p_at_n_star"] or 0.0) >= detect["level"])
    row["detect_point"] = {"alpha": DETECT_ALPHA, "view_deg": DETECT_VIEW_DEG,
                           "max_n": 1 << max(sizes.detect_log2)}
    row["seconds"] = round(time.monotonic() - started)
    return row


def load_table(path: Path | None = None) -> dict:
    path = path or TABLE_FILE
    return json.loads(path.read_text()) if path.exists() else {"cost": {}, "accuracy": {}}


def store(where: tuple[str, ...], row: dict, path: Path | None = None) -> None:
    """Write one row into the table file as it is now on disk (at table[where[0]][where[1]]...),
    so that a cost run and an accuracy run at the same time keep each other's rows (an
    exclusive lock on the file around the read and the write)."""
    path = path or TABLE_FILE
    with path.open("a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        table = load_table(path) if path.stat().st_size else {"cost": {}, "accuracy": {}}
        parent = table
        for key in where[:-1]:
            parent = parent.setdefault(key, {})
        parent[where[-1]] = row
        path.write_text(json.dumps(table, indent=1, sort_keys=True) + "\n")


def rows(table: dict | None = None, sizes: Sizes = FULL,
         configs: list[SamplerConfig] = CONFIGS) -> list[dict]:
    """One flat row per configuration from the table: its parameters, its current cost,
    accuracy and support (None where stale or never measured)."""
    table = load_table() if table is None else table
    return [flat_row(config, *current(table, config, sizes), current_support(table, config),
                     current_grid(table, config))
            for config in configs]


def current(table: dict, config: SamplerConfig, sizes: Sizes = FULL
            ) -> tuple[dict | None, dict | None]:
    """config's cost and accuracy rows where their keys match this RTL and model (None where
    stale or missing)."""
    cost = table["cost"].get(config.name)
    accuracy = table["accuracy"].get(config.name)
    return (cost if cost is not None and cost.get("key") == cost_block(config).cache_key()
            else None,
            accuracy if accuracy is not None and accuracy.get("key") == accuracy_key(config, sizes)
            else None)


def current_support(table: dict, config: SamplerConfig) -> dict | None:
    """config's support row where its key matches this model and measure (None: stale or
    missing)."""
    row = table.get("support", {}).get(config.name)
    return row if row is not None and row.get("key") == support_key(config) else None


def current_grid(table: dict, config: SamplerConfig) -> dict | None:
    """config's grid N* row where its key matches this model and measure (None: stale or
    missing)."""
    row = table.get("detect_grid", {}).get(config.name)
    return row if row is not None and row.get("key") == grid_key(config) else None


def flat_row(config: SamplerConfig, cost: dict | None, accuracy: dict | None,
             support_row: dict | None = None, grid_row: dict | None = None) -> dict:
    row: dict = {"config": config.name, **config.parameters,
                 "paper": config == PAPER_CONFIG, "high_precision": config == HIGH_PRECISION_CONFIG}
    fmax = cost.get("fmax_mhz") if cost else None
    dsp = cost["xc7"]["DSP48E1"] if cost else None
    row.update({
        "DSP48E1": dsp, "LUT": cost["xc7"]["LUT"] if cost else None,
        "FF": cost["xc7"]["FF"] if cost else None, "BRAM": cost["xc7"]["BRAM"] if cost else None,
        "MULT18X18D": cost["ecp5"]["MULT18X18D"] if cost else None,
        "LUT4": cost["ecp5"]["LUT4"] if cost else None,
        "DP16KD": cost["ecp5"]["DP16KD"] if cost else None,
        "fmax_mhz": fmax, "latency": cost.get("latency") if cost else None,
        "samples_per_s": fmax * 1e6 if fmax else None,
        "samples_per_s_per_dsp": fmax * 1e6 / dsp if fmax and dsp else None,
    })
    keys = ("angle_median_rad", "angle_p999_rad", "angle_max_rad", "bias_worst", "largest_spp",
            "n_star", "golden_p_at_n_star", "n_star_believed")
    row.update({k: accuracy.get(k) if accuracy else None for k in keys})
    row.update({"impossible": support_row["impossible"] if support_row else None,
                "impossible_cells": len(support_row["failing_cells"]) if support_row else None,
                "visible_proven": config.visible_guard,
                "grid_n_star": grid_row["n_star"] if grid_row else None,
                "grid_n_star_at": grid_row["n_star_at"] if grid_row else None,
                "grid_reach": grid_row["reach"] if grid_row else None})
    if accuracy:
        for name, mean, half in zip(bias.COMPONENTS, accuracy["bias"],
                                    accuracy["bias_half_width"], strict=True):
            row[f"bias_{name}"], row[f"bias_{name}_99"] = mean, half
    return row


def detect_rank(row: dict) -> float:
    """N* as a number to compare: the point's or the grid's, whichever rejects first (the
    point's alone where the grid is not measured, or for an accuracy row); never rejected
    counts as past the largest N tested."""
    found = [row["n_star"], row.get("grid_n_star")]
    return float(min((n for n in found if n is not None), default=float("inf")))


def support_rank(row: dict) -> int:
    """The support as a number to compare: 0 impossible samples seen, 1 none seen, 2 none seen
    and none behind the view proven (the visible guard)."""
    if row["impossible"]:
        return 0
    return 2 if row["visible_proven"] else 1


def pareto_front(table_rows: list[dict]) -> list[str]:
    """The configurations no other beats: none with no more DSP48E1 and LUT, no larger bias, no
    smaller N* and no worse support, better in one of them. Rows without cost, accuracy or
    support are left out."""
    known = [r for r in table_rows if r["DSP48E1"] is not None and r["bias_worst"] is not None
             and r["impossible"] is not None]

    def dominates(a: dict, b: dict) -> bool:
        no_worse = (a["DSP48E1"] <= b["DSP48E1"] and a["LUT"] <= b["LUT"]
                    and a["bias_worst"] <= b["bias_worst"] and detect_rank(a) >= detect_rank(b)
                    and support_rank(a) >= support_rank(b))
        better = (a["DSP48E1"] < b["DSP48E1"] or a["LUT"] < b["LUT"]
                  or a["bias_worst"] < b["bias_worst"] or detect_rank(a) > detect_rank(b)
                  or support_rank(a) > support_rank(b))
        return no_worse and better

    return [r["config"] for r in known if not any(dominates(o, r) for o in known if o is not r)]


def cheapest_for_budget(table_rows: list[dict], spp: int) -> dict | None:
    """The cheapest configuration (DSP48E1, then LUT) whose pulled-back test accepts spp, whose
    chi-square does not detect it at spp samples and which emitted no impossible sample."""
    fit = [r for r in table_rows if r["DSP48E1"] is not None and r["largest_spp"] is not None
           and r["largest_spp"] >= spp and detect_rank(r) > spp and r["impossible"] == 0]
    return min(fit, key=lambda r: (r["DSP48E1"], r["LUT"]), default=None)


def budget_advice(table_rows: list[dict]) -> list[str]:
    """For spp = 1, 4, 16, ..., 2^16: the cheapest configuration and its bias, which this rule
    does not judge (a scene's advice does: stats/advise.py)."""
    lines = []
    for spp in (4**k for k in range(9)):
        best = cheapest_for_budget(table_rows, spp)
        lines.append(f"{spp} spp: {best['config']} (bias {best['bias_worst']:.1e})" if best
                     else f"{spp} spp: none measured")
    return lines


def write_csv(table_rows: list[dict], path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fields = list(dict.fromkeys(k for r in table_rows for k in r))
    with path.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=fields)
        writer.writeheader()
        writer.writerows(table_rows)


def support_text(row: dict) -> str:
    """A row's support in a table cell: its impossible samples, or none seen, or proven none."""
    if row["impossible"] is None:
        return "-"
    if row["impossible"]:
        return f"{row['impossible']} in {row['impossible_cells']} cells"
    return "0, proven" if row["visible_proven"] else "0 seen"


def grid_text(row: dict) -> str:
    """A row's grid N* in a table cell: where it was first rejected, or how far every cell was
    tested without a rejection."""
    if row["grid_reach"] is None:  # not measured
        return "-"
    if row["grid_n_star"] is None:
        return f"> {row['grid_reach']:.3g}"
    alpha, view = row["grid_n_star_at"]
    return f"{row['grid_n_star']:.3g} ({alpha:g}/{view:g})"


def _print_rows(table_rows: list[dict]) -> None:
    front = set(pareto_front(table_rows))
    print(f"\n{'configuration':34s} {'DSP':>4s} {'LUT':>6s} {'MULT':>4s} {'MHz':>6s} "
          f"{'Msps/DSP':>8s} {'angle p99.9':>11s} {'|bias|+99%':>10s} {'spp':>6s} {'N*':>10s} "
          f"{'golden p':>8s} {'grid N* (alpha/view)':>20s} {'impossible':>10s}  front")

    def text(value, spec: str) -> str:
        return "-" if value is None else format(value, spec)

    for r in table_rows:
        n_star = ("-" if r["bias_worst"] is None else "> 2^27" if r["n_star"] is None
                  else f"{r['n_star']:.3g}")
        per_dsp = r["samples_per_s_per_dsp"] / 1e6 if r["samples_per_s_per_dsp"] else None
        print(f"{r['config']:34s} {text(r['DSP48E1'], 'd'):>4s} {text(r['LUT'], 'd'):>6s} "
              f"{text(r['MULT18X18D'], 'd'):>4s} {text(r['fmax_mhz'], '.1f'):>6s} "
              f"{text(per_dsp, '.2f'):>8s} {text(r['angle_p999_rad'], '.2e'):>11s} "
              f"{text(r['bias_worst'], '.2e'):>10s} {text(r['largest_spp'], 'd'):>6s} "
              f"{n_star:>10s} {text(r['golden_p_at_n_star'], '.2g'):>8s} "
              f"{grid_text(r):>20s} {support_text(r):>10s}  "
              f"{'yes' if r['config'] in front else ''}")
    print(f"\ngrid N*: the chi-square on alpha {GRID_ALPHAS} x views {GRID_VIEWS_DEGREES} deg, "
          f"each cell doubling to where the golden is first rejected there (level "
          f"{grid_level():.2g} per test, {DETECT_SIGNIFICANCE} over the grid); the front and "
          f"the budgets take the earlier of the two N*")
    print(f"\nimpossible: on the support grid ({len(support.FULL_ALPHAS)} roughness x "
          f"{len(support.FULL_VIEWS_DEGREES)} views, {SUPPORT_REQUESTS} requests a cell, seed "
          f"{SUPPORT_SEED}); proven: the visible guard")
    print("\ncheapest configuration per sample budget (pulled-back test accepts it, chi-square "
          "does not detect it, no impossible sample):")
    for line in budget_advice(table_rows):
        print(f"  {line}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--configs", nargs="*", help="configuration names (default: all)")
    parser.add_argument("--no-cost", action="store_true", help="skip synthesis")
    parser.add_argument("--no-place", action="store_true",
                        help="synthesise without nextpnr (resources, no Fmax)")
    parser.add_argument("--no-accuracy", action="store_true",
                        help="skip the accuracy measures, the grid N* and the support")
    parser.add_argument("--jobs", type=arguments.positive, default=2,
                        help="configurations synthesised and placed at once, grid cells "
                             "measured at once")
    parser.add_argument("--table", action="store_true", help="print the committed rows only")
    parser.add_argument("--out", type=Path, default=Path("build") / "sweep")
    args = parser.parse_args()
    names = {c.name: c for c in CONFIGS}
    unknown = sorted(set(args.configs or []) - set(names))
    if unknown:
        parser.error(f"no configuration {', '.join(unknown)}; the sweep's: {', '.join(names)}")
    configs = [names[n] for n in args.configs] if args.configs else CONFIGS
    table = load_table()
    failures = 0
    if not args.table and not args.no_accuracy:
        stale = [c for c in configs
                 if table["accuracy"].get(c.name, {}).get("key") != accuracy_key(c, FULL)]
        golden_key = accuracy_key(None, FULL)
        if stale and table.get("golden_detect", {}).get("key") != golden_key:
            _progress(f"golden chi-square at N = 2^{FULL.detect_log2[0]} .. "
                      f"2^{FULL.detect_log2[-1]} (seed {FULL.seed}) ...")
            golden_p = detectability(scenes.golden_sample, FULL.detect_log2, FULL.seed,
                                     stop_at_rejection=False, label="float64 golden")
            table["golden_detect"] = {"key": golden_key, **golden_p}
            store(("golden_detect",), table["golden_detect"])
        for index, config in enumerate(stale, 1):
            _progress(f"[accuracy {index}/{len(stale)}] {config.name} (seed {FULL.seed}) ...")
            table["accuracy"][config.name] = measure_accuracy(config, FULL,
                                                              table["golden_detect"]["p_values"])
            store(("accuracy", config.name), table["accuracy"][config.name])
        stale_grid = [c for c in configs if current_grid(table, c) is None]
        if stale_grid and table.get("golden_grid", {}).get("key") != grid_key(None):
            _progress(f"golden chi-square on the grid ({len(grid_cells())} cells, N = "
                      f"2^{FULL.detect_log2[0]} .. 2^{FULL.detect_log2[-1]}) ...")
            table["golden_grid"] = measure_golden_grid(args.jobs)
            store(("golden_grid",), table["golden_grid"])
        for index, config in enumerate(stale_grid, 1):
            _progress(f"[grid N* {index}/{len(stale_grid)}] {config.name} ...")
            row = measure_detect_grid(config, table["golden_grid"], args.jobs)
            table.setdefault("detect_grid", {})[config.name] = row
            store(("detect_grid", config.name), row)
            _progress(f"  {config.name}: {grid_text(flat_row(config, None, None, None, row))} "
                      f"({row['seconds']} s)")
        stale_support = [c for c in configs if current_support(table, c) is None]
        for index, config in enumerate(stale_support, 1):
            _progress(f"[support {index}/{len(stale_support)}] {config.name} (seed "
                      f"{SUPPORT_SEED}) ...")
            row = measure_support(config)
            table.setdefault("support", {})[config.name] = row
            store(("support", config.name), row)
            _progress(f"  {config.name}: {support_text(flat_row(config, None, None, row))} "
                      f"({row['seconds']} s)")
    if not args.table and not args.no_cost:
        def cost_current(config: SamplerConfig) -> bool:
            row = table["cost"].get(config.name, {})
            return (row.get("key") == cost_block(config).cache_key()
                    and (args.no_place or row.get("placed", False) or bool(row["ecp5_over"])))

        stale_cost = [c for c in configs if not cost_current(c)]
        failure = (synth.elaboration_failure(
            synth.family_designs([cost_block(c) for c in stale_cost]), args.out / "elaborate")
            if stale_cost else None)
        if failure:
            _progress(f"FAILED before any synthesis: {failure}")
            return 1

        def measure_cost(numbered: tuple[int, SamplerConfig]) -> bool:
            index, config = numbered
            _progress(f"[cost {index}/{len(stale_cost)}] {config.name} (ggx_vndf, key "
                      f"{cost_block(config).cache_key()}) ...")
            try:
                row = synth.synthesise(cost_block(config), args.out / "synth",
                                       place=not args.no_place)
            except RuntimeError as error:
                _progress(f"  {config.name} FAILED: {error}")
                return False
            store(("cost", config.name), row)
            fmax = (f"Fmax {row['fmax_mhz']} MHz" if row["placed"] else
                    f"{row['xc7']['DSP48E1']} DSP48E1, {row['xc7']['LUT']} LUT (not placed)")
            _progress(f"  {config.name}: {row['seconds']} s, {fmax}")
            return True

        # each configuration is one nextpnr seed, single-threaded: --jobs of them at once
        with ThreadPoolExecutor(max_workers=args.jobs) as pool:
            failures += sum(not done for done in pool.map(measure_cost,
                                                          enumerate(stale_cost, 1)))
    table_rows = rows(load_table(), FULL, configs)
    write_csv(table_rows, args.out / "sweep.csv")
    _print_rows(table_rows)
    print(f"\nrows in {TABLE_FILE}, CSV in {args.out / 'sweep.csv'}", flush=True)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
