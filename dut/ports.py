"""The bit layout of every AXI-Stream port, in one place: packers and unpackers for the
environment (one beat at a time, Python ints), the RTL benches and the batch runner (numpy
columns and 32-bit words) all read it. The RTL reads the same offsets from rtl/sampler_ports.vh
and tests/test_ports.py checks that the two agree.

A port is a list of fields (name, bus, lsb, width, signed) on its buses (tdata, tuser, tlast). A
port level is a DUT top level with its request and response ports and its model: TOP is
axis_vndf_sampler, GGX_BLOCK is axis_ggx_vndf (u given directly, a 64-bit tag echoed back).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from operator import itemgetter

import numpy as np

from sampler_uvm.dut import model
from sampler_uvm.dut.model import SamplerConfig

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
        blocks = []
        for bus in buses:
            words = np.zeros((n, self.words(bus)), dtype=np.uint64)
            for f in self.fields:
                if f.bus == bus and f.name in columns:
                    _insert(words, f, np.asarray(columns[f.name]))
            blocks.append(words.astype(np.uint32))
        return np.concatenate(blocks, axis=1)

    def unpack(self, words: dict[str, list[int]]) -> dict[str, np.ndarray]:
        """int64 columns of every field from the bus words (Python ints) of each beat."""
        return self.unpack_words(np.concatenate([_split(words[bus], self.words(bus))
                                                 for bus in self.widths], axis=1),
                                 tuple(self.widths))

    def unpack_words(self, words: np.ndarray, buses: tuple[str, ...]) -> dict[str, np.ndarray]:
        """int64 columns of the fields on the given buses from (N, words) uint32 words laid out
        as pack_words lays them; vector columns ("m") are added beside their components."""
        words = np.asarray(words, dtype=np.uint64)
        start, columns = 0, {}
        for bus in buses:
            block = words[:, start:start + self.words(bus)]
            start += self.words(bus)
            for f in self.fields:
                if f.bus == bus:
                    columns[f.name] = _extract(block, f)
        for vector, parts in VECTORS.items():
            if all(p in columns for p in parts):
                columns[vector] = np.stack([columns[p] for p in parts], axis=-1)
        return columns


def expanded(columns: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The columns with each vector column ("wi") replaced by its components."""
    out = dict(columns)
    for vector, parts in VECTORS.items():
        if vector in out:
            array = np.asarray(out.pop(vector))
            out.update({p: array[:, k] for k, p in enumerate(parts)})
    return out


