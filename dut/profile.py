"""DUT profiles: one TOML file (profiles/<origin>/<block>.toml) describes one implementation of a
block of the sampler, and load() reads it into one typed DutProfile that the build, the profile
bench and the checks take. Nothing else needs to know the design's port names, number formats,
clock and reset, side inputs or ROM files.

A profile names its sources (a folder of the repository, or a design under the third-party root
with the build patches applied to it), its parameters, its clock and reset pins, its two stream
ports (AXI-Stream, a bare valid, or none for a free-running source) with every field's bits and
number format, the side inputs that are not stream fields and when the DUT samples them, which
axis of its vectors is the normal, its latency (declared, or measured when absent), ROM images,
internal probes (a pipeline stage's signals and the golden stage they answer to) and the check
its outputs answer to (a reference by name, its parameters, its error bound with the reason for
it, and the design's names of the reference's roles where they differ). Every problem in a
file is reported as a ProfileError naming the file and the key.
"""

from __future__ import annotations

import dataclasses
import os
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sampler_uvm.dut.handshake_model import Handshake
from sampler_uvm.dut.layout import Field, Port

REPOSITORY = Path(__file__).resolve().parent.parent
PROFILE_DIR = REPOSITORY / "profiles"
# the designs this project did not write (../shared/third_party beside the clone); another
# folder with SAMPLER_THIRD_PARTY
THIRD_PARTY_VARIABLE = "SAMPLER_THIRD_PARTY"
STREAM_KINDS = ("axis", "valid", "none")
SAMPLING = ("with_beat", "constant")
AXES = ("x", "y", "z")
BOUND_KINDS = ("bit_exact", "absolute", "relative", "angle")


class ProfileError(ValueError):
    """A profile file that cannot be used: names the file, the key and the problem."""


@dataclass(frozen=True)
class NumberFormat:
    """A fixed-point format: value = signed-or-unsigned int / 2^frac."""

    name: str
    bits: int
    signed: bool
    frac: int

    def to_real(self, raw: Any) -> Any:
        import numpy as np

        return np.asarray(raw, dtype=np.float64) / 2.0 ** self.frac

    def from_real(self, value: Any) -> Any:
        """Rounded to the nearest code and saturated to the format's range."""
        import numpy as np

        low = -(1 << (self.bits - 1)) if self.signed else 0
        high = (1 << (self.bits - 1)) - 1 if self.signed else (1 << self.bits) - 1
        scaled = np.rint(np.asarray(value, dtype=np.float64) * 2.0 ** self.frac)
        return np.clip(scaled, low, high).astype(np.int64)


FORMATS = {f.name: f for f in (
    NumberFormat("q1.31", 32, True, 31),
    NumberFormat("uq0.32", 32, False, 32),
    NumberFormat("u32", 32, False, 0),
    NumberFormat("u64", 64, False, 0),
    NumberFormat("bit", 1, False, 0),
)}


FLOWS = ("simulation", "synthesis")


@dataclass(frozen=True)
class Patch:
    """A unified diff applied to the copied sources before a build of the flows it names, and
    why."""

    path: Path
    reason: str
    flows: tuple[str, ...] = FLOWS


@dataclass(frozen=True)
class RomTable:
    """A ROM image described by its contents: entry i = scale * f((i + offset) / entries),
    f's argument floored at `floor`, the value saturated at `saturate` and truncated to the
    format's code (how a design's own test scripts write their images)."""

    function: str  # ROM_FUNCTIONS
    entries: int
    offset: float
    scale: float
    floor: float
    saturate: float
    format: NumberFormat


ROM_FUNCTIONS = ("inv_sqrt",)


@dataclass(frozen=True)
class Rom:
    """A ROM image the design reads with $readmemh from the simulation's working folder: a file
    of the design's, a table the profile describes (RomTable), or this project's generator
    (dut.roms) for the parameters. With both a file and a table, `use` picks one and the build
    reports the entries where they differ."""

    name: str  # the file name the RTL opens ("" for the generator's files)
    source: Path | None
    table: RomTable | None = None
    use: str = "file"  # "file" or "table"


