"""RMSE against samples per pixel."""

from __future__ import annotations

import matplotlib.pyplot as plt
import pandas as pd

from sampler_uvm.reports.page import CONFIG_NAMES, Report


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
                                         f"golden to N = {data['judged_to']} p "
                                         f"{data['f_test_p']:.2f} "
                                         f"({data['result']})"))
    ax.set_xlabel("samples per pixel")
    ax.set_ylabel(f"RMSE over {present[0]['pixels']} pixels")
    ax.legend(fontsize=8)
    report.figure("convergence", fig, pd.DataFrame(table),
                  f"RMSE of E[exp(m.d)] under the VNDF (alpha {present[0]['alpha']:.2f}, "
                  f"{present[0]['view_deg']:.0f} deg; reference {present[0]['reference']:.10f} "
                  "by extrapolated quadrature)")
    for data in present:
        report.provenance(data)
