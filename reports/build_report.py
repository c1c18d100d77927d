"""The report a reviewer reads: reports/<run>/index.html, one self-contained file (no web fonts,
scripts or styles from the network; figures inline as PNG), with a CSV beside every figure.

    python -m sampler_uvm.reports.build_report [--run NAME] [--env build/env] [--require-pass]

It computes nothing of its own: it renders what the regression wrote (build/env/regression.json,
the merged coverage database, each run's latencies) and what the tests recorded
(build/results/, see reports/results.py): the outcome of every test, the paper's Fig. 5 and
discrepancy against N from RTL points, the VNDF chi-square heat maps and p-values, the
pulled-back discrepancy test, the samples per pixel each hardware configuration supports and
the convergence plot, each with the seed and command of the test that asserted it. A summary
at the top gives the verdict, the failing and missing items first, and the headline figures.
"""

from __future__ import annotations

import argparse
import base64
import html
import io
import json
import subprocess
import sys
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import yaml  # noqa: E402

from sampler_uvm.coverage.goals import unmet_goals  # noqa: E402
from sampler_uvm.dut import model  # noqa: E402
from sampler_uvm.flow import formal, synth  # noqa: E402
from sampler_uvm.reports import coverage_html, results  # noqa: E402
from sampler_uvm.scoreboards.scoreboard import LATENCY_FILE  # noqa: E402
from sampler_uvm.stats import advise, scenes, scrambles, stability, sweep  # noqa: E402

REPORTS_DIR = Path(__file__).resolve().parent
CHI2_MAPS = [(0.05, 45.0), (0.5, 45.0), (0.9, 80.0)]  # grid points drawn as heat maps
CONFIG_NAMES = [model.HIGH_PRECISION_CONFIG.name, model.PAPER_CONFIG.name]
# the test that records each result, for the "not recorded" lines
PRODUCERS = {
    "sampling": "tests/test_sampling_rtl.py",
    "chi2": "tests/test_chi2.py -k rtl",
    "pulled_back": "tests/test_sample_discrepancy.py -k rtl",
    "config_sweep": "tests/test_config_sweep.py -k sweep_table",
    "convergence": "tests/test_convergence.py -k rtl",
    "bias": "tests/test_accuracy.py -k bias_within_target",
    "stability": "tests/test_stability.py -k gate_slice",
    "scrambles": "tests/test_scrambles.py -k converge_like_owen",
    results.OUTCOMES: "the test suite (nox -s ci, or nox -s regression)",
}


@dataclass
class Summary:
    """What the top of the report says: failures, missing inputs, headline figures."""

    failures: list[str] = field(default_factory=list)
    missing: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    headlines: list[tuple[str, str]] = field(default_factory=list)

    @property
    def verdict(self) -> str:
        return "FAIL" if self.failures else "INCOMPLETE" if self.missing else "PASS"


