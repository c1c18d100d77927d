"""The curated mutants and every test that killed each."""

from __future__ import annotations

import pandas as pd

from sampler_uvm.reports import results
from sampler_uvm.reports.page import Report


def mutant_catalogue_section(report: Report) -> None:
    """The curated catalogue's last run (nox -s mutants -- --catalogue): every test that killed
    each mutant. It runs on its own, so its absence leaves the verdict alone."""
    report.heading("Curated mutants")
    data = results.read("mutant_catalogue")
    if data is None:
        report.text("No catalogue run recorded (nox -s mutants -- --catalogue).")
        return
    killed = sum(row["verdict"] == "killed" for row in data["rows"])
    report.text(f"{killed} of {len(data['rows'])} curated mutants killed as required (by two "
                f"tests or more, or one where the entry says why). Reproduce: "
                f"{data['reproduce']}")
    report.table(pd.DataFrame(data["rows"]))
