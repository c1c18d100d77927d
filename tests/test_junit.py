"""The JUnit files CI reads: the regression's (env/junit.py) and the gate's (pytest --junitxml with
the suite's conftest), each valid in the Jenkins JUnit schema (tests/data/junit-jenkins.xsd),
read back by junitparser with its cases' outcomes, seeds and repro lines."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from junitparser import Error, Failure, JUnitXml
from lxml import etree

from sampler_uvm.coverage.goals import unmet_bins
from sampler_uvm.coverage.points import ALL_POINTS
from sampler_uvm.env import junit

SCHEMA = etree.XMLSchema(etree.parse(str(Path(__file__).parent / "data" / "junit-jenkins.xsd")))
REPO = Path(__file__).resolve().parent.parent


def _valid(path: Path) -> None:
    document = etree.parse(str(path))
    assert SCHEMA.validate(document), SCHEMA.error_log


def _row(case: str, seed: int, passed: bool, tail: str = "") -> dict:
    return {"case": case, "seed": seed, "rtl": "paper", "passed": passed, "seconds": 1.5,
            "run_dir": f"build/env/runs/{case}-{seed}",
            "reproduce": f"python -m sampler_uvm.env.regression --cases {case} --seeds {seed}",
            "log_tail": tail}


@pytest.fixture
def regression_file(tmp_path):
    rows = [_row("SmokeTest-top-verilator-none-always", 1, True),
            _row("RandomTest-top-verilator-random-random", 3, False,
                 "    10.00ns INFO  started\n  1234.00ns ERROR scoreboard: beat 17 out_x "
                 "expected 0x1 got 0x2\n  1240.00ns INFO  ended")]
    database = {p.name: {"bins:_hits": {label: 100 for label in p.labels}}
                for p in ALL_POINTS.values() if p.name != "sampler.error"}
    database["sampler.alpha"]["bins:_hits"]["<0.001"] = 0
    gaps = unmet_bins(database)
    return junit.write(tmp_path / "junit.xml", rows, list(ALL_POINTS), gaps, None)


def test_the_regression_file_is_valid_and_says_what_failed(regression_file):
    _valid(regression_file)
    suites = {suite.name: suite for suite in JUnitXml.fromfile(str(regression_file))}
    runs = list(suites["regression.runs"])
    assert [case.is_passed for case in runs] == [True, False]
    (failure,) = runs[1].result
    assert isinstance(failure, Failure)
    assert "beat 17 out_x expected 0x1 got 0x2" in failure.message
    assert "--cases RandomTest-top-verilator-random-random --seeds 3" in failure.message
    assert "seed 3\nreproduce: " in runs[1].system_out
    goals = {case.name: case for case in suites["coverage.goals"]}
    assert len(goals) == len(ALL_POINTS)
    assert isinstance(goals["sampler.alpha"].result[0], Failure)
    assert "sampler.alpha/<0.001: 0 < 5" in goals["sampler.alpha"].result[0].message
    assert isinstance(goals["sampler.error"].result[0], Error)  # never sampled
    assert goals["sampler.view"].is_passed
    assert suites["coverage.goals"].failures == 1 and suites["coverage.goals"].errors == 1


def test_merged_files_keep_every_case_and_stay_valid(regression_file, tmp_path):
    other = junit.write(tmp_path / "other.xml", [_row("CornersTest-top-icarus", 2, True)],
                        list(ALL_POINTS), None, None)
    merged = junit.merge(tmp_path / "merged.xml", [regression_file, other])
    _valid(merged)
    xml = JUnitXml.fromfile(str(merged))
    # a suite of the same name gathers both files' cases (junitparser's merge)
    assert [suite.name for suite in xml] == ["regression.runs", "coverage.goals"]
    assert [suite.tests for suite in xml] == [3, len(ALL_POINTS)]
    assert xml.tests == 3 + len(ALL_POINTS)


def test_merge_refuses_a_missing_or_malformed_file(tmp_path, capsys):
    assert junit.main(["merge", str(tmp_path / "out.xml"), str(tmp_path / "none.xml")]) == 2
    assert "no such file" in capsys.readouterr().err
    for text in ("not xml", "<results/>"):
        (tmp_path / "bad.xml").write_text(text)
        assert junit.main(["merge", str(tmp_path / "out.xml"), str(tmp_path / "bad.xml")]) == 2
        assert "cannot merge" in capsys.readouterr().err


def test_the_gate_file_is_valid_with_each_case_reproducible(tmp_path):
    """pytest's own JUnit (as nox -s ci writes it) with this suite's conftest: valid (a case
    that records a figure too), a passing and a failing case, each with its reproduce line."""
    tests = tmp_path / "tests"
    tests.mkdir()
    (tests / "conftest.py").write_text((REPO / "tests" / "conftest.py").read_text())
    (tests / "test_two.py").write_text(
        "def test_passes(figures):\n    figures.append('a figure: 1.0 (bound 2.0)')\n\n"
        "def test_fails():\n    assert 1 == 2, 'one is not two'\n")
    out = tmp_path / "gate.xml"
    completed = subprocess.run(
        [sys.executable, "-m", "pytest", "-p", "no:cacheprovider", "-c",
         str(REPO / "pyproject.toml"), "--rootdir", str(tmp_path), str(tests),
         f"--junitxml={out}", "--sampler-seed", "4"],
        cwd=tmp_path, capture_output=True, text=True, check=False,
        # a pytest of its own, not a pytest-xdist worker of this one
        env={k: v for k, v in os.environ.items() if not k.startswith("PYTEST_")})
    assert completed.returncode == 1, completed.stdout + completed.stderr
    assert "a figure: 1.0 (bound 2.0)" in completed.stdout  # the figures block still prints
    _valid(out)
    cases = {case.name: case for suite in JUnitXml.fromfile(str(out)) for case in suite}
    assert cases["test_passes"].is_passed
    assert "one is not two" in cases["test_fails"].result[0].message
    assert "reproduce: python -m pytest 'tests/test_two.py::test_fails' --sampler-seed 4" in \
        cases["test_fails"].system_out