class Report:
    def __init__(self, out_dir: Path):
        self.out_dir = out_dir
        self.sections: list[str] = []
        self.summary = Summary()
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

    def provenance(self, data: dict[str, Any]) -> None:
        self.text(f"Recorded by {data['test']} (seed {data['seed']}); reproduce: "
                  f"{data['reproduce']}")

    def result(self, name: str, producer: str) -> dict[str, Any] | None:
        """A recorded result, or None with the section and the summary saying it is missing."""
        data = results.read(name)
        if data is None:
            self.summary.missing.append(f"{name}: not recorded (python -m pytest "
                                        f"{PRODUCERS[producer]})")
            self.text(f"Not recorded in {results.results_dir()}: run python -m pytest "
                      f"{PRODUCERS[producer]}.")
        return data

    def write(self, title: str) -> Path:
        summary = self.summary
        colour = {"PASS": "#2e7d32", "FAIL": "#c62828", "INCOMPLETE": "#ef6c00"}[summary.verdict]
        items = ([("FAIL", f) for f in summary.failures] + [("MISSING", m)
                                                             for m in summary.missing]
                 + [("WARNING", w) for w in summary.warnings])
        listed = "".join(f"<li><b>{kind}</b> {html.escape(text)}</li>" for kind, text in items)
        headlines = "".join(f"<tr><td>{html.escape(k)}</td><td>{html.escape(v)}</td></tr>"
                            for k, v in summary.headlines)
        top = (f'<div class="summary"><p class="verdict" style="color:{colour}">Verdict: '
               f"{summary.verdict}</p>{f'<ul>{listed}</ul>' if listed else ''}"
               f"<table>{headlines}</table></div>")
        page = f"""<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>{html.escape(title)}</title>
<style>body {{ font-family: sans-serif; margin: 2em; max-width: 70em; }}
table {{ border-collapse: collapse; margin-bottom: 1.5em; }}
td, th {{ border: 1px solid #999; padding: 2px 6px; font-size: 12px; }}
img {{ max-width: 100%; }} figcaption {{ font-size: 12px; color: #444; }}
.summary {{ border: 2px solid #999; padding: 0.5em 1em; margin-bottom: 2em; }}
.verdict {{ font-size: 1.6em; font-weight: bold; margin: 0.2em 0; }}</style></head>
<body><h1>{html.escape(title)}</h1>{top}{''.join(self.sections)}</body></html>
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
    regression = json.loads(summary_file.read_text()) if summary_file.exists() else None
    rows = regression["runs"] if regression else []
    report.table(pd.DataFrame([
        ("git revision", git_revision()),
        ("built", datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")),
        ("seeds", ", ".join(map(str, sorted({r["seed"] for r in rows}))) or "-"),
        ("simulators", ", ".join(sorted({r["simulator"] for r in rows})) or "-"),
        ("RTL configurations", f"paper {model.PAPER_CONFIG.parameters}, high precision "
                               f"{model.HIGH_PRECISION_CONFIG.parameters}"),
    ], columns=["item", "value"]))
    if regression is None:
        report.summary.missing.append(f"regression: no {summary_file} (nox -s regression)")
        report.text(f"No regression summary at {summary_file}: run nox -s regression first.")
        return
    failed = [r for r in rows if not r["passed"]]
    report.summary.failures += [f"regression {r['case']} seed {r['seed']}: reproduce "
                                f"{r['reproduce']}" for r in failed]
    report.summary.warnings += regression["warnings"]
    report.summary.headlines.append(("environment regression",
                                     f"{len(rows) - len(failed)} of {len(rows)} runs passed"))
    for warning in regression["warnings"]:
        report.text(f"WARNING: {warning}")
    frame = pd.DataFrame(sorted(rows, key=lambda r: r["passed"]))
    columns = ["case", "seed", "rtl", "passed", "seconds", "beats_per_cycle",
               "sink_ready_fraction", "reproduce"]
    frame = frame[[c for c in columns if c in frame]]
    frame["passed"] = frame["passed"].map({True: "PASS", False: "FAIL"})
    report.table(frame)


def tests_section(report: Report) -> None:
    report.heading("Tests")
    data = report.result(results.OUTCOMES, results.OUTCOMES)
    if data is None:
        return
    tests = data["tests"]
    counts = pd.Series([t["outcome"] for t in tests.values()]).value_counts().to_dict()
    report.summary.headlines.append(("tests", ", ".join(f"{v} {k}" for k, v in counts.items())
                                     + f" (seed {data['seed']}, finished {data['finished']})"))
    bad = {name: t for name, t in tests.items() if t["outcome"] == "failed"}
    report.summary.failures += [f"test {name}: python -m pytest '{name}' --sampler-seed "
                                f"{data['seed']}" for name in bad]
    order = {"failed": 0, "skipped": 1, "passed": 2}
    report.table(pd.DataFrame(
        [{"test": name, "outcome": t["outcome"], "seconds": t["seconds"]}
         for name, t in sorted(tests.items(), key=lambda item: order[item[1]["outcome"]])]))


def coverage_section(report: Report, env_dir: Path) -> None:
    report.heading("Functional coverage")
    merged = env_dir / "coverage" / "merged.yml"
    if not merged.exists():
        report.summary.missing.append(f"coverage: no {merged} (nox -s regression)")
        report.text(f"No merged coverage database at {merged}.")
        return
    database = yaml.safe_load(merged.read_text())
    missing = unmet_goals(database)
    regression = json.loads((env_dir / "regression.json").read_text()) \
        if (env_dir / "regression.json").exists() else {}
    judged = not regression.get("soak") and bool(regression.get("coverage", {}).get("runs"))
    if missing and judged:
        report.summary.failures.append(f"coverage: {len(missing)} bins below goal")
    bins = sum(len(e["bins:_hits"]) for e in database.values()
               if isinstance(e, dict) and "bins:_hits" in e)
    report.summary.headlines.append(("functional coverage", f"{bins - len(missing)} of {bins} "
                                     "bins at goal"))
    report.sections.append(coverage_html.coverage_html(database))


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


def sampling_section(report: Report) -> None:
    report.heading("Sampling quality of the RTL's point sets")
    data = report.result("sampling", "sampling")
    if data is None:
        return
    fig, axes = plt.subplots(1, 3, figsize=(12, 4))
    points = []
    for ax, (name, p) in zip(axes, data["fig5"].items(), strict=True):
        p = np.asarray(p)
        ax.scatter(p[:, 0], p[:, 1], s=1.5)
        ax.set_title(name, fontsize=9)
        ax.set_aspect("equal")
        ax.set_xlim(0, 1)
        ax.set_ylim(0, 1)
        points += [{"set": name, "u0": a, "u1": b} for a, b in p]
    report.figure("fig5_points", fig, pd.DataFrame(points),
                  f"Fig. 5 of the paper from RTL output: N = {len(p)} points (pseudo-random: "
                  "sample 0 of N pixels; raw Sobol: axis_sobol; Owen-scrambled: pixel 0)")
    table = pd.DataFrame(data["rows"])
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    for ax, (measure, rows) in zip(axes, table.groupby("measure", sort=False), strict=True):
        for name, curve in rows.groupby("set", sort=False):
            ax.loglog(curve.N, curve.discrepancy, marker="o",
                      label=f"{name} (slope {curve.fitted_slope.iloc[0]:.2f})")
        ax.set_xlabel("N")
        ax.set_ylabel(f"{measure} discrepancy")
        ax.legend(fontsize=8)
    report.figure("discrepancy", fig, table,
                  "Discrepancy of the RTL point sets against N with fitted log-log slopes, "
                  f"asserted within {data['slope_ranges']}")
    report.provenance(data)


def chi2_section(report: Report) -> None:
    report.heading("VNDF chi-square (hemisphere stage)")
    recorded = {name: report.result(f"chi2_{name}", "chi2") for name in CONFIG_NAMES}
    table = []
    for name, data in recorded.items():
        if data is None:
            continue
        rows = data["rows"]
        table += [{"config": name, **{k: v for k, v in r.items()
                                      if k not in ("observed", "expected")}} for r in rows]
        rejected = [r for r in rows if r["result"] == "reject"]
        report.summary.headlines.append((
            f"chi-square {name}", f"{len(rejected)} of {len(rows)} grid points rejected at "
            f"Sidak {rows[0]['sidak_threshold']:.1e}; smallest p "
            f"{min(r['p_value'] for r in rows):.1e} ({rows[0]['samples']} RTL samples each)"))
    data = recorded[model.HIGH_PRECISION_CONFIG.name]
    if data is not None:
        maps = [r for r in data["rows"] if (r["alpha"], r["view_deg"]) in CHI2_MAPS]
        fig, axes = plt.subplots(len(maps), 3, figsize=(12, 3 * len(maps)), squeeze=False)
        for row, r in enumerate(maps):
            observed, expected = np.asarray(r["observed"]), np.asarray(r["expected"])
            residual = (observed - expected) / np.sqrt(np.maximum(expected, 1))
            for ax, values, title in zip(axes[row], (observed, expected, residual),
                                         ("observed", "expected", "residual / sqrt(expected)"),
                                         strict=True):
                image = ax.imshow(values, aspect="auto", origin="lower",
                                  extent=(-np.pi, np.pi, -1, 1))
                ax.set_title(f"alpha {r['alpha']}, {r['view_deg']:.0f} deg: {title}",
                             fontsize=9)
                fig.colorbar(image, ax=ax)
        report.figure("vndf_chi2", fig, pd.DataFrame(table),
                      f"{data['config']}: histograms over phi (x) and cos theta (y) of the "
                      "stretched-frame directions")
    if table:
        report.table(pd.DataFrame(table))
    for data in recorded.values():
        if data is not None:
            report.provenance(data)


def pulled_back_section(report: Report) -> None:
    report.heading("Discrepancy of the RTL's samples pulled back to the unit square")
    recorded = {name: report.result(f"pulled_back_{name}", "pulled_back")
                for name in CONFIG_NAMES}
    table, spread = [], []
    for name, data in recorded.items():
        if data is None:
            continue
        for r in data["rows"]:
            table.append({"config": name, **{k: v for k, v in r.items()
                                             if k not in ("T2", "reference")}})
            spread += [{"alpha": r["alpha"], "view_deg": r["view_deg"], "set": f"RTL {name}",
                        "T2": v} for v in r["T2"]]
            if name == model.PAPER_CONFIG.name:
                spread += [{"alpha": r["alpha"], "view_deg": r["view_deg"],
                            "set": "reference (scipy)", "T2": v} for v in r["reference"]]
        rejected = sum(r["result"] == "reject" for r in data["rows"])
        report.summary.headlines.append((
            f"pulled-back discrepancy {name}", "T^2 excess " + ", ".join(
                f"{r['excess']:+.1%}" for r in data["rows"]) + f"; {rejected} of "
            f"{len(data['rows'])} rejected"))
    if not table:
        return
    spread_frame = pd.DataFrame(spread)
    views = list(dict.fromkeys(zip(spread_frame.alpha, spread_frame.view_deg, strict=True)))
    columns = 3
    rows = -(-len(views) // columns)
    fig, axes = plt.subplots(rows, columns, figsize=(12, 2.6 * rows), squeeze=False)
    for ax, (alpha, theta) in zip(axes.flat, views, strict=False):
        here = spread_frame[(spread_frame.alpha == alpha) & (spread_frame.view_deg == theta)]
        # the histograms share bins over the reference's range; a set far outside it (the
        # paper configuration's +48%) is drawn as its mean
        reference = here[here.set == "reference (scipy)"].T2
        low, high = (reference.min(), reference.max()) if len(reference) else \
            (here.T2.min(), here.T2.max())
        bins = np.linspace(low - 0.1 * (high - low), high + 0.1 * (high - low), 40)
        for name, group in here.groupby("set"):
            if group.T2.mean() > bins[-1]:
                ax.axvline(bins[-1], color="black", linestyle=":")
                ax.text(bins[-1], 0.5, f" {name}: mean {group.T2.mean():.2e} ->",
                        transform=ax.get_xaxis_transform(), fontsize=7, ha="right")
            else:
                ax.hist(group.T2, bins=bins, alpha=0.6, label=name)
        ax.set_title(f"alpha {alpha}, {theta:.0f} deg", fontsize=9)
        ax.tick_params(labelsize=7)
    for ax in list(axes.flat)[len(views):]:
        ax.set_visible(False)
    axes[0][0].legend(fontsize=7)
    report.figure("pulled_back_discrepancy", fig, spread_frame,
                  "Squared L2-star discrepancy T^2 per pixel of the pulled-back RTL samples, "
                  "beside independent reference scrambles")
    report.text("Each pixel's samples, mapped back through the float64 inverse of the cap map, "
                "should be its scrambled Sobol net: mean squared L2-star discrepancy against "
                "scipy's scrambled Sobol (one-sided Welch, Sidak over the grid). The paper "
                "configuration's excess is its 10-bit bin-centre sin/cos table "
                "(tests/test_sample_discrepancy.py predicts it to 1%).")
    report.table(pd.DataFrame(table))
    for data in recorded.values():
        if data is not None:
            report.provenance(data)


def config_sweep_section(report: Report) -> None:
    report.heading("Samples per pixel each hardware configuration supports")
    data = report.result("config_sweep", "config_sweep")
    if data is None:
        return
    table = pd.DataFrame(data["rows"])
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for name, rows in table.groupby("config", sort=False):
        ax.loglog(rows.N, 1.0 + rows.T2_excess, marker="o", label=name)
    ax.axhline(1.1, color="grey", linestyle=":", linewidth=1)
    ax.set_xlabel("samples per pixel N")
    ax.set_ylabel("mean T^2 / reference")
    ax.legend(fontsize=8)
    report.figure("config_sweep", fig, table,
                  f"Pulled-back squared L2-star discrepancy against N per configuration "
                  f"(bit-exact model, {data['pixels']} pixels, alpha {data['alpha']}, "
                  f"{data['view_deg']:.0f} deg); a nearest-entry table of 2^LUT_BITS bins is "
                  "invisible to N = 2^LUT_BITS and grows as N^2 beyond")
    largest = data["largest_accepted"]
    report.summary.headlines.append(("largest N accepted", ", ".join(
        f"{name} {value or 'none'}" for name, value in largest.items())))
    report.table(pd.DataFrame([{"config": name, "largest N accepted": value or "none"}
                               for name, value in largest.items()]))
    report.provenance(data)


def bias_section(report: Report) -> None:
    report.heading("Bias: mean signed error against float64 caps")
    for name in CONFIG_NAMES:
        data = report.result(f"bias_{name}", "bias")
        if data is None:
            continue
        table = pd.DataFrame(data["rows"])
        worst = float(table["reach"].max())
        met = worst <= data["target"]
        report.text(f"{name}: {data['requests']} requests; |mean| + 99% interval reaches "
                    f"{worst:.3e} against the target {data['target']:.0e} "
                    f"({'met' if met else 'MISSED'})")
        report.table(table)
        report.summary.headlines.append((f"bias {name}", f"{worst:.2e} (target "
                                                         f"{data['target']:.0e})"))
        if not met:
            report.summary.failures.append(f"bias {name}: {worst:.3e} > {data['target']:.0e}")
        report.provenance(data)


def _method_heat_maps(cells: pd.DataFrame, names: list[str], measure: str,
                      limits: tuple[float, float] | None = None):
    """One panel per method: log10 of the measure over alpha (x) and view angle (y), white
    where it is 0 or not measured; limits fix the colour scale."""
    columns = 5
    rows = -(-len(names) // columns)
    alphas = sorted(cells["alpha"].unique())
    views = sorted(cells["view_degrees"].unique())
    fig, axes = plt.subplots(rows, columns, figsize=(3.2 * columns, 2.6 * rows), squeeze=False,
                             sharex=True, sharey=True)
    vmin, vmax = limits if limits else (None, None)
    for ax, name in zip(axes.flat, names, strict=False):
        own = cells[cells["method"] == name].pivot(index="view_degrees", columns="alpha",
                                                   values=measure)
        values = own.reindex(index=views, columns=alphas).to_numpy(dtype=float)
        with np.errstate(divide="ignore"):
            shown = np.log10(np.where(values > 0, values, np.nan))
        image = ax.imshow(shown, aspect="auto", origin="lower", cmap="magma", vmin=vmin,
                          vmax=vmax)
        ax.set_title(name, fontsize=8)
        ax.set_xticks(range(len(alphas)), [f"{a:.0e}" for a in alphas], fontsize=6,
                      rotation=90)
        ax.set_yticks(range(len(views)), [f"{v:g}" for v in views], fontsize=6)
        fig.colorbar(image, ax=ax)
    for ax in list(axes.flat)[len(names):]:
        ax.set_visible(False)
    fig.supxlabel("alpha")
    fig.supylabel("view angle (degrees)")
    return fig


def stability_section(report: Report) -> None:
    """The maps of nox -s stability where that ran, else the gate's slice."""
    report.heading("Where methods fail: stability maps")
    data = results.read("stability_full") or report.result("stability_gate", "stability")
    if data is None:
        return
    cells = pd.DataFrame(data["cells"])
    names = list(data["methods"])
    for measure in stability.MEASURES:
        report.figure(f"stability_{measure}", _method_heat_maps(cells, names, measure),
                      cells[["method", "alpha", "view_degrees", measure]],
                      f"log10 of {measure} ({stability.FAILURE_RULES[measure][1]}; white: 0 "
                      f"or not measured), {data['grid']} grid, seed {data['seed']}")
    chi2 = pd.DataFrame(data["chi2"])
    report.figure("stability_chi2", _method_heat_maps(chi2, names, "p_value", (-6, 0)), chi2,
                  f"log10 of the chi-square p-value of {int(chi2['samples'].iloc[0])} samples "
                  "against each mapping's own density (clipped at -6)")
    failures = pd.DataFrame(data["failures"])
    report.text(f"Where each method fails ({data['grid']} grid): the failing cells of each "
                "measure, the region they cover and the first values (the largest alpha, the "
                "smallest view angle) at which the failure appears. Views above 90 degrees are "
                "below the horizon, where the VNDF is not defined (the caller flips or rejects).")
    report.table(failures)
    report.summary.headlines.append((
        "stability", f"{len(failures)} failure regions over {len(names)} methods "
                     f"({data['grid']} grid)"))
    report.provenance(data)


