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
- the support: impossible samples (half-vectors the VNDF gives no density, stats/support.py)
  on its full grid of roughness and views, through the compiled model; a failure at any N, so a
  configuration that emits one is never a budget's pick nor a scene's (stats/advise.py). With
  the visible guard none behind the view is proven, not only unseen (dut/model.py).

Every row is cached in measurements/sweep_table.json under a key: the cost's is synth's key (the
RTL, the parameters, the flow), the accuracy's a hash of the model's and the measures' sources and
sizes, the support's a hash of the compiled model's and the measure's sources and its grid. A
rerun measures only what changed, and a fresh clone's report shows the committed rows.
"""

from __future__ import annotations

import argparse
import csv
import fcntl
import hashlib
import json
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sampler_uvm.dut import fixed_point, model, roms
from sampler_uvm.dut.model import (
    HIGH_PRECISION_CONFIG,
    PAPER_CONFIG,
    SIGNED_OFF_CONFIG,
    SamplerConfig,
)
from sampler_uvm.flow import compiled_model, synth, toolchain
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
    SamplerConfig(10, 0, 2, visible_guard=True),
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
                  label: str = "") -> dict:
    """The chi-square at N = 2^k for k in log2_sizes, on cumulative iid samples at one (alpha,
    view): `sample(u0_u32, u1_u32, alpha_q31, wi_q31)` gives half-vectors as floats (n, 3).
    Returns N* (the first N rejected at the family-wise level, None if none) and every tested N
    with its p-value; with stop_at_rejection the doubling ends at N*."""
    rng = np.random.default_rng(seed)
    alpha_q31 = int(fixed_point.q31(alpha))
    wi_q31 = fixed_point.view_q31(view_deg)
    alpha_value, wi_value = float(fixed_point.from_q31(alpha_q31)), fixed_point.from_q31(wi_q31)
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
    return [flat_row(config, *current(table, config, sizes), current_support(table, config))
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


def flat_row(config: SamplerConfig, cost: dict | None, accuracy: dict | None,
             support_row: dict | None = None) -> dict:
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
                "visible_proven": config.visible_guard})
    if accuracy:
        for name, mean, half in zip(bias.COMPONENTS, accuracy["bias"],
                                    accuracy["bias_half_width"], strict=True):
            row[f"bias_{name}"], row[f"bias_{name}_99"] = mean, half
    return row


def detect_rank(row: dict) -> float:
    """N* as a number to compare: never rejected counts as past the largest N tested."""
    if row["n_star"] is None:
        return float("inf")
    return float(row["n_star"])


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


def _print_rows(table_rows: list[dict]) -> None:
    front = set(pareto_front(table_rows))
    print(f"\n{'configuration':34s} {'DSP':>4s} {'LUT':>6s} {'MULT':>4s} {'MHz':>6s} "
          f"{'Msps/DSP':>8s} {'angle p99.9':>11s} {'|bias|+99%':>10s} {'spp':>6s} {'N*':>10s} "
          f"{'golden p':>8s} {'impossible':>10s}  front")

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
              f"{support_text(r):>10s}  "
              f"{'yes' if r['config'] in front else ''}")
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
                        help="skip the accuracy measures and the support")
    parser.add_argument("--jobs", type=int, default=2,
                        help="configurations synthesised and placed at once")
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
