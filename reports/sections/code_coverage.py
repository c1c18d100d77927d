"""Code coverage beside the functional bins: Verilator's line and toggle coverage per RTL module
with the lines never run, from nox -s code_coverage (its regression of coverage builds)."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from sampler_uvm.reports.page import Report

CODE_COVERAGE_FILE = Path("build") / "env-code-coverage" / "code_coverage.json"


def code_coverage_section(report: Report, path: Path = CODE_COVERAGE_FILE) -> None:
    report.heading("Code coverage (Verilator line and toggle)")
    if not path.is_file():
        report.text(f"No code coverage at {path}: nox -s code_coverage runs the regression on "
                    "coverage builds (the default regression carries no counters).")
        return
    data = json.loads(path.read_text())
    rows = []
    for name, module in data["modules"].items():
        row = {"module": name}
        for kind in ("line", "toggle"):
            points, hit = module["points"][kind], module["hit"][kind]
            row[f"{kind} hit"] = f"{hit}/{points}"
            row[f"{kind} %"] = round(100 * hit / points, 1) if points else None
        row["uncovered lines"] = ", ".join(map(str, module["uncovered_lines"]))
        rows.append(row)
    report.text(f"Merged over {data['runs']} Verilator runs; Icarus runs contribute functional "
                "coverage only. A header's functions count as lines in every module that "
                "includes them, and the constant ones (sampler_latency.vh's latencies, evaluated "
                "at elaboration) as lines never run.")
    report.table(pd.DataFrame(rows))