def scrambles_section(report: Report) -> None:
    """The comparison of nox -s stability where that ran, else the gate's."""
    report.heading("Scrambles: the paper's Laine-Karras hash against a better hash and true "
                   "nested uniform scrambling")
    data = results.read("scrambles_full") or report.result("scrambles_gate", "scrambles")
    if data is None:
        return
    fig, axes = plt.subplots(1, len(scrambles.INTEGRANDS), figsize=(12, 4), squeeze=False)
    table = []
    for ax, integrand in zip(axes[0], scrambles.INTEGRANDS, strict=True):
        for curve in (c for c in data["curves"] if c["integrand"] == integrand):
            ax.loglog(curve["counts"], curve["rmse"], marker=".",
                      label=f"{curve['scramble']} (slope {curve['slope']:.2f})")
            table += [{"scramble": curve["scramble"], "integrand": integrand, "N": n,
                       "rmse": r, "rmse_se": se} for n, r, se in
                      zip(curve["counts"], curve["rmse"], curve["rmse_se"], strict=True)]
        ax.set_title(integrand)
        ax.set_xlabel("N")
        ax.legend(fontsize=8)
    axes[0][0].set_ylabel(f"RMSE over {data['sizes']['randomisations']} randomisations")
    report.figure("scrambles_rmse", fig, pd.DataFrame(table),
                  "RMSE of smooth integrands on the scrambled 2-D Sobol net against N")
    report.table(pd.DataFrame(data["rows"]))
    worse = [w for w in data["worse"] if w["worse_from_n"] is not None]
    report.text("A hash is worse than nested uniform scrambling from the N at which its RMSE "
                "stays above the reference's by 3 standard errors: "
                + ("; ".join(f"{w['scramble']} on {w['integrand']} from N = {w['worse_from_n']}"
                             for w in worse) if worse else
                   f"neither hash is, on either integrand, up to N = "
                   f"2^{data['sizes']['log2_max']}") + ". Neighbour correlations are the mean "
                "square of the correlation of u0 between adjacent pixels (independence: "
                f"{data['independent_corr_square']:.2g}).")
    report.summary.headlines.append((
        "scrambles", "LK hash measurably worse from N = "
        + (str(min(w["worse_from_n"] for w in worse if w["scramble"] == "laine_karras"))
           if any(w["scramble"] == "laine_karras" for w in worse) else "never")
        + f" (to 2^{data['sizes']['log2_max']})"))
    report.provenance(data)


