"""The Owen scrambles compared."""

from __future__ import annotations

import matplotlib.pyplot as plt
import pandas as pd

from sampler_uvm.reports import results
from sampler_uvm.reports.page import Report
from sampler_uvm.stats import scrambles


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