@dataclass(frozen=True)
class Sources:
    root: Path
    files: tuple[Path, ...]
    wrappers: tuple[Path, ...]  # test-only RTL of ours beside the profile (a chain of blocks)
    top: str
    include_dirs: tuple[Path, ...]
    defines: dict[str, int]
    language: str  # "verilog2005" or "sv2012"
    patches: tuple[Patch, ...]
    roms: tuple[Rom, ...]
    simulators: tuple[str, ...]
    warnings_fatal: bool  # Verilator -Wall clean (ours) or not (a design brought as it is)
    verilator_flags: tuple[str, ...]  # e.g. --timing for a design with delays in initial blocks
    third_party: bool


@dataclass(frozen=True)
class Pins:
    """A clock or a reset: the pins driven from it (every clock pin of every port)."""

    pins: tuple[str, ...]
    active_low: bool = False
    synchronous: bool = True


@dataclass(frozen=True)
class StreamPort:
    """One stream port: its kind, the signal of each logical bus, its fields and formats."""

    kind: str  # STREAM_KINDS
    signals: dict[str, str]  # tvalid, tready, tdata, tuser, tlast, tstrb, tkeep -> pin
    port: Port
    formats: dict[str, NumberFormat]

    @property
    def has_ready(self) -> bool:
        return "tready" in self.signals


@dataclass(frozen=True)
class SideInput:
    """An input pin that is not a stream field (a view vector, a roughness, an id)."""

    name: str
    pins: tuple[str, ...]  # one pin per component (a vector has three)
    format: NumberFormat
    sampled: str  # SAMPLING: driven with each beat and held to the next, or held for a run


@dataclass(frozen=True)
class Bound:
    kind: str  # BOUND_KINDS
    value: float
    why: str


@dataclass(frozen=True)
class Probe:
    """An internal stage: its signals (hierarchical, from the top), the valid that marks its
    results, the golden stage it answers to and the scale the design stores it at."""

    name: str
    signals: tuple[str, ...]
    valid: str
    stage: str
    format: NumberFormat
    scale: float
    bound: Bound


@dataclass(frozen=True)
class Check:
    """What the outputs answer to: a reference by name with its parameters, and the bound."""

    reference: str
    parameters: dict[str, Any]
    bound: Bound
    local_bound: Bound | None = None  # the last stage alone, judged on what it was given
    roles: dict[str, str] = field(default_factory=dict)  # a reference role -> the design's name


@dataclass(frozen=True)
class Synthesis:
    """Parameters the synthesis of one FPGA family sets beyond the profile's (the family's
    form of the multiplies, as nox -s synth sets them)."""

    xc7: dict[str, int] = field(default_factory=dict)
    ecp5: dict[str, int] = field(default_factory=dict)


@dataclass(frozen=True)
class DutProfile:
    name: str
    path: Path
    description: str
    sources: Sources
    parameters: dict[str, int]
    clock: Pins
    reset: Pins
    input: StreamPort
    output: StreamPort
    side_inputs: tuple[SideInput, ...]
    normal_axis: str
    latency: int | None  # None: measured by the framework
    check: Check
    probes: tuple[Probe, ...] = field(default=())
    synthesis: Synthesis = field(default_factory=Synthesis)
    # localparams the environment reads by role: latency, fifo_depth (the shell's cycle model)
    localparams: dict[str, str] = field(default_factory=dict)
    # the cycle model its handshake answers to (None: none; the shell's where it declares the
    # shell's localparams)
    handshake: Handshake | None = None

    @property
    def side_pins(self) -> tuple[str, ...]:
        return tuple(pin for side in self.side_inputs for pin in side.pins)

    def name_of(self, role: str) -> str:
        """The design's name of a reference role: its field, the stem of its fields
        name_x/_y/_z, or its side input ([check] roles, where the names differ)."""
        return self.check.roles.get(role, role)

    def role_of(self, name: str) -> str:
        """The reference role the design's field or side input of that name plays."""
        return next((role for role, mapped in self.check.roles.items() if mapped == name), name)

    @property
    def side_roles(self) -> tuple[str, ...]:
        """The reference roles the side inputs play."""
        return tuple(self.role_of(side.name) for side in self.side_inputs)

    def format_of(self, role: str) -> NumberFormat | None:
        """The number format the design takes a reference role in (None: not an input)."""
        name = self.name_of(role)
        sides = {side.name: side.format for side in self.side_inputs}
        formats = self.input.formats
        return formats.get(name) or sides.get(name) or formats.get(f"{name}_x")


