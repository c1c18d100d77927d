"""Equivalent mutants by proof, as mcy judges them: a mutant that survived every bench is
equivalent only when a formal check finds no input sequence on which it differs from the design.

The mutated module and the original are elaborated at the parameters of every instance the
design gives that module (each top of the hierarchy, in the paper and the high-precision
configuration: a constant multiplier at its default constant is not the one the datapath holds),
flattened, and joined in a miter (Yosys `miter -equiv`: the same inputs into both, an assertion
that every output agrees). Both copies start from the same state, every register zero, and the
inputs include rst at any cycle, so a mutant that touches a reset is seen by the reset that
follows. Yosys' SAT-based temporal induction (`sat -tempinduct`) then answers, per instance:

  proven   induction closed: the outputs agree at every cycle of every input sequence
  bounded  no difference within DEPTH cycles, and induction did not close by then (a deep
           pipeline or a counter whose states induction cannot tell apart from unreachable ones)
  differs  a counterexample within DEPTH cycles at the module's ports; the instance's context
           may still never drive it, so the mutant stays a survivor, a candidate gap in the tests
  unknown  the solver gave no answer in time, or Yosys could not build the miter

A mutant is equivalent when every instance is proven or bounded; the verdict says which, with the
depth. Mutants are checked at module level, so `differs` is conservative: no mutant is called
equivalent on a hand-written argument.

    python -m sampler_uvm.flow.equivalence FILE LINE COLUMN ORIGINAL REPLACEMENT
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import subprocess
import time
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path

from sampler_uvm.dut import roms
from sampler_uvm.dut.model import HIGH_PRECISION_CONFIG, PAPER_CONFIG, SamplerConfig
from sampler_uvm.flow import mutate, toolchain
from sampler_uvm.flow.formal import copy_rtl, missing_tools, run_yosys

DEPTH = 24  # cycles the base case is searched and the induction extended to
CONFIGS = (PAPER_CONFIG, HIGH_PRECISION_CONFIG)
DEFAULT_OUT = Path("build/equivalence")
SAT_TIMEOUT_S = 120  # one SAT call's limit: a datapath's induction step can take hours
COUNTEREXAMPLE = "counterexample.vcd"  # the inputs that tell the two apart, cycle by cycle


class Kind(StrEnum):
    PROVEN = "proven"
    BOUNDED = "bounded"
    DIFFERS = "differs"
    UNKNOWN = "unknown"


@dataclass
class Verdict:
    kind: Kind
    depth: int  # the induction's length (proven), the cycles searched (bounded), the step seen
    seconds: float
    detail: str
    instances: int = 1

    @property
    def equivalent(self) -> bool:
        return self.kind in (Kind.PROVEN, Kind.BOUNDED)

    def text(self) -> str:
        what = {Kind.PROVEN: f"proven equivalent (induction of length {self.depth})",
                Kind.BOUNDED: f"equivalent for {self.depth} cycles (bounded: induction did not "
                              f"close)",
                Kind.DIFFERS: f"differs at cycle {self.depth}",
                Kind.UNKNOWN: "no answer"}[self.kind]
        return (f"{what} at {self.instances} instance parameter set(s), {self.seconds:.0f} s"
                + (f": {self.detail}" if self.detail else ""))


def roots(rtl_dir: Path) -> list[str]:
    """The tops of the hierarchy: modules no other module instantiates."""
    hierarchy = toolchain.module_hierarchy(rtl_dir)
    inner = {m for name, inside in hierarchy.items() for m in inside if m != name}
    return sorted(set(hierarchy) - inner)


def _chparams(parameters: dict[str, str]) -> str:
    return "".join(f" -chparam {name} {value}" for name, value in parameters.items())


def _verilog_constant(rtlil: str) -> str:
    """A parameter value as RTLIL writes it (32'0101..., s32'..., a decimal, a string) as a
    Verilog constant that `hierarchy -chparam` reads."""
    sized = re.fullmatch(r"(s?)(\d+)'([01xz]+)", rtlil)
    if sized:
        return f"{sized[2]}'{sized[1]}b{sized[3]}"
    return rtlil


def _write_roms(folder: Path) -> None:
    for config in CONFIGS:  # $readmemh reads them at elaboration, from the working folder
        roms.write_roms(folder, config.lut_bits, config.interp)


def instance_parameters(out: Path, rtl_dir: Path | None = None,
                        configs: tuple[SamplerConfig, ...] = CONFIGS,
                        tops: tuple[str, ...] = ()) -> dict[str, list[dict[str, str]]]:
    """module -> every distinct parameter set its instances have, over tops (default every top
    of the hierarchy) in every configuration, read from Yosys' elaborated design (written once
    to out/instances.json and reused while the RTL and the tops are unchanged)."""
    rtl_dir = rtl_dir or toolchain.RTL_DIR
    tops = tops or tuple(roots(rtl_dir))
    cache = out / "instances.json"
    key = [toolchain.rtl_digest(), list(tops), [c.name for c in configs]]
    if cache.is_file():
        saved = json.loads(cache.read_text())
        if saved["key"] == key:
            return {name: sets for name, sets in saved["modules"].items()}
    folder = out / "elaboration"
    shutil.rmtree(folder, ignore_errors=True)
    sources = " ".join(copy_rtl(rtl_dir, folder))
    _write_roms(folder)
    found: dict[str, list[dict[str, str]]] = {}
    for top in tops:
        takes = toolchain.BLOCK_PARAMETERS.get(top, set())
        for config in configs if takes else configs[:1]:
            chparams = {k: str(v) for k, v in config.parameters.items() if k in takes}
            completed = run_yosys(f"read_verilog -sv -I. {sources}\n"
                               f"hierarchy -top {top}{_chparams(chparams)}\n"
                               "write_rtlil design.il\n", folder, 600)
            if completed.returncode:
                raise RuntimeError(f"elaborating {top} ({config.name}) failed: "
                                   f"{_last_error(folder)}")
            design = (folder / "design.il").read_text()
            for name, parameters in _modules(design):
                sets = found.setdefault(name, [])
                if parameters not in sets:
                    sets.append(parameters)
    out.mkdir(parents=True, exist_ok=True)
    cache.write_text(json.dumps({"key": key, "modules": found}, indent=1))
    return found


def _modules(design: str) -> list[tuple[str, dict[str, str]]]:
    """(module name as written in the source, its parameters) of each module of an RTLIL
    design: a derived module is named by its hdlname attribute; its parameter lines follow its
    `module` line at two spaces (a cell's are at four)."""
    modules = []
    for hdlname, name, lines in re.findall(
            r'(?:attribute \\hdlname "(\S+)"\n(?:attribute .*\n)*)?module (\S+)\n'
            r"((?:  parameter .*\n)*)", design):
        parameters = {p: _verilog_constant(v)
                      for p, v in re.findall(r"parameter (?:signed )?\\(\S+) (\S+)", lines)}
        modules.append((hdlname or name.lstrip("\\"), parameters))
    return modules


def _last_error(folder: Path) -> str:
    log = folder / "job.log"
    text = log.read_text() if log.is_file() else ""
    errors = [line.strip() for line in text.splitlines() if line.startswith("ERROR")]
    return errors[-1] if errors else (text.strip().splitlines() or ["no log"])[-1]


def miter_script(module: str, gold: list[str], gate: list[str], parameters: dict[str, str],
                 depth: int) -> str:
    """The Yosys script that elaborates module twice (gold: the design's files, gate: the
    mutant's) at parameters, joins them in a miter and runs temporal induction on it."""
    def side(name: str, files: list[str]) -> list[str]:
        return [f"read_verilog -sv -I{name} {' '.join(files)}",
                f"hierarchy -top {module}{_chparams(parameters)}", "proc", "flatten",
                "memory -nomap", "memory_map", "opt_clean", f"rename {module} {name}"]

    return "\n".join([
        *side("gold", gold), "design -stash gold_design", *side("gate", gate),
        "design -copy-from gold_design gold",
        "miter -equiv -flatten -make_assert gold gate miter",
        "hierarchy -top miter",
        # the same initial state in both copies, so what the two share opt merges into one
        "zinit -all", "opt -full",
        f"sat -prove-asserts -tempinduct -set-init-zero -seq 1 -maxsteps {depth} "
        f"-timeout {SAT_TIMEOUT_S} -dump_vcd {COUNTEREXAMPLE} miter", ""])


def _answer(log: str, depth: int) -> tuple[Kind, int, str]:
    """The verdict of one miter's `sat -tempinduct` log, and the induction length it reached."""
    lengths = re.findall(r"\*\* Trying induction with length (\d+) \*\*", log)
    length = int(lengths[-1]) if lengths else 0
    if "Induction step proven: SUCCESS!" in log:
        return Kind.PROVEN, length, ""
    if "model found for base case: FAIL!" in log:
        return Kind.DIFFERS, length, ""
    if "Reached maximum number of time steps" in log:
        return Kind.BOUNDED, depth, ""
    held = re.findall(r"Base case for induction length (\d+) proven", log)
    return Kind.UNKNOWN, length, (f"a SAT call ran past {SAT_TIMEOUT_S} s at induction length "
                                  f"{length} (the base case held for "
                                  f"{held[-1] if held else 0} cycles)")


def check(mutant: mutate.Mutant, out: Path, instances: dict[str, list[dict[str, str]]],
          rtl_dir: Path | None = None, depth: int = DEPTH, timeout_s: float = 900) -> Verdict:
    """The verdict on one mutant, worked out in out (made anew): each parameter set of its
    module in turn, stopping at the first that differs or gives no answer."""
    rtl_dir = rtl_dir or toolchain.RTL_DIR
    module = Path(mutant.file).stem
    started = time.monotonic()
    shutil.rmtree(out, ignore_errors=True)
    copy_rtl(rtl_dir, out / "gold")
    mutant.apply(rtl_dir, out / "gate")
    _write_roms(out)
    files = [p.name for p in toolchain.design_sources(module, rtl_dir) if p.suffix == ".v"]
    sets = instances.get(module, [])
    if not sets:
        return Verdict(Kind.UNKNOWN, 0, 0.0, f"{module} has no instance in any top", 0)
    answers: list[tuple[Kind, int]] = []
    for number, parameters in enumerate(sets, start=1):
        script = miter_script(module, [f"gold/{f}" for f in files],
                              [f"gate/{f}" for f in files], parameters, depth)
        try:
            completed = run_yosys(script, out, timeout_s)
        except subprocess.TimeoutExpired:
            return Verdict(Kind.UNKNOWN, 0, time.monotonic() - started,
                           f"no answer within {timeout_s:.0f} s", number)
        log = (out / "job.log").read_text() if (out / "job.log").is_file() else ""
        if completed.returncode and "Solving problem" not in log:
            error = [line for line in (completed.stdout + completed.stderr).splitlines()
                     if "ERROR" in line]
            return Verdict(Kind.UNKNOWN, 0, time.monotonic() - started,
                           f"Yosys: {error[-1] if error else _last_error(out)}", number)
        kind, steps, detail = _answer(log, depth)
        if kind in (Kind.DIFFERS, Kind.UNKNOWN):
            where = ", ".join(f"{k}={v}" for k, v in parameters.items()) or "its defaults"
            trace = out / COUNTEREXAMPLE
            seen = f"; the inputs that show it: {trace}" if kind is Kind.DIFFERS else ""
            return Verdict(kind, steps, time.monotonic() - started,
                           detail or f"instance {number} of {len(sets)} ({where}){seen}", number)
        answers.append((kind, steps))
    seconds = time.monotonic() - started
    if all(kind is Kind.PROVEN for kind, _ in answers):
        return Verdict(Kind.PROVEN, max(steps for _, steps in answers), seconds, "", len(sets))
    return Verdict(Kind.BOUNDED, depth, seconds, "", len(sets))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("file", help="the mutated file, inside the RTL folder")
    parser.add_argument("line", type=int)
    parser.add_argument("column", type=int)
    parser.add_argument("original")
    parser.add_argument("replacement")
    parser.add_argument("--depth", type=int, default=DEPTH)
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    args = parser.parse_args(argv)
    if args.depth < 1 or args.line < 1 or args.column < 0:
        parser.exit(2, "equivalence: depth and line must be >= 1, column >= 0\n")
    if missing := missing_tools():
        parser.exit(2, f"equivalence: missing {', '.join(missing)}\n")
    source = toolchain.RTL_DIR / args.file
    if not source.is_file():
        parser.exit(2, f"equivalence: no {args.file} in {toolchain.RTL_DIR}\n")
    text = source.read_text().splitlines()
    if args.line > len(text) or not text[args.line - 1][args.column:].startswith(args.original):
        parser.exit(2, f"equivalence: {args.file}:{args.line} has no {args.original!r} at "
                       f"column {args.column}\n")
    mutant = mutate.Mutant(args.file, args.line, args.column, args.original, args.replacement,
                           "given")
    instances = instance_parameters(args.out.resolve())
    verdict = check(mutant, args.out.resolve() / "mutant", instances, depth=args.depth)
    print(f"{mutant.diff()}: {verdict.text()}")
    return 0 if verdict.equivalent else 1


if __name__ == "__main__":
    raise SystemExit(main())
