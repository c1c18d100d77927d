"""Carry the recorded synthesis and sweep rows over an RTL change that keeps the design, by proof.

A row of measurements/ is keyed by the RTL as synthesis reads it, so any edit to a module it
contains makes it stale, and placing it again takes minutes to hours. An edit that changes no
behaviour (a constant-false term removed, a word packed by named offsets instead of literals)
need not cost that: for each row measured at the revision given (its key reproduced from that
revision's RTL) and stale now, every module of its design whose text changed is checked against
its old self at every parameter set the row's design gives it (both families' forms), by Yosys'
equivalence flow: the module alone, its instances the same black boxes on both sides and cut out
at their ports (each changed instance is checked on its own, so the argument composes) but its
delay lines inlined, signals matched by name and registers bit by bit by structure
(`equiv_struct`, muxes paired forwards only), `equiv_simple` then `equiv_induct` over the
matched registers, `equiv_status -assert`. When every check holds, the row takes the new key
and says what carried it (`carried`: the key it was measured at and the proof); otherwise it
stays stale, and the command that places it is printed.
The sweep's cost rows and the scene advice that judged them are carried the same way, by the
same command (stats/carry.py):

    python -m sampler_uvm.stats.carry --from REVISION     # e.g. HEAD, or the commit measured at
"""

from __future__ import annotations

import contextlib
import json
import re
import subprocess
import sys
import tarfile
import tempfile
import time
from collections.abc import Callable, Iterator
from io import BytesIO
from pathlib import Path

from sampler_uvm.dut import roms
from sampler_uvm.dut.model import PAPER_CONFIG
from sampler_uvm.flow import synth, toolchain
from sampler_uvm.flow.equivalence import _chparams, _modules
from sampler_uvm.flow.formal import copy_rtl, missing_tools, run_yosys

TIMEOUT_S = 1800  # one module's check
ROM_FORMS = [(lut_bits, interp) for lut_bits in (8, 10, 12) for interp in (0, 1)]


@contextlib.contextmanager
def rtl_at(rtl_dir: Path) -> Iterator[None]:
    """Keys and design sources computed from rtl_dir while inside."""
    saved = toolchain.RTL_DIR
    toolchain.RTL_DIR = rtl_dir
    try:
        yield
    finally:
        toolchain.RTL_DIR = saved


def export_rtl(revision: str, out: Path) -> Path:
    """dut/rtl as it was at revision (git archive), in out/rtl."""
    repository = toolchain.MEASUREMENTS_DIR.parent
    archive = subprocess.run(["git", "archive", revision, "dut/rtl"], cwd=repository,
                             capture_output=True, check=False)
    if archive.returncode:
        raise ValueError(f"git archive {revision} dut/rtl failed: "
                         f"{archive.stderr.decode().strip()}")
    with tarfile.open(fileobj=BytesIO(archive.stdout)) as tar:
        tar.extractall(out, filter="data")
    return out / "dut" / "rtl"


def changed_modules(old: Path, new: Path, toplevel: str) -> list[str]:
    """The modules of toplevel's design whose text as synthesis reads it differs."""
    inside = toolchain.module_hierarchy(new)[toplevel]
    return sorted(m for m in inside if not (old / f"{m}.v").is_file()
                  or toolchain.synthesised_text(old / f"{m}.v", old)
                  != toolchain.synthesised_text(new / f"{m}.v", new))


def parameter_sets(block: synth.Block, modules: list[str], work: Path) -> dict[str, list[dict]]:
    """module -> the parameter sets block's design gives it, in each family's form."""
    folder = work / "elaborate" / block.name
    sources = " ".join(copy_rtl(toolchain.RTL_DIR, folder))
    # the modules' defaults are elaborated too, before their parameters are set
    for config in {block.config, PAPER_CONFIG}:
        roms.write_roms(folder, config.lut_bits, config.interp)
    found: dict[str, list[dict]] = {m: [] for m in modules}
    for family in ("xc7", "ecp5"):
        parameters = {k: str(v) for k, v in block.family_parameters(family).items()}
        completed = run_yosys(f"read_verilog -sv -I. {sources}\n"
                              f"hierarchy -top {block.toplevel}{_chparams(parameters)}\n"
                              "write_rtlil design.il\n", folder, 600)
        if completed.returncode:
            raise RuntimeError(f"elaborating {block.name} ({family}) failed")
        for name, values in _modules((folder / "design.il").read_text()):
            if name in found and values not in found[name]:
                found[name].append(values)
    return found


