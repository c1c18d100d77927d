"""The environment's vocabulary: traffic profiles as values with their own pauses, the run's
configuration through its JSON, the checkers a run may leave out."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from sampler_uvm.vocabulary.run_config import Checker, EnvConfig
from sampler_uvm.vocabulary.traffic import (
    SINK_PROFILES,
    SOURCE_PROFILES,
    Bursts,
    LongIdles,
    RandomPauses,
    StallWhenFull,
)


@pytest.mark.parametrize("source, sink", list(itertools.zip_longest(
    SOURCE_PROFILES.kinds, SINK_PROFILES.kinds, fillvalue="random")))
def test_a_run_config_survives_its_json(source, sink):
    config = EnvConfig(seed=7, source=SOURCE_PROFILES.make(source, probability=0.25, idle=9),
                       sink=SINK_PROFILES.make(sink, period=5, duty=2),
                       checkers_off=("latency", Checker.PROTOCOL))
    back = EnvConfig.from_json(config.to_json())
    assert back == config
    assert back.checkers_off == (Checker.LATENCY, Checker.PROTOCOL)
    assert type(back.source) is type(config.source) and type(back.sink) is type(config.sink)


def test_unknown_names_are_refused_with_the_valid_ones():
    with pytest.raises(ValueError, match=r"source profile must be one of \('none', 'random'"):
        SOURCE_PROFILES.make("stall_when_full")
    with pytest.raises(ValueError, match="source profile must be one of"):
        EnvConfig(source=StallWhenFull())  # a sink's profile on the source side
    with pytest.raises(ValueError, match=r"checkers_off names \['scorebord'\]"):
        EnvConfig(checkers_off=("scorebord",))


def test_settings_a_kind_has_no_field_for_are_left():
    assert SINK_PROFILES.make("periodic", probability=0.3, period=8) == \
        SINK_PROFILES.make("periodic", period=8)
    with pytest.raises(ValueError, match="sink profile must be one of"):
        SINK_PROFILES.like(Bursts, RandomPauses())  # a source's profile on the sink side
    assert SINK_PROFILES.like(RandomPauses, SINK_PROFILES.make("periodic", period=3)) == \
        RandomPauses()


def _first(profile, n, **reactive):
    """The profile's first n pauses, one a cycle."""
    out: list[bool] = []
    pauses = profile.pauses(np.random.default_rng(1), lambda: len(out), **reactive)
    for paused in itertools.islice(pauses, n):
        out.append(paused)
    return out


def test_each_profile_pauses_as_it_says():
    assert _first(Bursts(period=4, duty=3), 8) == [False, False, False, True] * 2
    pauses = _first(LongIdles(idle=5), 20000)
    runs = [len(list(group)) for paused, group in itertools.groupby(pauses) if paused]
    assert runs and set(runs[:-1]) == {5}
    share = np.mean(_first(RandomPauses(probability=0.25), 20000))
    assert abs(share - 0.25) < 0.02
    assert not any(_first(SOURCE_PROFILES.make("none"), 100))
    full = _first(StallWhenFull(period=3, idle=20), 12, occupancy=lambda: 9, latency=9)
    # at full occupancy: a stall of idle // 10 + 1 cycles once period cycles have passed since
    # the last
    assert full == [False, False, False, True, True, True] * 2
    assert not any(_first(StallWhenFull(period=3, idle=20), 12, occupancy=lambda: 8, latency=9))
    with pytest.raises(ValueError, match="needs the pipeline's occupancy"):
        _first(StallWhenFull(), 1)