def third_party_root() -> Path:
    return Path(os.environ.get(THIRD_PARTY_VARIABLE) or REPOSITORY.parent / "shared"
                / "third_party")


class _Table:
    """A TOML table read key by key, each problem named with the file and the key's path."""

    def __init__(self, data: dict[str, Any], path: Path, where: str = "") -> None:
        self.data, self.path, self.where = data, path, where

    def fail(self, key: str, problem: str) -> ProfileError:
        return ProfileError(f"{self.path}: {self.where}{key}: {problem}")

    def get(self, key: str, kind: type | tuple[type, ...], default: Any = ...) -> Any:
        if key not in self.data:
            if default is ...:
                raise self.fail(key, "missing")
            return default
        value = self.data[key]
        if not isinstance(value, kind) or (isinstance(value, bool) and kind in (int, float)):
            names = kind.__name__ if isinstance(kind, type) else " or ".join(k.__name__
                                                                               for k in kind)
            raise self.fail(key, f"expected {names}, got {value!r}")
        return value

    def table(self, key: str, required: bool = True) -> _Table:
        value = self.get(key, dict, ... if required else {})
        return _Table(value, self.path, f"{self.where}{key}.")

    def choice(self, key: str, choices: tuple[str, ...], default: Any = ...) -> str:
        value = self.get(key, str, default)
        if value not in choices:
            raise self.fail(key, f"expected one of {choices}, got {value!r}")
        return str(value)

    def format(self, key: str) -> NumberFormat:
        name = self.get(key, str)
        if name not in FORMATS:
            raise self.fail(key, f"unknown number format {name!r}; known: {tuple(FORMATS)}")
        return FORMATS[name]

    def strings(self, key: str, default: Any = ...) -> tuple[str, ...]:
        value = self.get(key, (list, str), default)
        items = [value] if isinstance(value, str) else list(value)
        if not all(isinstance(item, str) for item in items):
            raise self.fail(key, f"expected strings, got {value!r}")
        return tuple(items)


def _file(table: _Table, key: str, base: Path, name: str) -> Path:
    path = base / name
    if not path.is_file():
        raise table.fail(key, f"{path} does not exist")
    return path