# Children read whole and flattened into the module on both sides, rather than cut out: moving a
# stage register into a delay line is an edit the house asks for, and only the line's registers,
# paired bit by bit with the ones they replace (equiv_struct), show it kept the design. A line
# long enough to be a RAM stays a child cut out at its ports (a memory has no SAT model).
INLINED = ("delay_line",)


# Registers and cells paired by structure, muxes only forward (from inputs already paired): a
# backward sweep pairs two muxes whose outputs are paired and assumes their inputs equal, which
# an edit moving a test from a mux's select into one bit of its data breaks (fixed_norm3's
# saturation at -2^31: six unprovable pairs for an equivalent design)
STRUCTURAL_PAIRING = "equiv_struct -icells -fwonly $mux -fwonly $pmux"


def parameter_defaults(source: Path) -> dict[str, str]:
    """The parameters a module's file declares (`parameter integer N = 0`, `parameter [31:0]
    N = ...`), with their default values as written."""
    return dict(re.findall(r"parameter\s+(?:integer\s+|\[[^\]]*\]\s*)?(\w+)\s*=\s*([^,)\s]+)",
                           source.read_text()))


def gold_parameters(parameters: dict[str, str], gold: Path, gate: Path) -> dict[str, str] | str:
    """The parameter set as the measured module takes it: a parameter it did not have yet is
    left out where the set gives it the new module's default (the design it adds is then not
    elaborated), or the reason it cannot be."""
    declared, defaults = parameter_defaults(gold), parameter_defaults(gate)
    for name, value in parameters.items():
        if name not in declared and _integer(value) != _integer(defaults.get(name, "")):
            return (f"{name} = {value}, which the measured RTL lacks, is not its default "
                    f"{defaults.get(name)}")
    return {name: value for name, value in parameters.items() if name in declared}


def _integer(value: str) -> int | str:
    """A parameter's value as Yosys or the source writes it (17, 32'b10001, 32'sd17)."""
    match = re.fullmatch(r"(?:\d+)?'s?([bdh])([0-9a-fA-F_]+)|(-?\d+)", value.strip())
    if not match:
        return value
    if match.group(3) is not None:
        return int(match.group(3))
    return int(match.group(2).replace("_", ""), {"b": 2, "d": 10, "h": 16}[match.group(1)])


def lec_script(module: str, children: list[str], parameters: dict[str, str],
               old_parameters: dict[str, str] | None = None) -> str:
    """Yosys' equivalence flow of gold/<module>.v against gate/<module>.v (gold at
    old_parameters where given, the set without the parameters it did not have), both with the
    same black boxes (the new children) for their instances, each cut out at its ports (`expose
    -evert`): what it returns is a free input of both sides, what it is given an output compared,
    so the induction, which models every cell, has no black box to model. The INLINED children
    are flattened in instead (their RAM forms cut out too), every flip-flop split into bits."""
    boxes = [child for child in children if child not in INLINED]
    inlined = [child for child in children if child in INLINED]
    libs = " ".join(f"gate/{child}.v" for child in boxes)
    cells = " ".join(f"t:{child}" for child in boxes)
    rams = [f"select -set rams */t:$memwr* %m {module} %d",
            "setattr -mod -set keep_hierarchy 1 @rams"] if inlined else []
    cut = ([f"expose -evert {cells} {'@rams %C' if inlined else ''}".rstrip()]
           if children else [])

    def side(name: str) -> list[str]:
        at = old_parameters if name == "gold" and old_parameters is not None else parameters
        return [f"read_verilog -sv -I{name} {name}/{module}.v",
                *(f"read_verilog -sv -Igate gate/{child}.v" for child in inlined),
                *([f"read_verilog -lib -sv -Igate {libs}"] if libs else []),
                f"hierarchy -top {module}{_chparams(at)}", "proc", *rams,
                *(["flatten"] if inlined else []), "memory -nomap", "opt_dff",
                "simplemap t:$dff t:$dffe t:$sdff t:$sdffe t:$sdffce", "opt_clean", *cut,
                f"rename {module} {name}", "select -clear"]

    return "\n".join([*side("gold"), "design -stash gold_design", *side("gate"),
                      "design -copy-from gold_design gold", "equiv_make gold gate equiv",
                      "hierarchy -top equiv", "async2sync", STRUCTURAL_PAIRING,
                      "equiv_simple -seq 2", "equiv_induct -seq 2", "equiv_status -assert", ""])