def _insert(words: np.ndarray, f: Field, values: np.ndarray) -> None:
    """OR a field's values into (N, words) uint64 words holding 32 bits each."""
    v = values.astype(np.int64).astype(np.uint64) & np.uint64(f.mask)
    for k in range(f.lsb // WORD_BITS, (f.lsb + f.width - 1) // WORD_BITS + 1):
        offset = k * WORD_BITS - f.lsb
        part = v >> np.uint64(offset) if offset >= 0 else v << np.uint64(-offset)
        words[:, k] |= part & _WORD_MASK


def _extract(words: np.ndarray, f: Field) -> np.ndarray:
    first = f.lsb // WORD_BITS
    shift = f.lsb - first * WORD_BITS
    low = words[:, first].copy()
    if first + 1 < words.shape[1]:
        low |= words[:, first + 1] << np.uint64(WORD_BITS)
    value = low >> np.uint64(shift)
    if shift + f.width > 2 * WORD_BITS:
        value |= words[:, first + 2] << np.uint64(2 * WORD_BITS - shift)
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


def _q31_fields(bus: str, names: tuple[str, ...], lsb: int = 0) -> tuple[Field, ...]:
    return tuple(Field(name, bus, lsb + 32 * k, 32, signed=True) for k, name in enumerate(names))


LAST = Field("last", "tlast", 0, 1)
SIDEBAND = _q31_fields("tuser", ("alpha", "wi_x", "wi_y", "wi_z"))  # tuser[127:0] of requests
HALF_VECTOR = (*_q31_fields("tdata", VECTORS["m"]), Field("pad", "tdata", 96, 32))
ERROR_LSB = 64  # the error flag's bit in m_axis_tuser at both levels


@dataclass(frozen=True)
class PortLevel:
    """A DUT top level: its ports and what the model says it answers."""

    name: str
    toplevel: str
    request: Port
    response: Port
    u_given: bool  # u0, u1 come in the request (block) or from the Sobol stage (top)
    ids: tuple[str, ...] = field(default=())  # request fields the response echoes
    profile: str = ""  # the profile file of its DUT, under profiles/ (its pins, localparams)

    def u(self, columns: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        """(u0, u1) as u32 of these requests: given, or the model's scrambled Sobol point."""
        if self.u_given:
            return columns["u0"].astype(np.uint64), columns["u1"].astype(np.uint64)
        return model.scrambled_sobol(columns["sample_index"], columns["pixel_id"])

    def expected(self, columns: dict[str, np.ndarray],
                 config: SamplerConfig) -> dict[str, np.ndarray]:
        """The model's response fields (int64 columns) to requests given as columns."""
        if self.u_given:
            m = model.ggx_vndf(columns["u0"], columns["u1"], columns["alpha"], columns["wi"],
                               config)
            error = model.ggx_vndf_error(columns["alpha"], columns["wi"], config)
        else:
            m, error = model.sample(columns["sample_index"], columns["pixel_id"],
                                    columns["alpha"], columns["wi"], config)
        m = np.asarray(m, dtype=np.int64)
        n = len(m)
        last = np.asarray(columns.get("last", np.zeros(n)), dtype=np.int64)
        out = {"m_x": m[:, 0], "m_y": m[:, 1], "m_z": m[:, 2], "pad": np.zeros(n, np.int64),
               "error": np.asarray(error, dtype=np.int64), "last": last}
        out.update({name: np.asarray(columns[name]).astype(np.int64) for name in self.ids})
        return {name: out[name] for name in self.response.names}


TOP = PortLevel(
    "top", "axis_vndf_sampler",
    request=Port((Field("sample_index", "tdata", 0, 32), Field("pixel_id", "tdata", 32, 32),
                  *SIDEBAND, LAST), {"tdata": 64, "tuser": 128, "tlast": 1}),
    response=Port((*HALF_VECTOR, Field("sample_index", "tuser", 0, 32),
                   Field("pixel_id", "tuser", 32, 32), Field("error", "tuser", ERROR_LSB, 1),
                   LAST), {"tdata": 128, "tuser": 65, "tlast": 1}),
    u_given=False, ids=("sample_index", "pixel_id"), profile="ours/axis_vndf_sampler.toml")

GGX_BLOCK = PortLevel(
    "block", "axis_ggx_vndf",
    request=Port((Field("u0", "tdata", 0, 32), Field("u1", "tdata", 32, 32), *SIDEBAND,
                  Field("tag", "tuser", 128, 64), LAST), {"tdata": 64, "tuser": 192, "tlast": 1}),
    response=Port((*HALF_VECTOR, Field("tag", "tuser", 0, 64),
                   Field("error", "tuser", ERROR_LSB, 1), LAST),
                  {"tdata": 128, "tuser": 65, "tlast": 1}),
    u_given=True, ids=("tag",), profile="ours/axis_ggx_vndf.toml")

LEVELS = {level.name: level for level in (TOP, GGX_BLOCK)}

# The scrambler and Sobol blocks' command and output beats.
OWEN_SCRAMBLER_REQUEST = Port((Field("x", "tdata", 0, 32), Field("seed", "tdata", 32, 32), LAST),
                              {"tdata": 64, "tlast": 1})
OWEN_SCRAMBLER_RESPONSE = Port((Field("x", "tdata", 0, 32), LAST), {"tdata": 32, "tlast": 1})
SOBOL_REQUEST = Port((Field("start", "tdata", 0, 32), Field("count", "tdata", 32, 32)),
                     {"tdata": 64})
SOBOL_RESPONSE = Port((Field("x0", "tdata", 0, 32), Field("x1", "tdata", 32, 32), LAST),
                      {"tdata": 64, "tlast": 1})


@dataclass
class Beat:
    """One AXI-Stream transfer as a monitor saw it: its field values and its handshake cycle."""

    values: dict[str, int]
    cycle: int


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
