"""The benchmarks' interleaved repeats: every contender once per round, at least five rounds,
median and spread from the rounds' own times."""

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
