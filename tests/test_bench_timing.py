"""The benchmarks' interleaved repeats: every contender once per round, at least five rounds,
median and spread from the rounds' own times."""

import importlib
import sys

import pytest

from sampler_uvm.benches import timing


def test_rounds_interleave_the_contenders_after_one_untimed_call_each():
    calls = []
    contenders = {name: (lambda name=name: calls.append(name) or name, 10) for name in "ab"}
    timings, outputs = timing.interleaved(contenders, timing.MIN_REPEATS)
    assert calls == ["a", "b"] * (timing.MIN_REPEATS + 1)
    assert outputs == {"a": "a", "b": "b"}
    assert all(len(t.seconds) == timing.MIN_REPEATS for t in timings.values())


def test_rate_is_the_median_round_and_the_spread_its_extremes():
    measured = timing.Timing(seconds=(1.0, 4.0, 2.0, 0.5, 8.0), count=8)
    assert measured.rate == 4.0
    assert (measured.rate_min, measured.rate_max) == (1.0, 16.0)


def test_fewer_than_five_rounds_are_refused_with_the_minimum():
    with pytest.raises(SystemExit, match="at least 5 interleaved rounds"):
        timing.interleaved({"a": (lambda: None, 1)}, timing.MIN_REPEATS - 1)


BENCHES_WITH_SEED = ("bench_model", "bench_batch", "bench_discrepancy", "bench_env",
                     "bench_samplers", "mutation")
SIZE_OPTION = {"bench_discrepancy": "--log2n"}  # the others size their run by --count


@pytest.mark.parametrize("bench", BENCHES_WITH_SEED)
@pytest.mark.parametrize(("option", "value", "message"), [
    ("--seed", "-1", "a seed is an integer >= 0, got '-1'"),
    ("--seed", "one", "a seed is an integer >= 0, got 'one'"),
    ("size", "0", "a count is an integer >= 1, got '0'")])
def test_a_bad_argument_is_exit_2_with_one_line_before_any_work(bench, option, value, message,
                                                                 monkeypatch, capsys):
    module = importlib.import_module(f"sampler_uvm.benches.{bench}")
    if option == "size":
        option = SIZE_OPTION.get(bench, "--count")
    monkeypatch.setattr(sys, "argv", [bench, option, value])
    with pytest.raises(SystemExit) as exit_info:
        module.main()
    assert exit_info.value.code == 2
    assert message in capsys.readouterr().err


def test_fewer_than_five_repeats_are_refused_as_an_argument(monkeypatch, capsys):
    module = importlib.import_module("sampler_uvm.benches.bench_model")
    monkeypatch.setattr(sys, "argv", ["bench_model", "--repeats", "4"])
    with pytest.raises(SystemExit) as exit_info:
        module.main()
    assert exit_info.value.code == 2
    assert "--repeats is an integer >= 5, got '4'" in capsys.readouterr().err


@pytest.mark.parametrize(("arguments", "message"), [
    (["--seed", "-1"], "a seed is an integer >= 0, got '-1'"),
    (["--repeats", "4"], "--repeats is an integer >= 5, got '4'"),
    (["--level", "lanes"], "invalid choice: 'lanes'")])
def test_the_builds_bench_refuses_bad_arguments_before_any_build(arguments, message,
                                                                 monkeypatch, capsys):
    module = importlib.import_module("sampler_uvm.benches.bench_builds")
    monkeypatch.setattr(sys, "argv", ["bench_builds", *arguments])
    with pytest.raises(SystemExit) as exit_info:
        module.main()
    assert exit_info.value.code == 2
    assert message in capsys.readouterr().err
