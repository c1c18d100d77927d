"""Every test's outcome."""

from __future__ import annotations

import pandas as pd

from sampler_uvm.reports import results
from sampler_uvm.reports.page import Report


def tests_section(report: Report) -> None:
    report.heading("Tests")
    data = report.result(results.OUTCOMES, results.OUTCOMES)
    if data is None:
        return
    tests = data["tests"]
    counts = pd.Series([t["outcome"] for t in tests.values()]).value_counts().to_dict()
    report.summary.headlines.append(("tests", ", ".join(f"{v} {k}" for k, v in counts.items())
                                     + f" (seed {data['seed']}, finished {data['finished']})"))
    bad = {name: t for name, t in tests.items() if t["outcome"] == "failed"}
    report.summary.failures += [f"test {name}: python -m pytest '{name}' --sampler-seed "
                                f"{data['seed']}" for name in bad]
    order = {"failed": 0, "skipped": 1, "passed": 2}
    report.table(pd.DataFrame(
        [{"test": name, "outcome": t["outcome"], "seconds": t["seconds"]}
         for name, t in sorted(tests.items(), key=lambda item: order[item[1]["outcome"]])]))
