"""The framework's command lines refuse a bad count or seed as argparse does, exit 2 with one
line naming it, before any work (flow/arguments.py; the benches' are in test_bench_timing.py)."""

from __future__ import annotations

import argparse
import importlib
import sys

import pytest

from sampler_uvm.flow import arguments


@pytest.mark.parametrize(("module", "argv", "message"), [
    ("stats.support", ["--seed", "-1"], "a seed is an integer >= 0, got '-1'"),
    ("stats.support", ["--requests", "0"], "a count is an integer >= 1, got '0'"),
    ("env.regression", ["--seeds", "1", "-2"], "a seed is an integer >= 0, got '-2'"),
    ("env.distributed", ["--seed", "16777216"],
     "a seed is an integer in 0 .. 16777215, got '16777216'"),
    ("env.distributed", ["--shard", "x"], "a count is an integer >= 1, got 'x'"),
    ("flow.synth", ["--jobs", "0"], "a count is an integer >= 1, got '0'")])
def test_a_bad_count_or_seed_is_exit_2_with_one_line(module, argv, message, monkeypatch, capsys):
    command = importlib.import_module(f"sampler_uvm.{module}")
    monkeypatch.setattr(sys, "argv", [module, *argv])
    with pytest.raises(SystemExit) as exit_info:
        command.main()
    assert exit_info.value.code == 2
    error = capsys.readouterr().err.strip().splitlines()
    assert message in error[-1], error


def test_the_bounds_are_inclusive():
    parse = arguments.integer_in(2, 4, "x")
    assert [parse(text) for text in ("2", "4")] == [2, 4]
    for bad in ("1", "5", "2.0", ""):
        with pytest.raises(argparse.ArgumentTypeError, match=r"x is an integer in 2 \.\. 4"):
            parse(bad)
