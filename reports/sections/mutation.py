"""The mutation session's verdicts and kill rate."""

from __future__ import annotations

import pandas as pd

from sampler_uvm.reports import results
from sampler_uvm.reports.page import Report


def mutation_section(report: Report) -> None:
    """The last mutation session's table (nox -s mutants), when there is one: it runs on its own,
    not in the regression, so its absence leaves the verdict alone."""
    report.heading("Mutation testing")
    data = results.read("mutants")
    if data is None:
        report.text("No mutation session recorded (nox -s mutants).")
        return
    counts = data["counts"]
    report.text(f"{len(data['rows'])} run of {data.get('sampled', len(data['rows']))} sampled "
                f"from {data['candidates']} generated mutants (seed "
                f"{data['seed']}): killed {counts['killed']}, timeout {counts['timeout']}, "
                f"survived {counts['survived']}, equivalent {counts.get('equivalent', 0)}, "
                f"stillborn {counts['stillborn']}; kill rate {data['kill_rate']:.1%} of those "
                f"that build and are not proven equivalent (by induction or to a bound: the "
                f"detail says which). Reproduce: {data['reproduce']}")
    report.table(pd.DataFrame(data["rows"]))
    report.summary.headlines.append(("mutants killed", f"{data['kill_rate']:.1%}"))
