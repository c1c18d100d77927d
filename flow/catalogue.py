"""The one catalogue of faults and mutants (flow/catalogue.toml), read by the fault build, the
proofs and the mutation session alike. The design's RTL carries none of it.

Each entry is a source edit of the RTL (a fault may need a few), named by text rather than by
line number so that edits elsewhere leave it valid (mutate.locate), with the roles it plays:

  fault    one fault of the fault build: every fault's edits in one copy of the RTL written under
           the build folder, each chosen at run time by +sampler_fault=N (N its place among the
           faults), for the proofs that the environment's checkers and the benches' checks fire
           (tests/test_faults.py, tests/test_rtl.py); `declare` holds the registers only it needs
  proof    the formal proof that must fail on it (python -m sampler_uvm.flow.formal --mutants),
           and with `replay` the profile whose design replays the counterexample
  session  one of the mutation session's curated mutants (python -m sampler_uvm.benches.mutation
           --catalogue), which the tests must kill; `gate` the slice the gate runs, `one_killer`
           why only one test can see it
"""

from __future__ import annotations

import hashlib
import shutil
import tomllib
from dataclasses import dataclass
from pathlib import Path

from filelock import FileLock

from sampler_uvm.flow import mutate

CATALOGUE = Path(__file__).with_name("catalogue.toml")
PLUSARG = "sampler_fault"
_EDIT_KEYS = {"file", "line_with", "above", "original", "replacement"}
_KEYS = {"name", "class", "why", "edits", "declare", "fault", "proof", "replay",
         "replay_internal", "session", "gate", "one_killer"} | _EDIT_KEYS


@dataclass(frozen=True)
class Edit:
    file: str  # in the RTL folder
    original: str
    replacement: str
    line_with: str | None = None
    above: str | None = None


@dataclass(frozen=True)
class Entry:
    name: str
    kind: str  # its class of bug
    why: str
    edits: tuple[Edit, ...]
    declare: str = ""
    fault: bool = False
    proof: str | None = None
    replay: str | None = None
    session: bool = False
    gate: bool = False
    one_killer: str = ""
    replay_internal: bool = False

    def located(self, rtl_dir: Path) -> list[mutate.Mutant]:
        return [mutate.locate(rtl_dir, e.file, e.original, e.replacement, self.kind,
                              e.line_with, e.above) for e in self.edits]

    def mutant(self, rtl_dir: Path) -> mutate.Mutant:
        """The entry as a single-point mutant (a proof's or the session's)."""
        if len(self.edits) != 1 or self.declare:
            raise ValueError(f"{CATALOGUE.name}: {self.name} is {len(self.edits)} edits"
                             f"{' and declarations' if self.declare else ''}, not one mutant")
        return self.located(rtl_dir)[0]


def load(path: Path = CATALOGUE) -> list[Entry]:
    """Every entry, checked for the keys it may have; an error names the entry and the key."""
    entries = []
    for item in tomllib.loads(path.read_text())["mutant"]:
        name = item.get("name", "?")
        unknown = set(item) - _KEYS
        if unknown:
            raise ValueError(f"{path.name}: {name}: unknown keys {sorted(unknown)}")
        missing = {"name", "class", "why"} - set(item)
        if missing:
            raise ValueError(f"{path.name}: {name}: missing {sorted(missing)}")
        edits = item.get("edits") or [{k: item[k] for k in _EDIT_KEYS if k in item}]
        for edit in edits:
            if not {"file", "original", "replacement"} <= set(edit) or set(edit) - _EDIT_KEYS:
                raise ValueError(f"{path.name}: {name}: an edit needs file, original and "
                                 f"replacement (and line_with or above), got {sorted(edit)}")
        entries.append(Entry(name, item["class"], item["why"],
                             tuple(Edit(**edit) for edit in edits),
                             item.get("declare", "").strip(), item.get("fault", False),
                             item.get("proof"), item.get("replay"), item.get("session", False),
                             item.get("gate", False), item.get("one_killer", ""),
                             item.get("replay_internal", False)))
    names = [e.name for e in entries]
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:
        raise ValueError(f"{path.name}: entries named twice: {repeated}")
    return entries


