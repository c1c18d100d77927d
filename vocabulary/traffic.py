"""The source's valid gaps and the sink's stalls: each traffic profile a small class that knows
its own pauses, named by its kind on the command line, in a run's JSON and in coverage.

A profile's pauses() says, one bool each time it is asked, whether the source pauses (a valid
gap) or the sink stalls (tready low) in the cycle clock() gives; a reactive profile also reads
the pipeline's occupancy.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import asdict, dataclass, fields
from typing import ClassVar

import numpy as np


@dataclass(frozen=True)
class Traffic:
    """A traffic profile: its kind, its settings (the dataclass fields) and its pauses."""

    kind: ClassVar[str]

    def pauses(self, rng: np.random.Generator, clock: Callable[[], int],
               occupancy: Callable[[], int] | None = None, latency: int = 0,
               last_stall: int = -1) -> Iterator[bool]:
        raise NotImplementedError

    def to_dict(self) -> dict:
        return {"kind": self.kind, **asdict(self)}


@dataclass(frozen=True)
class NoGaps(Traffic):
    """Never pauses: a source with no gaps ("none")."""

    kind: ClassVar[str] = "none"

    def pauses(self, rng, clock, occupancy=None, latency=0, last_stall=-1):
        while True:
            yield False


@dataclass(frozen=True)
class AlwaysReady(NoGaps):
    """A sink that never stalls ("always")."""

    kind: ClassVar[str] = "always"


@dataclass(frozen=True)
class RandomPauses(Traffic):
    """A pause in each cycle with the profile's probability ("random", either side)."""

    kind: ClassVar[str] = "random"
    probability: float = 0.5

    def pauses(self, rng, clock, occupancy=None, latency=0, last_stall=-1):
        while True:
            yield rng.random() < self.probability


@dataclass(frozen=True)
class Bursts(Traffic):
    """Paused for period - duty cycles of every period ("bursts" of a source)."""

    kind: ClassVar[str] = "bursts"
    period: int = 16
    duty: int = 12  # cycles on per period

    def pauses(self, rng, clock, occupancy=None, latency=0, last_stall=-1):
        while True:
            yield clock() % self.period >= self.duty


@dataclass(frozen=True)
class PeriodicStalls(Bursts):
    """The sink's form of Bursts ("periodic")."""

    kind: ClassVar[str] = "periodic"


@dataclass(frozen=True)
class LongIdles(Traffic):
    """After a cycle with chance 1 / (4 idle), a pause of idle cycles ("long_idles")."""

    kind: ClassVar[str] = "long_idles"
    idle: int = 200

    def pauses(self, rng, clock, occupancy=None, latency=0, last_stall=-1):
        while True:
            pause_follows = rng.random() < 1.0 / (4 * self.idle)
            yield False
            if pause_follows:
                for _ in range(self.idle):
                    yield True


@dataclass(frozen=True)
class LongStalls(LongIdles):
    """The sink's form of LongIdles ("long_stalls")."""

    kind: ClassVar[str] = "long_stalls"


@dataclass(frozen=True)
class StallWhenFull(Traffic):
    """A stall of idle/10 + 1 cycles when the occupancy reaches the latency, no sooner than
    period cycles after the last stall ("stall_when_full"): the sink reacts to the pipeline."""

    kind: ClassVar[str] = "stall_when_full"
    period: int = 16
    idle: int = 200

    def pauses(self, rng, clock, occupancy=None, latency=0, last_stall=-1):
        if occupancy is None:
            raise ValueError("stall_when_full needs the pipeline's occupancy")
        while True:
            if occupancy() >= latency and clock() - last_stall > self.period:
                for _ in range(self.idle // 10 + 1):
                    last_stall = clock()
                    yield True
            else:
                yield False


class Profiles:
    """The profiles of one side, by kind."""

    def __init__(self, side: str, *classes: type[Traffic]):
        self.side = side
        self.classes = {cls.kind: cls for cls in classes}

    @property
    def kinds(self) -> tuple[str, ...]:
        return tuple(self.classes)

    def make(self, kind: str, **settings: float) -> Traffic:
        """The profile of that kind; settings it has no field for are not its own and are left
        (a regression gives every kind the same probability)."""
        if kind not in self.classes:
            raise ValueError(f"{self.side} profile must be one of {self.kinds}, got {kind!r}")
        cls = self.classes[kind]
        own = {f.name for f in fields(cls)}
        return cls(**{name: value for name, value in settings.items() if name in own})

    def like(self, cls: type[Traffic], profile: Traffic) -> Traffic:
        """A profile of class cls (one of this side's) with the settings it shares with
        profile."""
        return self.make(cls.kind, **asdict(profile))

    def from_dict(self, data: dict) -> Traffic:
        data = dict(data)
        return self.make(data.pop("kind"), **data)

    def check(self, profile: Traffic) -> None:
        if self.classes.get(profile.kind) is not type(profile):
            raise ValueError(f"{self.side} profile must be one of {self.kinds}, got "
                             f"{profile.kind!r}")


SOURCE_PROFILES = Profiles("source", NoGaps, RandomPauses, Bursts, LongIdles)
SINK_PROFILES = Profiles("sink", AlwaysReady, RandomPauses, PeriodicStalls, LongStalls,
                         StallWhenFull)
