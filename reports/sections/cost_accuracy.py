"""The configuration sweep's cost against accuracy, its Pareto front and the scenes' advice."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from sampler_uvm.reports import results
from sampler_uvm.reports.page import Report
from sampler_uvm.stats import advise, lanes, scenes, sweep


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
    missing_support = int(table.impossible.isna().sum())
    if missing_cost or missing_accuracy or missing_support:
        report.summary.warnings.append(
            f"configuration sweep: {missing_cost} of {len(table)} configurations without a "
            f"current cost, {missing_accuracy} without accuracy, {missing_support} without "
            "support (nox -s sweep)")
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
        colours = np.where(known["on front"], "C3", "C0")
        # hollow: the configurations that emit impossible samples (no budget or scene takes them)
        emits = (known.impossible.fillna(0) > 0).to_numpy()
        for ax, (column, label) in zip(axes, panels, strict=True):
            ax.scatter(known.DSP48E1[~emits], known[column][~emits], c=colours[~emits], s=18,
                       zorder=2)
            ax.scatter(known.DSP48E1[emits], known[column][emits], facecolors="none",
                       edgecolors=colours[emits], s=18, zorder=2)
            _front_line(ax, front, column)
            ax.set_yscale("log")
            ax.set_xlabel("DSP48E1 (xc7, ggx_vndf)")
            ax.set_ylabel(label)
        axes[0].axhline(2.0**max_n, color="grey", linestyle=":", linewidth=1)
        fig.tight_layout()
        report.figure("cost_accuracy", fig, table,
                      f"every configuration of the sweep a point (red: the Pareto front over "
                      f"DSP48E1, LUT, bias, N* and the support, joined and named; hollow: it "
                      f"emits impossible samples on the support grid); N* at alpha "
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
        supported = known[known.impossible == 0]
        report.text(f"The support: {int((known.impossible > 0).sum())} of {len(known)} "
                    f"configurations emit impossible samples on the support grid "
                    f"(2^{sweep.SUPPORT_REQUESTS.bit_length() - 1} requests in each of its "
                    "cells; a failure at any spp, so neither the budgets nor the scenes below "
                    "take them); "
                    + (", ".join(f"{name} emits none" + (" (the visible guard: none behind "
                                                        "the view, proven)" if proven else "")
                                 for name, proven in zip(supported.config,
                                                         supported.visible_proven,
                                                         strict=True))
                       or "none is free of them") + ".")
        report.text("Without an integrand, by the distribution tests alone (the cheapest by "
                    "DSP48E1, then LUT, whose pulled-back test accepts that many samples per "
                    "pixel, whose chi-square does not detect it at that N and which emits no "
                    "impossible sample; bias shown, not judged, and it is what the scenes past "
                    "a few spp reject): "
                    + "; ".join(sweep.budget_advice(rows))
                    + f". Pareto front: {', '.join(front_names)}.")
    report.table(table)
    _software_peers(report)
    _advice_section(report)
    report.text("Cost is ggx_vndf's (every multiplier of the top; the rest of the top is the "
                "same in every configuration), one nextpnr seed; accuracy from the bit-exact "
                "model. Reproduce: nox -s sweep (resumable: it redoes only stale rows).")


def _software_peers(report: Report) -> None:
    """The samplers bench's figures for the software peers beside the tops (nox -s bench, where
    it ran on this machine)."""
    data = results.read(lanes.SAMPLERS_BENCH)
    if data is None:
        report.text("Software peers: no samplers bench on this machine (nox -s bench).")
        return
    peers = [row for row in data["rows"] if row.get("peer")]
    if not peers:
        report.text("Software peers: the samplers bench on this machine predates its peer "
                    "marks (nox -s bench).")
        return
    report.text("Beside the software a renderer would use instead (nox -s bench on this "
                "machine, each against the float64 of its own mapping): "
                + "; ".join(f"{row['method']} {row['samples_per_s']:.2e} samples/s, angle "
                            f"p99.9 {row['angle_p999']:.1e} rad, bias {row['bias_reach']:.1e}"
                            for row in peers) + ".")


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
            verdict = (f"advised {recorded['advised']}, the cheapest candidate"
                       + (" (every cheaper one emits impossible samples)"
                          if recorded.get("unsupported") else ": every one passes"))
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
