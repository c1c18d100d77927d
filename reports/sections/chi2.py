"""The VNDF chi-square heat maps and p-values."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from sampler_uvm.dut import model
from sampler_uvm.reports.page import CONFIG_NAMES, Report

CHI2_MAPS = [(0.05, 45.0), (0.5, 45.0), (0.9, 80.0)]  # grid points drawn as heat maps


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