@dataclass(frozen=True)
class Fault:
    number: int  # +sampler_fault=number chooses it
    why: str


def faults(entries: list[Entry] | None = None) -> dict[str, Fault]:
    """The fault build's faults by name, numbered from 1 in the catalogue's order."""
    chosen = [e for e in (entries if entries is not None else load()) if e.fault]
    return {e.name: Fault(number, e.why) for number, e in enumerate(chosen, start=1)}


def plusargs(name: str) -> list[str]:
    """The simulator arguments that choose one fault of the fault build."""
    table = faults()
    if name not in table:
        raise ValueError(f"no fault {name!r} in {CATALOGUE.name}; faults: {', '.join(table)}")
    return [f"+{PLUSARG}={table[name].number}"]


_CHOICE = (f"// the fault build ({CATALOGUE.name}): the fault +{PLUSARG}=N chooses, 0 for none\n"
           f"integer {PLUSARG};\n"
           f'initial if (!$value$plusargs("{PLUSARG}=%d", {PLUSARG})) {PLUSARG} = 0;\n')


def fault_rtl(rtl_dir: Path, build_root: Path) -> Path:
    """The fault build's RTL: a copy of rtl_dir with every fault's edits, each taking effect
    only when +sampler_fault names it, and their declarations. Written once per RTL and
    catalogue under build_root/fault-rtl (a lock keeps parallel builds from writing it
    twice); returns its folder."""
    digest = hashlib.sha1(CATALOGUE.read_bytes())
    for path in sorted(rtl_dir.rglob("*.v*")):
        digest.update(str(path.relative_to(rtl_dir)).encode() + b"\0" + path.read_bytes())
    out = build_root / "fault-rtl" / digest.hexdigest()[:10]
    out.parent.mkdir(parents=True, exist_ok=True)
    with FileLock(str(out) + ".lock"):
        if not (out / ".complete").is_file():
            _write_fault_rtl(rtl_dir, out)
            (out / ".complete").touch()
    return out


def _write_fault_rtl(rtl_dir: Path, out: Path) -> None:
    if out.exists():
        shutil.rmtree(out)
    shutil.copytree(rtl_dir, out)
    entries = [e for e in load() if e.fault]
    numbers = faults(entries)
    # (file, line) -> {(column, original): [(number, replacement)]}
    sites: dict[tuple[str, int], dict[tuple[int, str], list[tuple[int, str]]]] = {}
    declarations: dict[str, list[str]] = {}
    for entry in entries:
        number = numbers[entry.name].number
        for mutant in entry.located(rtl_dir):
            spans = sites.setdefault((mutant.file, mutant.line), {})
            spans.setdefault((mutant.column, mutant.original), []).append(
                (number, mutant.replacement))
        if entry.declare:
            file = entry.edits[0].file
            declarations.setdefault(file, []).append(
                f"// fault {number}, {entry.name}\n{entry.declare}\n")
    for file in sorted({file for file, _ in sites}):
        path = out / file
        lines = path.read_text().split("\n")
        for (site_file, number), spans in sites.items():
            if site_file == file:
                lines[number - 1] = _guarded(lines[number - 1], spans, f"{file}:{number}")
        end = max(i for i, text in enumerate(lines) if text.startswith("endmodule"))
        lines[end:end] = [_CHOICE + "".join(declarations.get(file, []))]
        path.write_text("\n".join(lines))


def _guarded(text: str, spans: dict[tuple[int, str], list[tuple[int, str]]], where: str) -> str:
    """text with each span replaced by a choice among its faults' replacements, the original
    when none is chosen; spans that overlap without being the same are an error."""
    ordered = sorted(spans, reverse=True)
    for (column, original), (next_column, _) in zip(ordered[1:], ordered, strict=False):
        if column + len(original) > next_column:
            raise ValueError(f"{where}: two fault edits overlap ({original!r} at column "
                             f"{column}); give them the same original or apart")
    for column, original in ordered:
        choices = "".join(f"({PLUSARG} == {number}) ? ({replacement}) : "
                          for number, replacement in spans[(column, original)])
        text = f"{text[:column]}({choices}({original})){text[column + len(original):]}"
    return text

