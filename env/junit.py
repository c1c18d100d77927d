"""The regression's results as JUnit XML, in the Jenkins xUnit plugin's JUnit schema (which GitLab
and GitHub's reporters read too): a suite of runs, each case with its seed, its one-line repro
and, when it failed, the failure's first error line as the message and the log's tail (the
scoreboard's context) as its text; a suite of coverage goals, a case per cover point that fails
naming its bins below goal. junitparser writes and reads the files.

    python -m sampler_uvm.env.junit merge OUT IN [IN ...]   # one file of several (pytest's too)
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

from junitparser import Error, Failure, JUnitXml, TestCase, TestSuite
from junitparser.junitparser import JUnitXmlError
from lxml import etree

from sampler_uvm.coverage.goals import Gap


def first_error(log_tail: str) -> str:
    """What a run's log says failed: the checker's exception (what the scoreboard raised), else
    its first ERROR line."""
    lines = log_tail.splitlines()
    for line in lines:
        if re.match(r"\s*\w+Error: ", line):
            return line.strip()
    for line in lines:
        if " ERROR " in line:
            return line.strip()
    return "the run failed (no error line in its log's tail)"


def run_case(row: dict) -> TestCase:
    case = TestCase(f"{row['case']} seed {row['seed']}", f"regression.{row['rtl']}",
                    float(row["seconds"]))
    if not row["passed"]:  # the schema puts a case's result before its output
        rerun = f"; {row['rerun']}" if "rerun" in row else ""
        failure = Failure(f"{first_error(row['log_tail'])}; reproduce: {row['reproduce']}"
                          f"{rerun}", "run failed")
        failure.text = row["log_tail"]
        case.result = [failure]
    case.system_out = (f"seed {row['seed']}\nreproduce: {row['reproduce']}\n"
                       f"run folder: {row['run_dir']}\n"
                       + "".join(f"{k}: {row[k]}\n" for k in ("waves", "waves_window",
                                                               "reproducible") if k in row))
    return case


def coverage_cases(points: list[str], gaps: list[Gap], merged: Path | None) -> list[TestCase]:
    """A case per cover point: it fails when any of its bins is below goal (never sampled is
    an error: the point is missing from the merged database)."""
    cases = []
    for name in points:
        case = TestCase(name, "coverage.goals", 0.0)
        mine = [gap for gap in gaps if gap.point.name == name]
        if mine:
            cls = Error if any(gap.bin is None for gap in mine) else Failure
            result = cls(f"{len(mine)} bin(s) below goal: {'; '.join(map(str, mine[:5]))}",
                         "coverage goal")
            result.text = "\n".join(map(str, mine)) + (f"\nmerged: {merged}" if merged else "")
            case.result = [result]
        cases.append(case)
    return cases


def write(path: Path, rows: list[dict], points: list[str], gaps: list[Gap] | None,
          merged: Path | None) -> Path:
    """The regression's JUnit file: runs, and coverage goals when they were judged."""
    xml = JUnitXml("sampler-uvm regression")
    runs = TestSuite("regression.runs")
    runs.add_testcases([run_case(row) for row in rows])
    xml.add_testsuite(runs)
    if gaps is not None:
        goals = TestSuite("coverage.goals")
        goals.add_testcases(coverage_cases(points, gaps, merged))
        xml.add_testsuite(goals)
    _totals(xml)
    path.parent.mkdir(parents=True, exist_ok=True)
    xml.write(str(path), pretty=True)
    return path


def _totals(xml: JUnitXml) -> None:
    """Each suite's counts, and the root's as the Jenkins schema has them (junitparser's own
    root totals add a skipped attribute that the schema does not allow)."""
    suites = list(xml)
    for suite in suites:
        suite.update_statistics()
    xml.tests = sum(suite.tests for suite in suites)
    xml.failures = sum(suite.failures for suite in suites)
    xml.errors = sum(suite.errors for suite in suites)
    xml.time = round(sum(suite.time for suite in suites), 3)


def merge(out: Path, inputs: list[Path]) -> Path:
    """One JUnit file of several (a testsuites root holding every input's suites)."""
    merged = JUnitXml("sampler-uvm")
    for path in inputs:
        for suite in JUnitXml.fromfile(str(path)):
            merged.add_testsuite(suite)
    _totals(merged)
    out.parent.mkdir(parents=True, exist_ok=True)
    merged.write(str(out), pretty=True)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    merging = sub.add_parser("merge", help="merge JUnit files into one")
    merging.add_argument("out", type=Path)
    merging.add_argument("inputs", type=Path, nargs="+")
    args = parser.parse_args(argv)
    missing = [str(p) for p in args.inputs if not p.is_file()]
    if missing:
        print(f"junit: no such file: {', '.join(missing)}", file=sys.stderr)
        return 2
    try:
        print(f"junit: {merge(args.out, args.inputs)}")
    except (etree.XMLSyntaxError, JUnitXmlError) as error:  # not XML, or XML but not JUnit
        print(f"junit: cannot merge: {error}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