def _sources(table: _Table) -> Sources:
    third_party = "third_party" in table.data
    if third_party == ("repository" in table.data):
        raise table.fail("repository", "give exactly one of repository or third_party")
    if third_party:
        root = third_party_root() / table.get("third_party", str)
        if not root.is_dir():
            raise table.fail("third_party", f"{root} is not a folder (set "
                             f"{THIRD_PARTY_VARIABLE} to the third-party root)")
    else:
        root = REPOSITORY / table.get("repository", str)
    files = []
    for pattern in table.strings("files"):
        found = sorted(root.glob(pattern)) if any(c in pattern for c in "*?[") else [
            _file(table, "files", root, pattern)]
        if not found:
            raise table.fail("files", f"{root / pattern} matches no file")
        files += found
    wrappers = tuple(_file(table, "wrappers", table.path.parent, name)
                     for name in table.strings("wrappers", ()))
    patches = []
    for k, entry in enumerate(table.get("patches", list, [])):
        patch = _Table(entry, table.path, f"{table.where}patches[{k}].")
        flows = patch.strings("flows", FLOWS)
        if not set(flows) <= set(FLOWS):
            raise patch.fail("flows", f"expected some of {FLOWS}, got {flows}")
        patches.append(Patch(_file(patch, "file", table.path.parent, patch.get("file", str)),
                             patch.get("reason", str), flows))
    roms = []
    for k, entry in enumerate(table.get("roms", list, [])):
        rom = _Table(entry, table.path, f"{table.where}roms[{k}].")
        if rom.get("generator", str, "") == "sampler":
            roms.append(Rom("", None))
            continue
        contents = None
        if "table" in rom.data:
            spec = rom.table("table")
            contents = RomTable(spec.choice("function", ROM_FUNCTIONS),
                             spec.get("entries", int), float(spec.get("offset", (int, float))),
                             float(spec.get("scale", (int, float))),
                             float(spec.get("floor", (int, float), 0.0)),
                             float(spec.get("saturate", (int, float))), spec.format("format"))
        source = _file(rom, "file", root, rom.get("file", str)) if "file" in rom.data else None
        if source is None and contents is None:
            raise rom.fail("file", "a ROM needs a file, a table or generator = \"sampler\"")
        use = rom.choice("use", ("file", "table"), "file" if source else "table")
        if (use == "file" and source is None) or (use == "table" and contents is None):
            raise rom.fail("use", f"uses its {use}, which it does not give")
        roms.append(Rom(rom.get("name", str), source, contents, use))
    defines = table.get("defines", dict, {})
    return Sources(
        root=root, files=tuple(files), wrappers=wrappers, top=table.get("top", str),
        include_dirs=tuple(root / d for d in table.strings("include_dirs", ())),
        defines={str(k): int(v) for k, v in defines.items()},
        language=table.choice("language", ("verilog2005", "sv2012")),
        patches=tuple(patches), roms=tuple(roms),
        simulators=table.strings("simulators", ("verilator", "icarus")),
        warnings_fatal=table.get("warnings_fatal", bool, not third_party),
        verilator_flags=table.strings("verilator_flags", ()),
        third_party=third_party)


def _stream(table: _Table) -> StreamPort:
    kind = table.choice("kind", STREAM_KINDS)
    signals = {str(k): str(v) for k, v in table.get("signals", dict, {}).items()}
    needed = {"axis": ("tvalid", "tdata"), "valid": ("tvalid",), "none": ()}[kind]
    for name in needed:
        if name not in signals:
            raise table.fail("signals", f"a {kind} port needs its {name} pin")
    widths = {str(k): int(v) for k, v in table.get("widths", dict, {}).items()}
    fields, formats = [], {}
    for k, entry in enumerate(table.get("fields", list, [])):
        item = _Table(entry, table.path, f"{table.where}fields[{k}].")
        number = item.format("format")
        name = item.get("name", str)
        bus = item.get("bus", str, "tdata")
        if bus not in widths:
            raise item.fail("bus", f"{bus!r} has no width in {table.where}widths")
        fields.append(Field(name, bus, item.get("lsb", int), number.bits, number.signed))
        formats[name] = number
    try:
        port = Port(tuple(fields), widths)
    except ValueError as error:
        raise table.fail("fields", str(error)) from None
    return StreamPort(kind, signals, port, formats)


def _bound(table: _Table) -> Bound:
    kind = table.choice("kind", BOUND_KINDS)
    value = 0.0 if kind == "bit_exact" else float(table.get("value", (int, float)))
    return Bound(kind, value, table.get("why", str))


def _check(table: _Table, input_port: StreamPort, side_inputs: list[SideInput]) -> Check:
    roles = {str(k): str(v) for k, v in table.get("roles", dict, {}).items()}
    names = set(input_port.port.names) | {side.name for side in side_inputs}
    for role, name in roles.items():
        if name not in names and f"{name}_x" not in names:
            raise table.fail(f"roles.{role}", f"{name!r} is no input field, fields {name}_x/y/z "
                             f"or side input of the design")
    return Check(table.get("reference", str), dict(table.get("parameters", dict, {})),
                 _bound(table.table("bound")),
                 _bound(table.table("local_bound")) if "local_bound" in table.data else None,
                 roles)


