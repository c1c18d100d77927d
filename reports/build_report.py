"""The report a reviewer reads: reports/<run>/index.html, one self-contained file (no web fonts,
scripts or styles from the network; figures inline as PNG), with a CSV beside every figure.

    python -m sampler_uvm.reports.build_report [--run NAME] [--env build/env] [--seed S]

Sections: run metadata and the regression's pass/fail table (from build/env/regression.json),
functional coverage (merged from the runs' databases), the latency histogram, Fig. 5 of the
paper from RTL points (pseudo-random, raw Sobol, Owen-scrambled, N = 1024), exact L-infinity
and L2-star discrepancy against N to 2^16 with fitted slopes, VNDF observed vs expected heat
maps with residuals and the p-value table (10^6 RTL samples per configuration), the
pulled-back discrepancy test of both RTL configurations, the samples per pixel each hardware
configuration supports, and the convergence plot.
"""

from __future__ import annotations

import argparse
import base64
import html
import io
import json
import subprocess
from datetime import UTC, datetime
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from sampler_uvm.coverage.database import merge  # noqa: E402
from sampler_uvm.dut import (  # noqa: E402
    batch,
    fixed_point,  # noqa: E402
    model,
)
from sampler_uvm.reports import coverage_html  # noqa: E402
from sampler_uvm.scoreboards.scoreboard import LATENCY_FILE  # noqa: E402
from sampler_uvm.stats import (  # noqa: E402
    chi2_vndf,
    config_sweep,
    convergence,
    discrepancy,
    sample_discrepancy,
)

REPORTS_DIR = Path(__file__).resolve().parent
DISCREPANCY_LOG2N_MAX = 16  # the exact star discrepancy of 2^16 points takes about a second
CHI2_CONFIGS = [(0.05, 60.0), (0.5, 45.0), (0.9, 80.0)]
PULL_BACK_CONFIGS = [(0.02, 0.0), (0.5, 45.0), (0.9, 80.0)]
PULL_BACK_PIXELS, PULL_BACK_SAMPLES = 64, 1 << 12
SWEEP_PIXELS = 32


class Report:
    def __init__(self, out_dir: Path):
        self.out_dir = out_dir
        self.sections: list[str] = []
        out_dir.mkdir(parents=True, exist_ok=True)

    def figure(self, name: str, fig, table: pd.DataFrame, caption: str) -> None:
        """Inline the figure and write its numbers to name.csv."""
        table.to_csv(self.out_dir / f"{name}.csv", index=False)
        buffer = io.BytesIO()
        fig.savefig(buffer, format="png", dpi=110, bbox_inches="tight")
        plt.close(fig)
        data = base64.b64encode(buffer.getvalue()).decode()
        self.sections.append(f'<figure><img alt="{html.escape(name)}" src="data:image/png;base64,'
                             f'{data}"><figcaption>{html.escape(caption)} '
                             f'(numbers: {name}.csv)</figcaption></figure>')

    def heading(self, text: str) -> None:
        self.sections.append(f"<h2>{html.escape(text)}</h2>")

    def table(self, frame: pd.DataFrame) -> None:
        self.sections.append(frame.to_html(index=False, escape=True, border=0))

    def text(self, text: str) -> None:
        self.sections.append(f"<p>{html.escape(text)}</p>")

    def write(self, title: str) -> Path:
        page = f"""<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>{html.escape(title)}</title>
<style>body {{ font-family: sans-serif; margin: 2em; max-width: 70em; }}
table {{ border-collapse: collapse; margin-bottom: 1.5em; }}
td, th {{ border: 1px solid #999; padding: 2px 6px; font-size: 12px; }}
img {{ max-width: 100%; }} figcaption {{ font-size: 12px; color: #444; }}</style></head>
<body><h1>{html.escape(title)}</h1>{''.join(self.sections)}</body></html>
"""
        path = self.out_dir / "index.html"
        path.write_text(page)
        return path


def git_revision() -> str:
    result = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True, cwd=REPORTS_DIR)
    return result.stdout.strip() or "unknown"


