"""Single-point mutants of the RTL, generated from the source text rather than listed by hand:
every site of an operator, comparison, constant, shift amount, enable, reset or negation in
dut/rtl/*.v (outside comments, strings and `define lines) becomes one candidate mutant, and a
session samples from all of them with a seed.

A mutant is a location and a replacement; `apply` writes a copy of the RTL with that one change.
Whether the gate's tests kill it is the mutation session's business (benches/mutation.py).
Yosys' own `mutate` pass works on a netlist of one module and cannot be replayed by the
simulators the tests run, so the mutants here are source edits that every tool reads alike.
"""

from __future__ import annotations

import random
import re
import shutil
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

# (class, pattern, replacement function of the match). Patterns match single tokens; the
# negative look-arounds keep them off the longer operators they are part of.
_NOT_OP = r"(?<![-+*/%<>=!&|^~])"
_NOT_OP_AFTER = r"(?![-+*/%<>=&|^~:])"
OPERATORS: list[tuple[str, re.Pattern[str], Callable[[re.Match[str]], str]]] = [
    ("arithmetic", re.compile(_NOT_OP + r"\+" + _NOT_OP_AFTER), lambda m: "-"),
    ("arithmetic", re.compile(_NOT_OP + r"-" + _NOT_OP_AFTER), lambda m: "+"),
    ("logic", re.compile(r"&&"), lambda m: "||"),
    ("logic", re.compile(r"\|\|"), lambda m: "&&"),
    ("logic", re.compile(_NOT_OP + r"&" + r"(?![&=])"), lambda m: "|"),
    ("logic", re.compile(_NOT_OP + r"\|" + r"(?![|=])"), lambda m: "&"),
    ("logic", re.compile(_NOT_OP + r"\^" + r"(?![=~])"), lambda m: "|"),
    ("comparison", re.compile(r"=="), lambda m: "!="),
    ("comparison", re.compile(r"!="), lambda m: "=="),
    ("comparison", re.compile(r"(?<![<>=!])>=(?!=)"), lambda m: ">"),
    ("comparison", re.compile(r"(?<![-<>=])>(?![>=])"), lambda m: ">="),
    # `<` only: `<=` is also the non-blocking assignment
    ("comparison", re.compile(r"(?<![<])<(?![<=])"), lambda m: "<="),
    ("negation", re.compile(r"!(?!=)"), lambda m: ""),
    ("constant", re.compile(r"\b(\d+)'(s?)d(\d+)\b"),
     lambda m: f"{m[1]}'{m[2]}d{int(m[3]) + 1}"),
    ("constant", re.compile(r"\b(\d+)'(s?)d([1-9]\d*)\b"),
     lambda m: f"{m[1]}'{m[2]}d{int(m[3]) - 1}"),
    ("shift", re.compile(r"(<<<|>>>|<<|>>) (\d+)\b"), lambda m: f"{m[1]} {int(m[2]) + 1}"),
    ("slice", re.compile(r"\[(\d+):(\d+)\]"),
     lambda m: f"[{int(m[1]) + 1}:{int(m[2]) + 1}]" if int(m[2]) == 0
     else f"[{int(m[1]) - 1}:{int(m[2]) - 1}]"),
    ("enable", re.compile(r"\bif \(ce\)"), lambda m: "if (1'b1)"),
    ("reset", re.compile(r"\bif \(rst\)"), lambda m: "if (1'b0)"),
    ("reset", re.compile(r"\brst \?"), lambda m: "1'b0 ?"),
]
CLASSES = sorted({name for name, _, _ in OPERATORS})


@dataclass(frozen=True)
class Mutant:
    file: str  # name inside the RTL folder
    line: int  # 1-based
    column: int  # 0-based, of the replaced text in its line
    original: str
    replacement: str
    operator: str  # its class

    @property
    def name(self) -> str:
        return f"{Path(self.file).stem}:{self.line}:{self.column}:{self.operator}"

    def diff(self) -> str:
        return f"{self.file}:{self.line}: {self.original!r} -> {self.replacement!r}"

    def apply(self, rtl_dir: Path, out_dir: Path) -> Path:
        """A copy of rtl_dir in out_dir with this one change; returns out_dir."""
        if out_dir.exists():
            shutil.rmtree(out_dir)
        shutil.copytree(rtl_dir, out_dir)
        path = out_dir / self.file
        lines = path.read_text().split("\n")
        text = lines[self.line - 1]
        if text[self.column:self.column + len(self.original)] != self.original:
            raise ValueError(f"{self.name}: expected {self.original!r} at column {self.column} "
                             f"of {self.file}:{self.line}, found {text!r}")
        lines[self.line - 1] = (text[:self.column] + self.replacement
                                + text[self.column + len(self.original):])
        path.write_text("\n".join(lines))
        return out_dir