def load(path: Path | str) -> DutProfile:
    """The profile in a TOML file; ProfileError names the first problem found."""
    path = Path(path).resolve()
    if not path.is_file():
        raise ProfileError(f"{path}: no such profile file")
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as error:
        raise ProfileError(f"{path}: not TOML: {error}") from None
    top = _Table(data, path)
    name, description = top.get("name", str), top.get("description", str)
    sources = _sources(top.table("sources"))
    clock = top.table("clock")
    reset = top.table("reset")
    side_inputs = []
    for k, entry in enumerate(top.get("side_inputs", list, [])):
        side = _Table(entry, path, f"side_inputs[{k}].")
        side_inputs.append(SideInput(side.get("name", str), side.strings("pins"),
                                     side.format("format"),
                                     side.choice("sampled", SAMPLING, "with_beat")))
    probes = []
    for k, entry in enumerate(top.get("probes", list, [])):
        probe = _Table(entry, path, f"probes[{k}].")
        probes.append(Probe(probe.get("name", str), probe.strings("signals"),
                            probe.get("valid", str), probe.get("stage", str),
                            probe.format("format"), float(probe.get("scale", (int, float), 1.0)),
                            _bound(probe.table("bound"))))
    if "probes_of" in data:
        # the probes of a block this design instantiates, under its instance name
        inner = top.table("probes_of")
        block = load(_file(inner, "profile", path.parent, inner.get("profile", str)))
        prefix = inner.get("instance", str) + "."
        probes += [Probe(probe.name, tuple(prefix + s for s in probe.signals),
                         prefix + probe.valid, probe.stage, probe.format, probe.scale,
                         probe.bound) for probe in block.probes]
    check = top.table("check")
    input_port = _stream(top.table("input"))
    latency = top.get("latency", (int, str))
    if latency != "measured" and not (isinstance(latency, int) and latency >= 0):
        raise top.fail("latency", f"expected a cycle count or \"measured\", got {latency!r}")
    localparams = {str(k): str(v) for k, v in top.table("localparams", False).data.items()}
    shell = Handshake.SHELL if {"latency", "fifo_depth"} <= localparams.keys() else None
    handshake = (Handshake(top.choice("handshake", tuple(Handshake))) if "handshake" in data
                 else shell)
    if handshake is Handshake.SHELL and shell is None:
        raise top.fail("handshake", "the shell's cycle model is sized by [localparams] latency "
                                    "and fifo_depth, which are not declared")
    return DutProfile(
        name=name, path=path, description=description, sources=sources,
        parameters={str(k): int(v) for k, v in top.get("parameters", dict, {}).items()},
        clock=Pins(clock.strings("pins")),
        reset=Pins(reset.strings("pins"), reset.get("active_low", bool),
                   reset.get("synchronous", bool)),
        input=input_port, output=_stream(top.table("output")),
        side_inputs=tuple(side_inputs),
        normal_axis=top.choice("normal_axis", AXES, "z"),
        latency=None if latency == "measured" else int(latency),
        check=_check(check, input_port, side_inputs),
        probes=tuple(probes),
        localparams=localparams,
        handshake=handshake,
        synthesis=Synthesis(**{family: {str(k): int(v) for k, v in values.items()}
                               for family, values in top.table("synthesis", False).data.items()
                               if family in ("xc7", "ecp5")}))


def with_root(design: DutProfile, root: Path) -> DutProfile:
    """The same design read from a copy of its source folder (a mutant's RTL): its files and
    include folders at the same places under root."""
    sources = design.sources
    moved = dataclasses.replace(
        sources, root=root,
        files=tuple(root / path.relative_to(sources.root) for path in sources.files),
        include_dirs=tuple(root / path.relative_to(sources.root)
                           for path in sources.include_dirs))
    return dataclasses.replace(design, sources=moved)


def profiles(origin: str) -> list[Path]:
    """The profile files of one origin folder (profiles/paper, profiles/ours)."""
    return sorted((PROFILE_DIR / origin).glob("*.toml"))