def prove(module: str, parameters: dict[str, str], old: Path, new: Path, work: Path
          ) -> tuple[bool, str]:
    """Whether module at parameters is equivalent in old and new, and what the check said."""
    folder = work / "lec" / f"{module}-{abs(hash(json.dumps(parameters, sort_keys=True)))}"
    copy_rtl(old, folder / "gold")
    copy_rtl(new, folder / "gate")
    for lut_bits, interp in ROM_FORMS:  # read at elaboration, black boxes too
        roms.write_roms(folder, lut_bits, interp)
    children = sorted(toolchain.module_hierarchy(new)[module] - {module})
    old_parameters = gold_parameters(parameters, old / f"{module}.v", new / f"{module}.v")
    if isinstance(old_parameters, str):
        return False, old_parameters
    started = time.monotonic()
    try:
        completed = run_yosys(lec_script(module, children, parameters, old_parameters), folder,
                              TIMEOUT_S)
    except subprocess.TimeoutExpired:
        return False, f"no answer within {TIMEOUT_S} s"
    log = (folder / "job.log").read_text() if (folder / "job.log").is_file() else ""
    summary = next((line.strip() for line in reversed(log.splitlines())
                    if "are proven and" in line), "")
    if completed.returncode:
        error = next((line.strip() for line in reversed(log.splitlines())
                      if line.startswith("ERROR")), "Yosys failed")
        return False, f"{error} ({summary or 'no summary'}; log {folder / 'job.log'})"
    return True, f"{summary} in {time.monotonic() - started:.0f} s"


class Judge:
    """The proofs of one carry run, each (module, parameters) checked once."""

    def __init__(self, old: Path, new: Path, work: Path):
        self.old, self.new, self.work = old, new, work
        self.answers: dict[str, tuple[bool, str]] = {}

    def design_kept(self, block: synth.Block) -> tuple[bool, str]:
        modules = changed_modules(self.old, self.new, block.toplevel)
        sets = parameter_sets(block, modules, self.work)
        checks = []
        for module in modules:
            for parameters in sets[module]:
                name = f"{module}({_chparams(parameters).replace(' -chparam ', ' ').strip()})"
                if name not in self.answers:
                    self.answers[name] = prove(module, parameters, self.old, self.new,
                                               self.work)
                    print(f"  {name}: {'equivalent' if self.answers[name][0] else 'NOT shown'}"
                          f" ({self.answers[name][1]})", flush=True)
                checks.append(name)
        failed = [c for c in checks if not self.answers[c][0]]
        if failed:
            return False, f"not shown equivalent: {', '.join(failed)}"
        return True, (f"{', '.join(modules)} equivalent to the measured RTL at every parameter "
                      f"set ({len(checks)} check{'s' * (len(checks) != 1)}: Yosys "
                      f"equiv_struct, equiv_simple + equiv_induct)")


def carry_row(row: dict, block: synth.Block, judge: Judge) -> str:
    """Carries one row if it can; says what happened."""
    new_key = block.cache_key()
    if row.get("key") == new_key:
        return "current"
    with rtl_at(judge.old):
        old_key = block.cache_key()
    if row.get("key") != old_key:
        return "stale, and not measured at the revision given"
    kept, why = judge.design_kept(block)
    if not kept:
        return f"stale: {why}"
    measured_key = row.get("carried", {}).get("measured_key", old_key)
    row["key"] = new_key
    row["carried"] = {"measured_key": measured_key, "proof": why}
    return "carried"


def carry_table(revision: str, work: Path, carry: Callable[[Judge], None]) -> int:
    """Exports revision's RTL, hands a Judge of it against this RTL to carry, which carries
    the rows of its table; exit 2 with one line when the tools or the revision are missing."""
    missing = missing_tools()
    if missing:
        print(f"carry: {missing}", file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory() as scratch:
        try:
            old = export_rtl(revision, Path(scratch))
        except ValueError as error:
            print(f"carry: {error}", file=sys.stderr)
            return 2
        carry(Judge(old, toolchain.RTL_DIR, work))
    return 0


def carry_synthesis(judge: Judge) -> None:
    table = synth.load_table()
    blocks = {b.name: b for b in synth._blocks()}
    for name, row in table.items():
        if name in blocks:
            print(f"{name}: {carry_row(row, blocks[name], judge)}", flush=True)
    synth.TABLE_FILE.write_text(json.dumps(table, indent=1, sort_keys=True) + "\n")
    stale = [n for n, r in synth.current_rows().items() if r is None]
    if stale:
        print(f"still stale: {', '.join(stale)}; place them: nox -s synth -- --only "
              f"{' '.join(stale)}")
