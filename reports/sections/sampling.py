"""The paper's Fig. 5 from RTL points, and discrepancy against N."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from sampler_uvm.reports.page import Report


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
