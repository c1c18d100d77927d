"""The samples per pixel each hardware configuration supports."""

from __future__ import annotations

import matplotlib.pyplot as plt
import pandas as pd

from sampler_uvm.reports.page import Report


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
