"""Trends across commits (reports/history.py): the runs' pass rate, each cover point group's
share of bins at goal and the tests passed, against the commits of the history file; a drop
since the previous record of its kind is a warning at the top of the report."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import pandas as pd

from sampler_uvm.reports import history
from sampler_uvm.reports.page import Report


def history_section(report: Report, history_file: Path = history.HISTORY_FILE) -> None:
    report.heading("Trends across commits")
    try:
        entries = history.load(history_file)
    except ValueError as error:
        report.summary.missing.append(f"history: {error}")
        report.text(str(error))
        return
    if not entries:
        report.text(f"No history at {history_file}: each nox -s regression and each passing "
                    "gate appends a record (reports/history.py).")
        return
    rows = []
    for number, entry in enumerate(entries, 1):
        coverage = entry.get("coverage", {})
        rows.append({"record": number, "kind": entry["kind"], "commit": entry["commit"],
                     "date": entry["date"], "seconds": entry.get("seconds"),
                     "runs passed": history.pass_rate(entry),
                     "tests passed": entry.get("tests", {}).get("passed"),
                     "tests failed": entry.get("tests", {}).get("failed"),
                     "bins at goal (mean share)":
                         round(sum(coverage.values()) / len(coverage), 4) if coverage else None})
    table = pd.DataFrame(rows)
    fig, (rates, tests) = plt.subplots(1, 2, figsize=(11, 3.5))
    for kind, marker in zip(history.KINDS, "os", strict=True):
        mine = table[table["kind"] == kind]
        if mine.empty:
            continue
        rates.plot(mine["record"], mine["runs passed"], marker=marker, label=f"{kind}: runs passed")
        rates.plot(mine["record"], mine["bins at goal (mean share)"], marker=marker,
                   linestyle="--", label=f"{kind}: bins at goal")
        tests.plot(mine["record"], mine["tests passed"], marker=marker, label=f"{kind}")
    rates.set(xlabel="record (commit in the table)", ylabel="share", ylim=(0, 1.05))
    tests.set(xlabel="record (commit in the table)", ylabel="tests passed")
    rates.legend(fontsize=7)
    tests.legend(fontsize=7)
    report.figure("history", fig, table, f"{len(entries)} records of {history_file}")
    report.table(table)
    for line in history.drops(entries):
        report.summary.warnings.append(f"history: {line}")
        report.text(f"DROP {line}")
