"""Each output component's bias against its target."""

from __future__ import annotations

import pandas as pd

from sampler_uvm.reports.page import CONFIG_NAMES, Report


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
