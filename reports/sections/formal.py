"""The proofs, their covers and the curated mutants against them."""

from __future__ import annotations

import pandas as pd

from sampler_uvm.flow import formal
from sampler_uvm.reports import results
from sampler_uvm.reports.page import Report


def formal_section(report: Report) -> None:
    """The proofs (tests/test_formal.py, flow/formal.py): each block's proof and covers, the
    curated mutants each proof must fail on from reset, and their counterexamples replayed
    through the environment."""
    report.heading("Proofs")
    rows = [data for name in formal.PROOFS for mode in formal.PROOF_MODES
            if (data := results.read(f"formal_{name}_{mode}")) is not None]
    if not rows:
        report.text("No proof recorded (nox -s formal, or tests/test_formal.py).")
        return
    columns = ["proof", "block", "properties", "mode", "engine", "result", "depth", "seconds"]
    report.table(pd.DataFrame(rows)[columns])
    proven = sum(row["result"] == "PASS" for row in rows)
    report.summary.headlines.append(("proofs and covers", f"{proven} of {len(rows)} pass"))
    mutants = [data for m in formal.load_mutants()
               if (data := results.read(f"formal_mutant_{m.name}")) is not None]
    if mutants:
        caught = sum(row["result"] == "FAIL" and row["trace"] is not None for row in mutants)
        report.text(f"{caught} of {len(mutants)} curated mutants (flow/catalogue.toml) fail "
                    f"their proof from reset, each with its counterexample trace.")
        report.table(pd.DataFrame(mutants)[["mutant", "kind", "proof", "edit", "result",
                                             "detail"]])
    replays = [data for m in formal.load_mutants()
               if (data := results.read(f"formal_replay_{m.name}")) is not None]
    if replays:
        agreed = sum(bool(row["mutant_findings"]) and not row["design_findings"]
                     for row in replays)
        report.text(f"{agreed} of {len(replays)} counterexamples replayed cycle for cycle through "
                    f"the environment (its profile's design built with the mutant) fail it, and "
                    f"pass on the design as it is.")
        table = pd.DataFrame([{"mutant": row["mutant"], "replayed on": row.get("replay", ""),
                               "cycles": row["cycles"],
                               "the environment on the mutant": "; ".join(row["mutant_findings"]),
                               "findings on the design": row["design_findings"]}
                              for row in replays])
        report.table(table)