def samplers_section(report: Report) -> None:
    """nox -s bench's samplers benchmark, where it ran on this machine (not part of the gate)."""
    data = results.read("samplers_bench")
    if data is None:
        return
    report.heading("Software beside hardware: samples/s against accuracy")
    table = pd.DataFrame(data["rows"])
    fig, ax = plt.subplots(figsize=(8, 5))
    for row in data["rows"]:
        accuracy, rate = row["angle_p999"], row["samples_per_s"]
        if not (np.isfinite(accuracy) and np.isfinite(rate)) or accuracy <= 0:
            continue
        ax.scatter(accuracy, rate)
        ax.annotate(row["method"], (accuracy, rate), fontsize=7)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("angle error, 99.9th percentile (rad), against its mapping's float64 golden")
    ax.set_ylabel("samples/s (median of interleaved repeats)")
    report.figure("samplers", fig, table,
                  "every sampler on this machine (rows without a finite figure are in the table "
                  "only: float64 against itself, Mitsuba's mapping without a golden, FPGA rows "
                  "without a committed Fmax)")
    report.table(table)
    report.provenance(data)


def _front_line(ax, front: pd.DataFrame, y: str) -> None:
    """The Pareto front's members joined in cost order and named."""
    ordered = front.sort_values("DSP48E1")
    ax.plot(ordered.DSP48E1, ordered[y], color="black", linewidth=1, zorder=1)
    for _, row in ordered.iterrows():
        ax.annotate(row.config, (row.DSP48E1, row[y]), fontsize=6, xytext=(3, 3),
                    textcoords="offset points")


