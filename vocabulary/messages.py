"""What the monitors publish: beats, each cycle's handshakes, resets, and the log of one port's
beats as the model's columns."""

from __future__ import annotations

from dataclasses import dataclass
from operator import itemgetter

import numpy as np

from sampler_uvm.dut.layout import VECTORS, Port


@dataclass
class Beat:
    """One request or response as a monitor saw it: its field values, its handshake cycle and
    its lane in that transfer (0 but on a lanes top, whose transfers carry one per lane)."""

    values: dict[str, int]
    cycle: int
    lane: int = 0


@dataclass(slots=True)
class HandshakeSample:
    """What one clock edge sees of both ports' handshakes (None: X or Z), whether rst is high in
    that cycle, the beats inside the DUT before it (0 in reset), and whether a request and a
    response transfer at it (never while rst is high)."""

    cycle: int
    in_reset: bool
    s_valid: int | None
    s_ready: int | None
    m_valid: int | None
    m_ready: int | None
    in_flight: int
    request_taken: bool
    response_taken: bool

    @property
    def in_flight_after(self) -> int:
        """Beats inside the DUT after this cycle's transfers."""
        return self.in_flight + self.request_taken - self.response_taken


@dataclass(frozen=True)
class ResetEvent:
    """A reset of the run (not the first one), published when it ends: it began at cycle, held
    rst high for cycles, dropped the beats inside the DUT, found the sink stalling (tready low in
    every reset cycle) or not, and began since_previous cycles after the previous reset ended
    (None for the first)."""

    cycle: int
    cycles: int
    dropped: int
    sink_stalled: bool
    since_previous: int | None


class BeatLog:
    """Beats of one port kept as rows and handed out as numpy columns (with vector columns such
    as "wi"), which is what the model is evaluated on."""

    def __init__(self, port: Port):
        self.names = port.names
        self._row = itemgetter(*self.names)
        self.rows: list[tuple[int, ...]] = []
        self.cycles: list[int] = []

    def append(self, beat: Beat) -> None:
        self.rows.append(self._row(beat.values))
        self.cycles.append(beat.cycle)

    def __len__(self) -> int:
        return len(self.rows)

    def columns(self, start: int, stop: int) -> dict[str, np.ndarray]:
        block = np.array(self.rows[start:stop], dtype=np.int64).reshape(-1, len(self.names))
        out = {name: block[:, i] for i, name in enumerate(self.names)}
        for vector, parts in VECTORS.items():
            if all(p in out for p in parts):
                out[vector] = np.stack([out[p] for p in parts], axis=-1)
        out["cycle"] = np.array(self.cycles[start:stop], dtype=np.int64)
        return out