def regression_section(report: Report, env_dir: Path) -> None:
    report.heading("Run")
    summary_file = env_dir / "regression.json"
    rows = json.loads(summary_file.read_text())["runs"] if summary_file.exists() else []
    seeds = sorted({r["seed"] for r in rows})
    simulators = sorted({r["simulator"] for r in rows})
    report.table(pd.DataFrame([
        ("git revision", git_revision()),
        ("built", datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")),
        ("seeds", ", ".join(map(str, seeds)) or "no regression run found"),
        ("simulators", ", ".join(simulators) or "-"),
        ("RTL configurations", f"paper {model.PAPER_CONFIG.parameters}, high precision "
                               f"{model.HIGH_PRECISION_CONFIG.parameters}"),
    ], columns=["item", "value"]))
    if rows:
        frame = pd.DataFrame(rows)[["case", "seed", "rtl", "passed", "seconds", "reproduce"]]
        frame["passed"] = frame["passed"].map({True: "PASS", False: "FAIL"})
        report.table(frame)
    else:
        report.text(f"No regression summary at {summary_file}: run nox -s regression first.")


def coverage_section(report: Report, env_dir: Path) -> None:
    report.heading("Functional coverage")
    files = sorted(str(p) for p in (env_dir / "runs").glob("*/coverage.yml"))
    if not files:
        report.text("No coverage databases found under the runs.")
        return
    database = merge(files, report.out_dir / "coverage_merged.yml")
    page = coverage_html.write_html(database, report.out_dir / "coverage.html")
    body = page.read_text().split("<body>", 1)[1].rsplit("</body>", 1)[0]
    report.sections.append(body.replace("<h1>", "<h3>").replace("</h1>", "</h3>"))


def latency_section(report: Report, env_dir: Path) -> None:
    files = sorted((env_dir / "runs").glob(f"*/{LATENCY_FILE}"))
    if not files:
        return
    latencies = pd.concat([pd.read_csv(f) for f in files])["latency_cycles"]
    fig, ax = plt.subplots(figsize=(7, 3))
    ax.hist(latencies, bins=list(np.arange(latencies.min(), latencies.max() + 2) - 0.5), log=True)
    ax.set_xlabel("request to response, cycles")
    ax.set_ylabel("responses")
    counts = latencies.value_counts().sort_index()
    report.heading("Latency")
    report.figure("latency", fig, pd.DataFrame({"latency_cycles": counts.index,
                                                "responses": counts.values}),
                  f"{len(latencies)} responses over {len(files)} runs; the minimum is the "
                  "fixed LATENCY, the tail is backpressure")


def point_sets(n: int) -> dict[str, np.ndarray]:
    """(N, 2) points in [0, 1), all read from the RTL: pseudo-random (sample 0 of pixels 0 ..
    N - 1: one Owen-scrambled point per independently seeded pixel, what a renderer taking one
    sample per pixel gets), raw Sobol (axis_sobol, Gray order; each power-of-two prefix is the
    natural-order set) and the Owen-scrambled points of pixel 0 (batch runner u probe)."""
    index = np.arange(n, dtype=np.uint64)
    zeros = np.zeros(n, dtype=np.uint64)
    owen = batch.run_batch_u(index, zeros)
    across_pixels = batch.run_batch_u(zeros, index)
    return {"pseudo-random (RTL, sample 0 of N pixels)": np.stack(across_pixels, -1) / 2.0**32,
            "raw Sobol (RTL axis_sobol)": batch.run_sobol(0, n) / 2.0**32,
            "Owen-scrambled (RTL, pixel 0)": np.stack(owen, -1) / 2.0**32}


def sampling_section(report: Report) -> None:
    report.heading("Sampling quality of the point sets")
    points = point_sets(1 << DISCREPANCY_LOG2N_MAX)
    fig, axes = plt.subplots(1, 3, figsize=(12, 4))
    rows = []
    for ax, (name, p) in zip(axes, points.items(), strict=True):
        ax.scatter(p[:1024, 0], p[:1024, 1], s=1.5)
        ax.set_title(name, fontsize=9)
        ax.set_aspect("equal")
        ax.set_xlim(0, 1)
        ax.set_ylim(0, 1)
        rows += [{"set": name, "u0": a, "u1": b} for a, b in p[:1024]]
    report.figure("fig5_points", fig, pd.DataFrame(rows),
                  "Fig. 5 of the paper from RTL output: N = 1024 points")
    sizes = [1 << k for k in range(4, DISCREPANCY_LOG2N_MAX + 1)]
    measures = {"L-infinity star (exact)": discrepancy.star_exact,
                "L2-star (Warnock)": discrepancy.l2_star}
    table = []
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    for ax, (measure, function) in zip(axes, measures.items(), strict=True):
        for name, p in points.items():
            values = [function(p[:n]) for n in sizes]
            slope = np.polyfit(np.log(sizes), np.log(values), 1)[0]
            ax.loglog(sizes, values, marker="o", label=f"{name.split(' (')[0]} (slope {slope:.2f})")
            table += [{"measure": measure, "set": name, "N": n, "discrepancy": v,
                       "fitted_slope": slope} for n, v in zip(sizes, values, strict=True)]
        ax.set_xlabel("N")
        ax.set_ylabel(f"{measure} discrepancy")
        ax.legend(fontsize=8)
    report.figure("discrepancy", fig, pd.DataFrame(table),
                  f"Discrepancy of the RTL point sets against N = 2^4 .. 2^{DISCREPANCY_LOG2N_MAX} "
                  "with fitted log-log slopes (pseudo-random about -0.5, nets about -1 up to "
                  "logarithms)")


def chi2_section(report: Report, seed: int, samples: int = 10**6) -> None:
    report.heading("VNDF chi-square (hemisphere stage), RTL high-precision configuration")
    rng = np.random.default_rng(seed)
    rows = []
    fig, axes = plt.subplots(len(CHI2_CONFIGS), 3, figsize=(12, 3 * len(CHI2_CONFIGS)))
    per_test = chi2_vndf.sidak(0.01, len(CHI2_CONFIGS))
    for row, (alpha, theta) in enumerate(CHI2_CONFIGS):
        alpha_q31 = int(fixed_point.q31(alpha))
        wi_q31 = fixed_point.view_q31(theta)
        index = rng.integers(0, 1 << 32, samples, dtype=np.uint64)
        pixel = rng.integers(0, 1 << 32, samples, dtype=np.uint64)
        h, _ = batch.run_batch(index, pixel, np.full(samples, alpha_q31),
                               np.tile(wi_q31, (samples, 1)), model.HIGH_PRECISION_CONFIG)
        result = chi2_vndf.chi2_test(h / 2.0**31, alpha_q31 / 2.0**31, wi_q31 / 2.0**31)
        residual = (result.observed - result.expected) / np.sqrt(np.maximum(result.expected, 1))
        for ax, data, title in zip(axes[row], (result.observed, result.expected, residual),
                                   ("observed", "expected", "residual / sqrt(expected)"),
                                   strict=True):
            image = ax.imshow(data, aspect="auto", origin="lower",
                              extent=(-np.pi, np.pi, -1, 1))
            ax.set_title(f"alpha {alpha}, {theta:.0f} deg: {title}", fontsize=9)
            fig.colorbar(image, ax=ax)
        rows.append({"alpha": alpha, "view_deg": theta, "samples": samples,
                     "statistic": round(result.statistic, 1), "dof": result.dof,
                     "p_value": result.p_value, "sidak_threshold": per_test,
                     "result": "reject" if result.rejects(per_test) else "accept"})
    report.figure("vndf_chi2", fig, pd.DataFrame(rows),
                  "Histograms over phi (x) and cos theta (y) of the stretched-frame directions")
    report.table(pd.DataFrame(rows))


def sample_discrepancy_section(report: Report, seed: int) -> None:
    report.heading("Discrepancy of the RTL's samples pulled back to the unit square")
    rng = np.random.default_rng(seed)
    per_test = chi2_vndf.sidak(0.01, len(PULL_BACK_CONFIGS))
    rows, spread = [], []
    for config in (model.HIGH_PRECISION_CONFIG, model.PAPER_CONFIG):
        for alpha, theta in PULL_BACK_CONFIGS:
            pixels = rng.integers(0, 1 << 32, PULL_BACK_PIXELS, dtype=np.uint64)
            result = sample_discrepancy.rtl_test(config, alpha, theta, pixels,
                                                 PULL_BACK_SAMPLES, rng)
            sets = {f"RTL {config.name}": result.values}
            if config is model.PAPER_CONFIG:
                sets["reference (scipy)"] = result.reference
            spread += [{"alpha": alpha, "view_deg": theta, "set": name, "T2": v}
                       for name, values in sets.items() for v in values]
            rows.append({"config": config.name, "alpha": alpha, "view_deg": theta,
                         "pixels": PULL_BACK_PIXELS, "samples_per_pixel": PULL_BACK_SAMPLES,
                         "mean_T2": result.mean_t_squared, "reference_T2": result.reference_mean,
                         "excess": f"{result.excess:+.2%}", "p_value": result.p_value,
                         "result": "reject" if result.rejects(per_test) else "accept"})
    spread = pd.DataFrame(spread)
    fig, axes = plt.subplots(1, len(PULL_BACK_CONFIGS), figsize=(12, 3.5))
    for ax, (alpha, theta) in zip(axes, PULL_BACK_CONFIGS, strict=True):
        here = spread[(spread.alpha == alpha) & (spread.view_deg == theta)]
        bins = np.linspace(here.T2.min(), here.T2.max(), 160)  # shared, so spreads compare
        for name, group in here.groupby("set"):
            ax.hist(group.T2, bins=bins, alpha=0.6, label=name)
        ax.set_title(f"alpha {alpha}, {theta:.0f} deg", fontsize=9)
        ax.set_xlabel("T^2 per pixel")
    axes[0].legend(fontsize=8)
    report.figure("pulled_back_discrepancy", fig, spread,
                  f"Squared L2-star discrepancy per pixel ({PULL_BACK_SAMPLES} samples) of the "
                  "pulled-back RTL samples, beside independent reference scrambles")
    report.text("Each pixel's samples, mapped back through the float64 inverse of the cap map, "
                "should be its scrambled Sobol net: mean squared L2-star discrepancy against "
                "scipy's scrambled Sobol (one-sided Welch, Sidak over the grid). The paper "
                "configuration's excess is its 10-bit bin-centre sin/cos table "
                "(tests/test_sample_discrepancy.py predicts it to 1%).")
    report.table(pd.DataFrame(rows))


def config_sweep_section(report: Report, seed: int) -> None:
    report.heading("Samples per pixel each hardware configuration supports")
    rng = np.random.default_rng(seed)
    sizes = [1 << k for k in range(6, 17, 2)]
    per_test = chi2_vndf.sidak(0.01, len(sizes))
    rows, table = [], []
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for lut_bits in (8, 10, 12):
        for interp in (0, 1):
            config = model.SamplerConfig(lut_bits, interp, 3)
            points = config_sweep.sweep(config, 0.5, 45.0, sizes, SWEEP_PIXELS, rng)
            ratio = [1.0 + p.result.excess for p in points]
            ax.loglog(sizes, ratio, marker="o", label=config.name)
            table += [{"config": config.name, "N": p.n, "T2_excess": p.result.excess,
                       "p_value": p.result.p_value} for p in points]
            largest = config_sweep.largest_accepted(points, per_test)
            rows.append({"config": config.name, "largest N accepted": largest or "none",
                         f"T^2 excess at N = {sizes[-1]}": f"{points[-1].result.excess:+.1%}"})
    ax.axhline(1.1, color="grey", linestyle=":", linewidth=1)
    ax.set_xlabel("samples per pixel N")
    ax.set_ylabel("mean T^2 / reference")
    ax.legend(fontsize=8)
    report.figure("config_sweep", fig, pd.DataFrame(table),
                  f"Pulled-back squared L2-star discrepancy against N per configuration (bit-exact "
                  f"model, {SWEEP_PIXELS} pixels, alpha 0.5, 45 deg); a nearest-entry table of "
                  "2^LUT_BITS bins is invisible to N = 2^LUT_BITS and grows as N^2 beyond")
    report.table(pd.DataFrame(rows))


def convergence_section(report: Report, seed: int) -> None:
    report.heading("Convergence")
    alpha_q31 = int(fixed_point.q31(0.5))
    wi_q31 = fixed_point.view_q31(40.0)
    alpha, wi = alpha_q31 / 2.0**31, wi_q31 / 2.0**31
    reference = convergence.reference_value(alpha, wi)
    log2_max, pixels = 14, 64
    curves = convergence.golden_curves(alpha, wi, log2_max, pixels, seed, reference)
    n = 1 << log2_max
    rtl_pixels = np.random.default_rng(seed + 1).integers(0, 1 << 32, pixels, dtype=np.uint64)
    h, _ = batch.run_batch(np.tile(np.arange(n, dtype=np.uint64), pixels),
                           np.repeat(rtl_pixels, n),
                           np.full(n * pixels, alpha_q31), np.tile(wi_q31, (n * pixels, 1)))
    curves.append(convergence.rtl_curve(h.reshape(pixels, n, 3), reference, log2_max))
    fig, ax = plt.subplots(figsize=(7, 4))
    table = []
    for curve in curves:
        ax.loglog(curve.counts, curve.rmse, marker=".", label=f"{curve.method} "
                                                              f"(slope {curve.slope:.2f})")
        table += [{"method": curve.method, "N": int(c), "rmse": r}
                  for c, r in zip(curve.counts, curve.rmse, strict=True)]
    ax.set_xlabel("samples per pixel")
    ax.set_ylabel("RMSE over 64 pixels")
    ax.legend(fontsize=8)
    report.figure("convergence", fig, pd.DataFrame(table),
                  f"RMSE of E[exp(m.d)] under the VNDF (alpha 0.5, 40 deg; reference "
                  f"{reference:.10f} by extrapolated quadrature)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run", default="latest")
    parser.add_argument("--env", type=Path, default=Path("build") / "env")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    report = Report(REPORTS_DIR / args.run)
    for section in (lambda r: regression_section(r, args.env),
                    lambda r: coverage_section(r, args.env),
                    lambda r: latency_section(r, args.env),
                    sampling_section,
                    lambda r: chi2_section(r, args.seed),
                    lambda r: sample_discrepancy_section(r, args.seed),
                    lambda r: config_sweep_section(r, args.seed),
                    lambda r: convergence_section(r, args.seed)):
        section(report)
    print(f"report: {report.write('sampler-uvm report: ' + args.run)}")


if __name__ == "__main__":
    main()
