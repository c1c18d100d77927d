"""Impossible samples: half-vectors the VNDF gives no density (stats/support.py)."""

from __future__ import annotations

import pandas as pd

from sampler_uvm.reports import results
from sampler_uvm.reports.page import Report


def support_section(report: Report) -> None:
    """The sweep's configurations over the full grid where nox -s stability ran, else the gate's
    two tops on its 3 x 3 grid."""
    report.heading("Impossible samples: below the horizon or behind the view")
    data = results.read("support_full") or report.result("support_gate", "support")
    if data is None:
        return
    report.text("A half-vector below the horizon (h_z < 0) or behind the view's terminator "
                "(wi . h < 0) has no density under the VNDF: it is wrong at any sample count. "
                f"Each cell is {data['requests']} requests of the pipeline (the compiled model "
                "on the hardware's scrambled Sobol points), the sign taken exactly on the Q1.31 "
                "integers; where there are any, the deepest wi . h and the smallest u1 of one.")
    for line in data["summary"]:
        report.text(line)
    cells = pd.DataFrame(data["cells"])
    report.table(cells[cells["impossible"] > 0])
    impossible = int(cells["impossible"].sum())
    report.summary.headlines.append((
        "impossible samples", f"{impossible} in {int(cells['requests'].sum())} "
                              f"({cells['config'].nunique()} configurations)"))
    report.provenance(data)