def cost_accuracy_section(report: Report) -> None:
    """The configuration sweep (stats/sweep.py, nox -s sweep): committed rows of this RTL and
    model, the Pareto front, which configuration to build per sample budget, and the advisor's
    committed advice for every shipped scene."""
    report.heading("Speed against accuracy: every configuration, its cost and its accuracy")
    rows = sweep.rows()
    table = pd.DataFrame(rows)
    missing_cost = int(table.DSP48E1.isna().sum())
    missing_accuracy = int(table.bias_worst.isna().sum())
    if missing_cost or missing_accuracy:
        report.summary.warnings.append(
            f"configuration sweep: {missing_cost} of {len(table)} configurations without a "
            f"current cost, {missing_accuracy} without accuracy (nox -s sweep)")
    known = table.dropna(subset=["DSP48E1", "bias_worst"]).copy()
    front_names = sweep.pareto_front(rows)
    if known.empty:
        report.text("No configuration has both a current cost and accuracy: run nox -s sweep.")
    else:
        max_n = sweep.FULL.detect_log2[-1]
        known["N* (never: plotted at 2^(max+1))"] = [
            float(2 ** (max_n + 1)) if pd.isna(n) else float(n) for n in known.n_star]
        known["on front"] = known.config.isin(front_names)
        front = known[known["on front"]]
        fig, axes = plt.subplots(1, 3, figsize=(15, 4.8))
        panels = (("N* (never: plotted at 2^(max+1))", "chi-square detectability N*"),
                  ("bias_worst", "|bias| + 99% interval (worst component)"),
                  ("angle_p999_rad", "angle error p99.9 (rad)"))
        for ax, (column, label) in zip(axes, panels, strict=True):
            ax.scatter(known.DSP48E1, known[column], c=np.where(known["on front"], "C3", "C0"),
                       s=18, zorder=2)
            _front_line(ax, front, column)
            ax.set_yscale("log")
            ax.set_xlabel("DSP48E1 (xc7, ggx_vndf)")
            ax.set_ylabel(label)
        axes[0].axhline(2.0**max_n, color="grey", linestyle=":", linewidth=1)
        fig.tight_layout()
        report.figure("cost_accuracy", fig, table,
                      f"every configuration of the sweep a point (red: the Pareto front over "
                      f"DSP48E1, LUT, bias and N*, joined and named); N* at alpha "
                      f"{sweep.DETECT_ALPHA}, {sweep.DETECT_VIEW_DEG:.0f} deg, doubling to "
                      f"2^{max_n}")
        placed = known.dropna(subset=["samples_per_s_per_dsp"])
        if not placed.empty:
            fig, ax = plt.subplots(figsize=(7, 4.5))
            ax.scatter(placed.bias_worst, placed.samples_per_s_per_dsp / 1e6)
            for _, row in placed.iterrows():
                ax.annotate(row.config, (row.bias_worst, row.samples_per_s_per_dsp / 1e6),
                            fontsize=6)
            ax.set_xscale("log")
            ax.set_xlabel("|bias| + 99% interval")
            ax.set_ylabel("M samples/s per DSP48E1 (ECP5 Fmax x 1 per clock)")
            report.figure("throughput_per_dsp", fig,
                          placed[["config", "DSP48E1", "fmax_mhz", "samples_per_s_per_dsp",
                                  "bias_worst"]],
                          "throughput per DSP against bias, the configurations placed by "
                          "nextpnr (ggx_vndf alone, seed 1; the tops' Fmax is in the "
                          "synthesis table)")
            if len(placed) < len(known):
                unplaced = sorted(set(known.config) - set(placed.config))
                report.summary.warnings.append(
                    f"configuration sweep: {len(placed)} of {len(known)} configurations placed, "
                    f"so the samples/s per DSP chart lacks {', '.join(unplaced)} "
                    "(python -m sampler_uvm.stats.sweep, without --no-place)")
        else:
            report.summary.warnings.append(
                "configuration sweep: no configuration placed at this RTL, so no samples/s "
                "per DSP chart (python -m sampler_uvm.stats.sweep, without --no-place)")
        believed = known[known.n_star_believed.astype(bool) | known.n_star.isna()]
        if len(believed) < len(known):
            report.summary.warnings.append(
                f"configuration sweep: {len(known) - len(believed)} N* not believed (the golden "
                "rejected at the same N)")
        advised = {name: item for name, item in _current_advice().items() if item}
        if advised:
            report.text("What to build, by the scenes' own tests (the image error against the "
                        "golden's under the scene's budget, a fraction of the estimator's own "
                        "error, bias included): "
                        + "; ".join(f"{name} at {item['spp']} spp: {item['advised'] or 'none'}"
                                    for name, item in advised.items()) + ".")
        report.text("Without an integrand, by the distribution tests alone (the cheapest by "
                    "DSP48E1, then LUT, whose pulled-back test accepts that many samples per "
                    "pixel and whose chi-square does not detect it at that N; bias shown, not "
                    "judged, and it is what the scenes past a few spp reject): "
                    + "; ".join(sweep.budget_advice(rows))
                    + f". Pareto front: {', '.join(front_names)}.")
    report.table(table)
    _advice_section(report)
    report.text("Cost is ggx_vndf's (every multiplier of the top; the rest of the top is the "
                "same in every configuration), one nextpnr seed; accuracy from the bit-exact "
                "model. Reproduce: nox -s sweep (resumable: it redoes only stale rows).")


