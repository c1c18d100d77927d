"""The report a reviewer reads: reports/<run>/index.html, one self-contained file (no web fonts,
scripts or styles from the network; figures inline as PNG), with a CSV beside every figure.

    python -m sampler_uvm.reports.build_report [--run NAME] [--env build/env] [--require-pass]

It computes nothing of its own: it renders what the regression wrote (build/env/regression.json,
the merged coverage database, each run's latencies) and what the tests recorded
(build/results/, see reports/results.py): the outcome of every test, the paper's Fig. 5 and
discrepancy against N from RTL points, the VNDF chi-square heat maps and p-values, the
pulled-back discrepancy test, the samples per pixel each hardware configuration supports and
the convergence plot, each with the seed and command of the test that asserted it. A summary
at the top gives the verdict, the failing and missing items first, and the headline figures.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from sampler_uvm.reports.page import REPORTS_DIR, Report
from sampler_uvm.reports.sections import (
    bias,
    chi2,
    code_coverage,
    config_sweep,
    convergence,
    cost_accuracy,
    formal,
    functional_coverage,
    history,
    latency,
    mutant_catalogue,
    mutation,
    outcomes,
    pulled_back,
    regression,
    samplers,
    sampling,
    scrambles,
    stability,
    support,
    synthesis,
)

# the sections of what the tests recorded, in the page's order (the runs' sections come first)
RECORDED_SECTIONS = (sampling.sampling_section, chi2.chi2_section, pulled_back.pulled_back_section,
                     config_sweep.config_sweep_section, convergence.convergence_section,
                     bias.bias_section, stability.stability_section, support.support_section,
                     scrambles.scrambles_section, samplers.samplers_section,
                     cost_accuracy.cost_accuracy_section,
                     synthesis.synthesis_section, mutation.mutation_section,
                     mutant_catalogue.mutant_catalogue_section, formal.formal_section)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run", default="latest")
    parser.add_argument("--env", type=Path, default=Path("build") / "env")
    parser.add_argument("--require-pass", action="store_true",
                        help="exit 1 unless the verdict is PASS (the main job's status)")
    args = parser.parse_args()
    report = Report(REPORTS_DIR / args.run)
    regression.regression_section(report, args.env)
    outcomes.tests_section(report)
    functional_coverage.coverage_section(report, args.env)
    code_coverage.code_coverage_section(report)
    latency.latency_section(report, args.env)
    for section in RECORDED_SECTIONS:
        section(report)
    history.history_section(report)
    path = report.write("sampler-uvm report: " + args.run)
    print(f"report: {path}; verdict {report.summary.verdict}")
    for item in report.summary.failures + report.summary.missing:
        print(f"  {item}")
    return 1 if args.require_pass and report.summary.verdict != "PASS" else 0


if __name__ == "__main__":
    sys.exit(main())
