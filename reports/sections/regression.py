"""The environment regression's pass/fail table."""

from __future__ import annotations

import json
from datetime import UTC, datetime
from pathlib import Path

import pandas as pd

from sampler_uvm.dut import model
from sampler_uvm.reports.page import Report, git_revision


def regression_section(report: Report, env_dir: Path) -> None:
    report.heading("Run")
    summary_file = env_dir / "regression.json"
    regression = json.loads(summary_file.read_text()) if summary_file.exists() else None
    rows = regression["runs"] if regression else []
    report.table(pd.DataFrame([
        ("git revision", git_revision()),
        ("built", datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")),
        ("seeds", ", ".join(map(str, sorted({r["seed"] for r in rows}))) or "-"),
        ("simulators", ", ".join(sorted({r["simulator"] for r in rows})) or "-"),
        ("RTL configurations", f"paper {model.PAPER_CONFIG.parameters}, high precision "
                               f"{model.HIGH_PRECISION_CONFIG.parameters}"),
    ], columns=["item", "value"]))
    if regression is None:
        report.summary.missing.append(f"regression: no {summary_file} (nox -s regression)")
        report.text(f"No regression summary at {summary_file}: run nox -s regression first.")
        return
    failed = [r for r in rows if not r["passed"]]
    report.summary.failures += [f"regression {r['case']} seed {r['seed']}: reproduce "
                                f"{r['reproduce']}" for r in failed]
    report.summary.warnings += regression["warnings"]
    report.summary.headlines.append(("environment regression",
                                     f"{len(rows) - len(failed)} of {len(rows)} runs passed"))
    for warning in regression["warnings"]:
        report.text(f"WARNING: {warning}")
    frame = pd.DataFrame(sorted(rows, key=lambda r: r["passed"]))
    columns = ["case", "seed", "rtl", "passed", "seconds", "beats_per_cycle",
               "sink_ready_fraction", "reproduce", "rerun"]
    frame = frame[[c for c in columns if c in frame]]
    frame["passed"] = frame["passed"].map({True: "PASS", False: "FAIL"})
    report.table(frame)