def _current_advice() -> dict[str, dict | None]:
    """Each shipped scene's recorded advice where it is current (None: stale or never run)."""
    table = sweep.load_table()
    keys = advise.current_keys()
    current: dict[str, dict | None] = {}
    for path in scenes.shipped():
        scene = scenes.load(path)
        recorded = table.get("advice", {}).get(scene.name)
        current[scene.name] = (recorded if recorded is not None
                               and recorded["key"] == advise.advice_key(scene, keys) else None)
    return current


def _advice_section(report: Report) -> None:
    for name, recorded in _current_advice().items():
        if recorded is None:
            report.text(f"Scene {name}: no current advice (nox -s advise -- scenes/{name}.toml).")
            continue
        judged = recorded["judged"]
        if recorded["advised"] is None:
            verdict = "no configuration passes"
        elif len(judged) == 1:
            verdict = f"advised {recorded['advised']}, the cheapest swept: every one passes"
        else:
            verdict = (f"advised {recorded['advised']}; the next cheaper, "
                       f"{judged[-2]['config']}, fails, and so does every cheaper one judged"
                       + (f" (the next cheaper on the Pareto front: "
                          f"{recorded['next_cheaper_on_front']})"
                          if recorded.get("next_cheaper_on_front") else ""))
        report.text(f"Scene {name} ({recorded['spp']} spp, budget {recorded['budget']:g} x the "
                    f"estimator's RMSE {recorded['estimator_rmse']:.3g}, {recorded['pixels']} "
                    f"pixels, seed {recorded['seed']}): {verdict}. Reproduce: "
                    f"{recorded['reproduce']}")
        report.table(pd.DataFrame(judged))
        report.summary.headlines.append((f"advice {name}", recorded["advised"] or "none"))


