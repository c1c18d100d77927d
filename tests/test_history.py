"""Trends across commits (reports/history.py): records append, a drop between two records of a
kind is named, the report draws the history, and bad input is exit 2."""

from __future__ import annotations

import json

import yaml

from sampler_uvm.coverage.points import ALL_POINTS
from sampler_uvm.reports import history
from sampler_uvm.reports.page import Report
from sampler_uvm.reports.sections.history import history_section


def _regression(env, passed, alpha_hits):
    env.mkdir(parents=True, exist_ok=True)
    (env / "regression.json").write_text(json.dumps({"runs": [
        {"case": "SmokeTest", "seed": 1, "rtl": "paper", "passed": True},
        {"case": "RandomTest", "seed": 1, "rtl": "paper", "passed": passed}]}))
    (env / "coverage").mkdir(exist_ok=True)
    database = {p.name: {"bins:_hits": {str(label): 100 for label in p.labels}}
                for p in ALL_POINTS.values()}
    database["sampler.alpha"]["bins:_hits"]["<0.001"] = alpha_hits
    (env / "coverage" / "merged.yml").write_text(yaml.safe_dump(database))


def test_two_runs_append_and_the_drop_is_named(tmp_path, capsys):
    env, path = tmp_path / "env", tmp_path / "history.jsonl"
    _regression(env, True, 100)
    arguments = ["append", "--kind", "regression", "--history", str(path), "--env", str(env)]
    assert history.main([*arguments, "--seconds", "480"]) == 0
    _regression(env, False, 0)
    assert history.main([*arguments, "--seconds", "470"]) == 0
    entries = history.load(path)
    assert len(entries) == 2
    assert entries[0]["coverage"]["sampler.alpha"] == 1.0
    assert entries[1]["coverage"]["sampler.alpha"] == round(6 / 7, 4)
    out = capsys.readouterr().out
    assert "DROP regression" in out and "sampler.alpha 100% -> 86%" in out
    assert "runs passed 100% -> 50%" in out
    report = Report(tmp_path / "report")
    history_section(report, path)
    assert (tmp_path / "report" / "history.csv").is_file()
    assert any("sampler.alpha 100% -> 86%" in w for w in report.summary.warnings)


def test_no_drop_when_nothing_falls(tmp_path):
    entry = {"kind": "gate", "commit": "a", "tests": {"failed": 0}, "coverage": {"x": 1.0}}
    assert history.drops([entry, {**entry, "commit": "b"}]) == []


def test_a_malformed_history_is_exit_2(tmp_path, capsys):
    path = tmp_path / "history.jsonl"
    path.write_text('{"kind": "gate"}\nnot json\n')
    assert history.main(["append", "--kind", "gate", "--history", str(path)]) == 2
    assert f"{path}:2 is not a history record" in capsys.readouterr().err


def test_negative_seconds_is_exit_2(tmp_path, capsys):
    assert history.main(["append", "--kind", "gate", "--seconds", "-1",
                         "--history", str(tmp_path / "h.jsonl")]) == 2
    assert "negative" in capsys.readouterr().err