def _code(line: str, in_block_comment: bool) -> tuple[str, bool]:
    """line with comments and strings blanked to spaces (columns kept), and whether a block
    comment continues past it."""
    out = []
    i = 0
    while i < len(line):
        if in_block_comment:
            end = line.find("*/", i)
            stop = len(line) if end < 0 else end + 2
            out.append(" " * (stop - i))
            in_block_comment = end < 0
            i = stop
        elif line.startswith("//", i):
            out.append(" " * (len(line) - i))
            break
        elif line.startswith("/*", i):
            in_block_comment = True
        elif line[i] == '"':
            end = line.find('"', i + 1)
            stop = len(line) if end < 0 else end + 1
            out.append(" " * (stop - i))
            i = stop
        else:
            out.append(line[i])
            i += 1
    return "".join(out), in_block_comment


def candidates(rtl_dir: Path) -> list[Mutant]:
    """Every mutant site of every module file, in file and line order."""
    found = []
    for path in sorted(rtl_dir.glob("*.v")):
        in_comment = in_unused = False
        for number, line in enumerate(path.read_text().split("\n"), start=1):
            code, in_comment = _code(line, in_comment)
            stripped = code.strip()
            if in_unused or stripped.startswith("wire unused"):
                in_unused = ";" not in code  # the idiom may run over several lines
                continue
            # directives, parameters, ports and the unused-bits idiom are not behaviour to
            # mutate (a mutant there is equivalent by construction); a declaration is, right of
            # its '=' (a continuous assignment), not its widths
            if (not stripped
                    or stripped.startswith(("`", "module", "parameter", "localparam", "input",
                                            "output", "integer", "genvar", "function",
                                            "endfunction"))):
                continue
            start = 0
            if stripped.startswith(("wire", "reg")):
                if "=" not in code:
                    continue
                start = code.index("=") + 1
            for operator, pattern, replace in OPERATORS:
                for match in pattern.finditer(code, start):
                    found.append(Mutant(path.name, number, match.start(), match.group(0),
                                        replace(match), operator))
    return found


def locate(rtl_dir: Path, file: str, original: str, replacement: str, operator: str,
           line_with: str | None = None, above: str | None = None) -> Mutant:
    """A mutant named by text rather than by line number, so it survives edits elsewhere in
    the file: the one line containing line_with, or the nearest line holding original above the
    one line containing above (for a construct such as `if (ce)` that many lines share); the
    change is at original's first column in that line."""
    lines = (rtl_dir / file).read_text().split("\n")
    key = line_with if line_with is not None else above
    if key is None:
        raise ValueError(f"{file}: a catalogue mutant needs line_with or above")
    hits = [i for i, text in enumerate(lines) if key in text]
    if len(hits) != 1:
        raise ValueError(f"{file}: {key!r} is on {len(hits)} lines (lines "
                         f"{[i + 1 for i in hits]}), expected exactly one")
    index = hits[0]
    if line_with is None:
        index = next((i for i in range(index - 1, -1, -1) if original in lines[i]), -1)
        if index < 0:
            raise ValueError(f"{file}: no {original!r} above the line with {above!r}")
    if original not in lines[index]:
        raise ValueError(f"{file}:{index + 1}: {original!r} not in {lines[index]!r}")
    return Mutant(file, index + 1, lines[index].index(original), original, replacement, operator)


def sample(rtl_dir: Path, count: int, seed: int) -> list[Mutant]:
    """count mutants drawn without replacement from all candidates, every class represented
    when count allows, in a seeded order."""
    everything = candidates(rtl_dir)
    rng = random.Random(seed)
    by_class = {name: [m for m in everything if m.operator == name] for name in CLASSES}
    chosen = [rng.choice(group) for group in by_class.values() if group][:count]
    rest = [m for m in everything if m not in chosen]
    chosen += rng.sample(rest, min(count - len(chosen), len(rest)))
    return chosen