def _critical_path_text(path: dict | None) -> str:
    """What binds a block's clock: from register to register, the RTL lines, logic / routing."""
    if not path:
        return ""
    through = f" via {', '.join(path['through'])}" if path["through"] else ""
    return (f"{path['from']} -> {path['to']}{through} ({path['ns']:.1f} ns: "
            f"{path['logic_ns']:.1f} logic, {path['routing_ns']:.1f} routing)")


def synthesis_section(report: Report) -> None:
    """The committed synthesis figures of this RTL (measurements/synthesis.json, nox -s synth): each
    block's row, '-' where the RTL changed since it was synthesised, and the tops' targets."""
    report.heading("Synthesis: cost and clock of each block, and the tops' targets")
    rows = synth.current_rows()
    blocks: list[dict[str, Any]] = []
    for name, row in rows.items():
        if row is None:
            blocks.append({"block": name, "status": "stale or never run (nox -s synth -- "
                                                    f"--only {name})"})
            continue
        blocks.append({"block": name, "status": "current", **{f"xc7 {k}": v for k, v in
                                                              row["xc7"].items()},
                       **{f"ecp5 {k}": v for k, v in row["ecp5"].items()},
                       "Fmax MHz": row.get("fmax_mhz"), "LATENCY": row.get("latency"),
                       "critical path": _critical_path_text(row.get("critical_path"))})
    report.table(pd.DataFrame(blocks))
    targets = pd.DataFrame(synth.target_rows(rows))
    report.table(targets)
    stale = sum(row is None for row in rows.values())
    if stale:
        report.summary.warnings.append(f"synthesis: {stale} of {len(rows)} blocks have no "
                                       "figures for this RTL (nox -s synth)")
    report.summary.headlines.append(("synthesis targets met", f"{int(targets.met.sum())} of "
                                                              f"{len(targets)}"))


def mutation_section(report: Report) -> None:
    """The last mutation session's table (nox -s mutants), when there is one: it runs on its own,
    not in the regression, so its absence leaves the verdict alone."""
    report.heading("Mutation testing")
    data = results.read("mutants")
    if data is None:
        report.text("No mutation session recorded (nox -s mutants).")
        return
    counts = data["counts"]
    report.text(f"{len(data['rows'])} run of {data.get('sampled', len(data['rows']))} sampled "
                f"from {data['candidates']} generated mutants (seed "
                f"{data['seed']}): killed {counts['killed']}, timeout {counts['timeout']}, "
                f"survived {counts['survived']}, equivalent {counts.get('equivalent', 0)}, "
                f"stillborn {counts['stillborn']}; kill rate {data['kill_rate']:.1%} of those "
                f"that build and are not proven equivalent (by induction or to a bound: the "
                f"detail says which). Reproduce: {data['reproduce']}")
    report.table(pd.DataFrame(data["rows"]))
    report.summary.headlines.append(("mutants killed", f"{data['kill_rate']:.1%}"))


