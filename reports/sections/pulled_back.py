"""The pulled-back discrepancy test."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from sampler_uvm.dut import model
from sampler_uvm.reports.page import CONFIG_NAMES, Report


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
