"""Bit layouts of stream ports: a port is a list of fields (name, bus, lsb, width, signed) on its
buses (tdata, tuser, tlast), with packers and unpackers for one beat at a time (Python ints, the
environment) and for numpy columns and 32-bit words (the RTL benches and the batch runner). A
profile (dut/profile.py) describes each port of a design in these terms.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

WORD_BITS = 32
_WORD_MASK = np.uint64(0xFFFFFFFF)
# vector columns and the fields they are made of
VECTORS = {"wi": ("wi_x", "wi_y", "wi_z"), "m": ("m_x", "m_y", "m_z")}


@dataclass(frozen=True)
class Field:
    name: str
    bus: str  # "tdata", "tuser" or "tlast"
    lsb: int
    width: int
    signed: bool = False

    @property
    def mask(self) -> int:
        return (1 << self.width) - 1


@dataclass(frozen=True)
class Port:
    """The fields of one AXI-Stream port; bus widths are the ports' widths in the RTL."""

    fields: tuple[Field, ...]
    widths: dict[str, int]

    def __post_init__(self) -> None:
        for f in self.fields:
            if f.lsb + f.width > self.widths[f.bus] or f.width > 64:
                raise ValueError(f"field {f.name} [{f.lsb + f.width - 1}:{f.lsb}] outside "
                                 f"{f.bus}[{self.widths[f.bus] - 1}:0] or wider than 64 bits")

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(f.name for f in self.fields)

    def words(self, bus: str) -> int:
        """32-bit words of a bus, as Verilator and the batch harness lay it out."""
        return -(-self.widths[bus] // WORD_BITS)

    @cached_property
    def _beat_layout(self) -> tuple[tuple[str, str, int, int, int, int], ...]:
        """(name, bus, lsb, mask, sign bit or 0, 2^width) per field: unpack_beat runs once per
        beat in the environment, so its loop reads no attributes."""
        return tuple((f.name, f.bus, f.lsb, f.mask, 1 << (f.width - 1) if f.signed else 0,
                      1 << f.width) for f in self.fields)

    def pack_beat(self, values: dict[str, int]) -> dict[str, int]:
        """Bus words of one beat from its field values (missing fields are 0)."""
        words = dict.fromkeys(self.widths, 0)
        for f in self.fields:
            words[f.bus] |= (int(values.get(f.name, 0)) & f.mask) << f.lsb
        return words

    def unpack_beat(self, words: dict[str, int]) -> dict[str, int]:
        """Field values of one beat from its bus words (signed fields sign-extended)."""
        values = {}
        for name, bus, lsb, mask, sign, span in self._beat_layout:
            value = words[bus] >> lsb & mask
            values[name] = value - span if value & sign else value
        return values

    def pack(self, columns: dict[str, np.ndarray]) -> dict[str, list[int]]:
        """Bus words (Python ints) of every beat from numpy columns; a vector column ("wi")
        stands for its components."""
        columns = expanded(columns)
        n = len(next(iter(columns.values())))
        words = {bus: np.zeros((n, self.words(bus)), dtype=np.uint64) for bus in self.widths}
        for f in self.fields:
            if f.name in columns:
                _insert(words[f.bus], f, np.asarray(columns[f.name]))
        return {bus: _join(w) for bus, w in words.items()}

    def pack_words(self, columns: dict[str, np.ndarray], buses: tuple[str, ...]) -> np.ndarray:
        """(N, words) uint32: the given buses' 32-bit words side by side, for the batch
        harness."""
        columns = expanded(columns)
        n = len(next(iter(columns.values())))
        words = np.zeros((n, sum(self.words(bus) for bus in buses)), dtype=np.uint32)
        start = 0
        for bus in buses:
            block = words[:, start:start + self.words(bus)]
            start += self.words(bus)
            for f in self.fields:
                if f.bus == bus and f.name in columns:
                    _insert(block, f, np.asarray(columns[f.name]))
        return words

    def unpack(self, words: dict[str, list[int]]) -> dict[str, np.ndarray]:
        """int64 columns of every field from the bus words (Python ints) of each beat."""
        return self.unpack_words(np.concatenate([_split(words[bus], self.words(bus))
                                                 for bus in self.widths], axis=1),
                                 tuple(self.widths))

    def unpack_words(self, words: np.ndarray, buses: tuple[str, ...],
                     names: tuple[str, ...] | None = None) -> dict[str, np.ndarray]:
        """int64 columns of the fields on the given buses (only those named, if names are
        given) from (N, words) uint32 words laid out as pack_words lays them; vector columns
        ("m") are added beside their components."""
        words = np.asarray(words)
        start, columns = 0, {}
        for bus in buses:
            block = words[:, start:start + self.words(bus)]
            start += self.words(bus)
            for f in self.fields:
                if f.bus == bus and (names is None or f.name in names):
                    columns[f.name] = _extract(block, f)
        for vector, parts in VECTORS.items():
            if all(p in columns for p in parts):
                columns[vector] = np.stack([columns[p] for p in parts], axis=-1)
        return columns


@dataclass(frozen=True)
class Lanes:
    """A port that carries count requests (or responses) per beat: lane k holds one lane's
    fields at k times the lane's width on each bus (lane 0 lowest), except on the buses the
    beat shares (tlast: one per beat, every lane reads it). Requests map to beats in order:
    request j is lane j % count of beat j // count."""

    lane: Port
    count: int
    shared: tuple[str, ...] = ("tlast",)

    def __post_init__(self) -> None:
        if self.count < 1:
            raise ValueError(f"a port has at least one lane, got {self.count}")

    @cached_property
    def beat(self) -> Port:
        """The whole beat as one port, lane k's copy of a field named name#k."""
        widths = {bus: width if bus in self.shared else width * self.count
                  for bus, width in self.lane.widths.items()}
        fields = [Field(f.name, f.bus, f.lsb, f.width, f.signed) for f in self.lane.fields
                  if f.bus in self.shared]
        fields += [Field(f"{f.name}#{k}", f.bus, f.lsb + k * self.lane.widths[f.bus], f.width,
                         f.signed)
                   for k in range(self.count) for f in self.lane.fields
                   if f.bus not in self.shared]
        return Port(tuple(fields), widths)

    @cached_property
    def _names(self) -> tuple[tuple[tuple[str, str], ...], ...]:
        """Per lane, (field name, its name in the beat) for every field of the lane."""
        return tuple(tuple((f.name, f.name if f.bus in self.shared else f"{f.name}#{k}")
                           for f in self.lane.fields) for k in range(self.count))

    def unpack_beat(self, words: dict[str, int]) -> list[dict[str, int]]:
        """Each lane's field values of one beat, lane 0 first."""
        values = self.beat.unpack_beat(words)
        return [{name: values[key] for name, key in lane} for lane in self._names]

    def filled(self, columns: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """The per-request columns padded to whole beats, the last request repeated into the
        lanes left (a real request, answered and checked as the others are)."""
        n = len(next(iter(columns.values())))
        if n % self.count == 0:
            return columns
        rows = np.minimum(np.arange(n + self.count - n % self.count), n - 1)
        return {name: np.asarray(column)[rows] for name, column in columns.items()}

    def beat_columns(self, columns: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """The beat port's columns from per-request columns (a multiple of count rows): a
        shared field set in any lane is set in its beat (a packet's tlast ends its beat)."""
        columns = expanded(columns)
        n = len(next(iter(columns.values())))
        if n % self.count:
            raise ValueError(f"{n} requests do not fill beats of {self.count} lanes")
        out = {}
        for f in self.lane.fields:
            if f.name not in columns:
                continue
            values = np.asarray(columns[f.name]).reshape(-1, self.count)
            if f.bus in self.shared:
                out[f.name] = values.max(axis=1)
            else:
                out.update({f"{f.name}#{k}": values[:, k] for k in range(self.count)})
        return out

    def pack(self, columns: dict[str, np.ndarray]) -> dict[str, list[int]]:
        """Bus words (Python ints) of every beat from per-request columns."""
        return self.beat.pack(self.beat_columns(columns))

    def pack_words(self, columns: dict[str, np.ndarray], buses: tuple[str, ...]) -> np.ndarray:
        """(beats, words) uint32 of the given buses, for the batch harness."""
        return self.beat.pack_words(self.beat_columns(columns), buses)

    def unpack_words(self, words: np.ndarray, buses: tuple[str, ...],
                     names: tuple[str, ...] | None = None) -> dict[str, np.ndarray]:
        """Per-request int64 columns (beats x count rows, request order) of the lane's fields
        on the given buses from (beats, words) words; vector columns added as Port's are."""
        wanted = None if names is None else tuple(
            key for lane in self._names for name, key in lane if name in names)
        beats = self.beat.unpack_words(words, buses, wanted)
        out = {}
        for f in self.lane.fields:
            if f.bus not in buses or (names is not None and f.name not in names):
                continue
            if f.bus in self.shared:
                out[f.name] = np.repeat(beats[f.name], self.count)
            else:
                out[f.name] = np.stack([beats[f"{f.name}#{k}"] for k in range(self.count)],
                                       axis=1).reshape(-1)
        for vector, parts in VECTORS.items():
            if all(p in out for p in parts):
                out[vector] = np.stack([out[p] for p in parts], axis=-1)
        return out


def expanded(columns: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The columns with each vector column ("wi") replaced by its components."""
    out = dict(columns)
    for vector, parts in VECTORS.items():
        if vector in out:
            array = np.asarray(out.pop(vector))
            out.update({p: array[:, k] for k, p in enumerate(parts)})
    return out


def _insert(words: np.ndarray, f: Field, values: np.ndarray) -> None:
    """OR a field's values into (N, words) uint32 words."""
    if f.lsb % WORD_BITS == 0 and f.width == WORD_BITS:  # one whole word: the value mod 2^32
        words[:, f.lsb // WORD_BITS] |= values.astype(np.int64).astype(np.uint32)
        return
    v = values.astype(np.int64).astype(np.uint64) & np.uint64(f.mask)
    for k in range(f.lsb // WORD_BITS, (f.lsb + f.width - 1) // WORD_BITS + 1):
        offset = k * WORD_BITS - f.lsb
        part = v >> np.uint64(offset) if offset >= 0 else v << np.uint64(-offset)
        words[:, k] |= (part & _WORD_MASK).astype(np.uint32)


def _extract(words: np.ndarray, f: Field) -> np.ndarray:
    """A field's values from (N, words) words holding 32 bits each (uint32 or uint64): only
    the field's own words are widened to 64 bits."""
    first = f.lsb // WORD_BITS
    shift = f.lsb - first * WORD_BITS
    if shift == 0 and f.width == WORD_BITS:  # one whole word
        word = words[:, first].astype(np.uint32)
        return (word.view(np.int32) if f.signed else word).astype(np.int64)
    low = words[:, first].astype(np.uint64)
    if first + 1 < words.shape[1]:
        low |= words[:, first + 1].astype(np.uint64) << np.uint64(WORD_BITS)
    value = low >> np.uint64(shift)
    if shift + f.width > 2 * WORD_BITS:
        value |= words[:, first + 2].astype(np.uint64) << np.uint64(2 * WORD_BITS - shift)
    value &= np.uint64(f.mask)
    if f.width == 64:
        if not f.signed and np.any(value >> np.uint64(63)):
            raise OverflowError(f"field {f.name}: a 64-bit value past int64")
        return value.view(np.int64)
    out = value.astype(np.int64)
    if f.signed:
        out -= (out >> (f.width - 1)) << f.width
    return out


def _join(words: np.ndarray) -> list[int]:
    """Python ints from (N, words) 32-bit words."""
    total = [0] * len(words)
    for k in range(words.shape[1] - 1, -1, -1):
        column = words[:, k].tolist()
        total = [t << WORD_BITS | c for t, c in zip(total, column, strict=True)]
    return total


def _split(values: list[int], n_words: int) -> np.ndarray:
    return np.array([[v >> (WORD_BITS * k) & 0xFFFFFFFF for k in range(n_words)]
                     for v in values], dtype=np.uint64).reshape(len(values), n_words)
