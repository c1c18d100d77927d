"""The benchmarks' one table (benches/figures.py): what each bench recorded, read back, with
each target met or missed with its reason, and the last gate's time from the history file."""

from __future__ import annotations

import json

from sampler_uvm.benches import figures


def test_recorded_figures_come_back_in_one_table_with_their_verdicts(tmp_path, monkeypatch,
                                                                     capsys):
    monkeypatch.setenv("SAMPLER_BUILD_ROOT", str(tmp_path))
    figures.record("bench_model", [
        figures.Figure("compiled model paper", 1.2e7, "samples/s", (1.1e7, 1.3e7),
                       "numpy model paper", 4e6, 1e7)], "python -m x")
    figures.record("bench_discrepancy", [
        figures.Figure("exact star, N = 2^18", 12.0, "s", (11.0, 13.0), target=10.0,
                       at_most=True, reason="the sweep's blocks at this N")], "python -m y")
    history = tmp_path / "history.jsonl"
    history.write_text("\n".join(json.dumps(r) for r in (
        {"kind": "gate", "seconds": 700, "commit": "abc", "date": "d1"},
        {"kind": "regression", "seconds": 400, "commit": "abd", "date": "d2"})) + "\n")
    monkeypatch.setattr("sys.argv", ["figures", "--history", str(history)])
    assert figures.main() == 0
    out = capsys.readouterr().out
    model_line = next(line for line in out.splitlines() if "compiled model paper" in line)
    assert "1.200e+07" in model_line and "3.00" in model_line and model_line.endswith("yes")
    star_line = next(line for line in out.splitlines() if "exact star" in line)
    assert "<= 10" in star_line and star_line.endswith("NO")
    assert "missed because: the sweep's blocks at this N" in out
    assert "gate: 700 s wall" in out and "at abc" in out
    assert "bench_env: no figures recorded" in out
    assert "2 figures, 1 below target: exact star, N = 2^18" in out


def test_no_gate_in_the_history_is_said(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("SAMPLER_BUILD_ROOT", str(tmp_path))
    monkeypatch.setattr("sys.argv", ["figures", "--history", str(tmp_path / "none.jsonl")])
    figures.main()
    assert "gate: no gate in" in capsys.readouterr().out
