"""The merged functional coverage: bins in order, cross heat maps."""

from __future__ import annotations

import json
from pathlib import Path

import yaml

from sampler_uvm.coverage.goals import unmet_goals
from sampler_uvm.reports import coverage_html
from sampler_uvm.reports.page import Report


def coverage_section(report: Report, env_dir: Path) -> None:
    report.heading("Functional coverage")
    merged = env_dir / "coverage" / "merged.yml"
    if not merged.exists():
        report.summary.missing.append(f"coverage: no {merged} (nox -s regression)")
        report.text(f"No merged coverage database at {merged}.")
        return
    database = yaml.safe_load(merged.read_text())
    missing = unmet_goals(database)
    regression = json.loads((env_dir / "regression.json").read_text()) \
        if (env_dir / "regression.json").exists() else {}
    judged = not regression.get("soak") and bool(regression.get("coverage", {}).get("runs"))
    if missing and judged:
        report.summary.failures.append(f"coverage: {len(missing)} bins below goal")
    bins = sum(len(e["bins:_hits"]) for e in database.values()
               if isinstance(e, dict) and "bins:_hits" in e)
    report.summary.headlines.append(("functional coverage", f"{bins - len(missing)} of {bins} "
                                     "bins at goal"))
    report.sections.append(coverage_html.coverage_html(database))