def mutant_catalogue_section(report: Report) -> None:
    """The curated catalogue's last run (nox -s mutants -- --catalogue): every test that killed
    each mutant. It runs on its own, so its absence leaves the verdict alone."""
    report.heading("Curated mutants")
    data = results.read("mutant_catalogue")
    if data is None:
        report.text("No catalogue run recorded (nox -s mutants -- --catalogue).")
        return
    killed = sum(row["verdict"] == "killed" for row in data["rows"])
    report.text(f"{killed} of {len(data['rows'])} curated mutants killed as required (by two "
                f"tests or more, or one where the entry says why). Reproduce: "
                f"{data['reproduce']}")
    report.table(pd.DataFrame(data["rows"]))


def formal_section(report: Report) -> None:
    """The proofs (tests/test_formal.py, flow/formal.py): each block's proof and covers, then the
    curated mutants each proof must fail on from reset."""
    report.heading("Proofs")
    rows = [data for name in formal.PROOFS for mode in formal.PROOF_MODES
            if (data := results.read(f"formal_{name}_{mode}")) is not None]
    if not rows:
        report.text("No proof recorded (nox -s formal, or tests/test_formal.py).")
        return
    columns = ["proof", "block", "properties", "mode", "engine", "result", "depth", "seconds"]
    report.table(pd.DataFrame(rows)[columns])
    proven = sum(row["result"] == "PASS" for row in rows)
    report.summary.headlines.append(("proofs and covers", f"{proven} of {len(rows)} pass"))
    mutants = [data for m in formal.load_mutants()
               if (data := results.read(f"formal_mutant_{m.name}")) is not None]
    if mutants:
        caught = sum(row["result"] == "FAIL" and row["trace"] is not None for row in mutants)
        report.text(f"{caught} of {len(mutants)} curated mutants (flow/catalogue.toml) fail "
                    f"their proof from reset, each with its counterexample trace.")
        report.table(pd.DataFrame(mutants)[["mutant", "kind", "proof", "edit", "result",
                                             "detail"]])


def convergence_section(report: Report) -> None:
    report.heading("Convergence")
    recorded = {name: report.result(f"convergence_{name}", "convergence")
                for name in CONFIG_NAMES}
    present = [d for d in recorded.values() if d is not None]
    if not present:
        return
    fig, ax = plt.subplots(figsize=(7, 4))
    table = []
    golden_drawn = False
    for data in present:
        for curve in data["curves"]:
            is_rtl = curve["method"] == "RTL"
            if not is_rtl and golden_drawn:
                continue
            label = f"RTL {data['config']}" if is_rtl else curve["method"]
            ax.loglog(curve["counts"], curve["rmse"], marker=".",
                      label=f"{label} (slope {curve['slope']:.2f})")
            table += [{"method": label, "N": int(c), "rmse": r}
                      for c, r in zip(curve["counts"], curve["rmse"], strict=True)]
        golden_drawn = True
        rtl = next(c for c in data["curves"] if c["method"] == "RTL")
        report.summary.headlines.append((f"convergence RTL {data['config']}",
                                         f"slope {rtl['slope']:+.2f}, F-test against the "
                                         f"golden p {data['f_test_p']:.2f} ({data['result']})"))
    ax.set_xlabel("samples per pixel")
    ax.set_ylabel(f"RMSE over {present[0]['pixels']} pixels")
    ax.legend(fontsize=8)
    report.figure("convergence", fig, pd.DataFrame(table),
                  f"RMSE of E[exp(m.d)] under the VNDF (alpha {present[0]['alpha']:.2f}, "
                  f"{present[0]['view_deg']:.0f} deg; reference {present[0]['reference']:.10f} "
                  "by extrapolated quadrature)")
    for data in present:
        report.provenance(data)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run", default="latest")
    parser.add_argument("--env", type=Path, default=Path("build") / "env")
    parser.add_argument("--require-pass", action="store_true",
                        help="exit 1 unless the verdict is PASS (the main job's status)")
    args = parser.parse_args()
    report = Report(REPORTS_DIR / args.run)
    regression_section(report, args.env)
    tests_section(report)
    coverage_section(report, args.env)
    latency_section(report, args.env)
    for section in (sampling_section, chi2_section, pulled_back_section, config_sweep_section,
                    convergence_section, bias_section, stability_section, scrambles_section,
                    samplers_section, cost_accuracy_section, synthesis_section,
                    mutation_section, mutant_catalogue_section, formal_section):
        section(report)
    path = report.write("sampler-uvm report: " + args.run)
    print(f"report: {path}; verdict {report.summary.verdict}")
    for item in report.summary.failures + report.summary.missing:
        print(f"  {item}")
    return 1 if args.require_pass and report.summary.verdict != "PASS" else 0


if __name__ == "__main__":
    sys.exit(main())
