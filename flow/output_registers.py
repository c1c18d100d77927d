"""The DP16KD's own output register in place of the fabric register its read data feeds, on an
ECP5 netlist between Yosys and nextpnr.

A DP16KD read without its output register (REGMODE NOREG, all Yosys' ECP5 memory mapping
knows: techlibs/lattice/brams_16kd.txt has no output-register option) spends 5.83 ns of its
clock-to-out before the route begins, which bounds every design reading a block RAM into a
register at 144 MHz (speed 6). The RTL already reads each RAM through a register of its own (the
landing register of delay_line, axis_pipeline_shell's FIFO and sincos_lut's output, rule 4 of
docs/design.md), which is what the primitive's output register is: with REGMODE OUTREG the
DP16KD holds that register itself, its enable the port's OCE, and the data leaves it after the
register's much shorter clock-to-out. Vendor mappers take it; Yosys does not, so this pass does,
on the JSON netlist, and the design keeps its latency and its behaviour cycle for cycle.

A port's register is taken only where that is the same circuit and what it feeds is as near
a register as rule 4 wants the RAM's own to be: registers, or one LUT before registers (a delay
line's landing register feeds its relay register, the output FIFO's feeds the slot select);
sincos_lut's output register, whose value goes into the next stage's carry chains and LUT
trees, stays in the fabric, where placement puts it between the RAM's column and that logic.
And every data output the port drives feeds one flip-flop's data input and nothing else, each
of those flip-flops is clocked by the port's clock without inversion, has no set or reset (its
LSR tied low: the output register's reset would clear it), no GSR and powers up clear, as the
output register does, and all share one clock enable (or none), which becomes the port's OCE.
A port that fails any of these keeps NOREG and its fabric register, and the pass says which
condition stopped it. In the 36-bit mode (the pseudo-dual-port form, DATA_WIDTH_B 36) port B
reads all 36 bits, DOA0-17 and DOB0-17, so both ports' registers go together, with the same
OCE.

With `selects`, a read that reaches its register through one LUT is taken too: a RAM deeper
than one DP16KD (sincos_lut's 4096-entry table in the high-precision configuration, 2048 x 9 per
primitive) is two primitives whose data outputs meet in a LUT, selected by a flip-flop holding
the read address's top bit, before the fabric register (5.83 ns of clock-to-out and a LUT
before the route, the high-precision top's binder on every routed seed). The register moves
behind the RAMs instead: each primitive takes its output register, the select its delayed
copy (a new flip-flop with the register's enable), and the LUT, now fed by registers only,
drives what the register drove. That is the same circuit when the register is the LUT's only
load, its inputs are data outputs of RAM ports all of whose loads are such LUTs (with one
enable among them) or flip-flops' outputs, and the LUT gives 0 on all-zero inputs (its
register's power-up value, as the output registers and the copies power up clear).
"""

from __future__ import annotations

import json
from collections import Counter, defaultdict
from dataclasses import dataclass, field
from pathlib import Path

WIDE_READ = 36  # DATA_WIDTH_B of the pseudo-dual-port form: port B reads DOA and DOB
VERSION = 1  # in the keys of the rows placed with the pass: bump when what it takes changes
SELECT_VERSION = 1  # in the keys of the rows placed with `selects` as well
LUT_PINS = "ABCD"


@dataclass(frozen=True)
class Reach:
    """What the pass takes beyond a read into a register of its own feeding registers (or one
    LUT before them): with `selects`, a read through the LUTs joining a deep table's
    primitives."""
    selects: bool = False

    def key(self) -> dict[str, int]:
        """The versions a placed row's key holds: each option only where set, so the rows
        placed before it keep their keys."""
        return {"output_registers": VERSION,
                **({"output_register_selects": SELECT_VERSION} if self.selects else {})}


@dataclass
class Absorption:
    """What the pass did: RAM ports that now hold their output register, flip-flops removed
    with them, and for each port left alone the reason."""
    ports: int = 0
    flip_flops: int = 0
    refused: Counter = field(default_factory=Counter)
    through_selects: int = 0  # of the ports: those whose register was behind a LUT

    def summary(self) -> dict:
        return {"ports": self.ports, "flip_flops": self.flip_flops,
                "refused": dict(sorted(self.refused.items())),
                **({"through_selects": self.through_selects} if self.through_selects else {})}


def _constant(bits: list) -> str | None:
    return bits[0] if len(bits) == 1 and isinstance(bits[0], str) else None


def _loads(module: dict) -> dict[int, list[tuple[str, str]]]:
    """Net bit -> its loads (cell, pin); an output port of the module counts as a load."""
    loads: dict[int, list[tuple[str, str]]] = defaultdict(list)
    for name, cell in module["cells"].items():
        for pin, bits in cell["connections"].items():
            if cell["port_directions"].get(pin) == "input":
                for bit in bits:
                    if isinstance(bit, int):
                        loads[bit].append((name, pin))
    for name, port in module["ports"].items():
        if port["direction"] != "input":
            for bit in port["bits"]:
                if isinstance(bit, int):
                    loads[bit].append(("", name))
    return loads


def _register_next(cells: dict, loads: dict, load: str, pin: str) -> bool:
    """Whether a load of the taken register is a register's data input, or a LUT whose output
    feeds registers' data inputs only (the FIFO's slot select): at most one LUT, as a fabric
    register beside the RAM would have before its readers."""
    if load not in cells:  # an output port of the module
        return False
    cell = cells[load]
    if cell["type"] == "TRELLIS_FF":
        return pin == "DI"
    return cell["type"] == "LUT4" and all(
        next_load in cells and cells[next_load]["type"] == "TRELLIS_FF" and next_pin == "DI"
        for next_load, next_pin in loads.get(cell["connections"]["Z"][0], []))


def _register_enable(flop: dict, clock: list) -> tuple | str:
    """The enable of a flip-flop an output register can stand for (("1",) for none), or why it
    cannot: clocked by the port's clock, no set or reset, powering up clear, M unused."""
    parameters, connections = flop["parameters"], flop["connections"]
    if connections["CLK"] != clock or parameters.get("CLKMUX", "CLK") != "CLK":
        return "its register has another clock"
    if (_constant(connections.get("LSR", ["0"])) != "0"
            or parameters.get("GSR", "ENABLED") != "DISABLED"
            or parameters.get("REGSET", "RESET") != "RESET"):
        return "its register has a set or reset"  # (or powers up set: OUTREG powers up 0)
    if _constant(connections.get("M", ["x"])) not in ("x", "0"):
        return "its register uses M"
    enable_mux = str(parameters.get("CEMUX", "1")).strip()
    if enable_mux == "CE":
        return tuple(connections["CE"])
    if enable_mux == "1":
        return ("1",)
    return "its register's enable is inverted or tied low"


def _port_registers(module: dict, loads: dict, ram: dict, data_pins: list[str],
                    clock: list) -> tuple[dict[str, str], list] | str | None:
    """The flip-flop each used data pin feeds and their shared enable, why there is none, or
    None for a port that reads nothing (a write port)."""
    cells = module["cells"]
    registers: dict[str, str] = {}
    enables = set()
    for pin in data_pins:
        bit = ram["connections"][pin][0]
        fed = loads.get(bit, []) if isinstance(bit, int) else []
        if not fed:
            continue  # an unused output bit
        if len(fed) != 1 or fed[0][1] != "DI" or cells[fed[0][0]]["type"] != "TRELLIS_FF":
            return "a data output feeds logic or more than one register"
        flop = cells[fed[0][0]]
        enable = _register_enable(flop, clock)
        if isinstance(enable, str):
            return enable
        if not all(_register_next(cells, loads, load, pin)
                   for load, pin in loads.get(flop["connections"]["Q"][0], [])):
            return "its register feeds more than one LUT before a register"
        enables.add(enable)
        registers[pin] = fed[0][0]
    if not registers:
        return None
    if len(enables) != 1:
        return "its registers have different enables"
    return registers, list(enables.pop())


def _drivers(module: dict) -> dict[int, tuple[str, str]]:
    """Net bit -> the (cell, pin) driving it."""
    return {bit: (name, pin) for name, cell in module["cells"].items()
            for pin, bits in cell["connections"].items()
            if cell["port_directions"].get(pin) == "output"
            for bit in bits if isinstance(bit, int)}


@dataclass
class _Port:
    """A RAM port whose data reaches its registers through LUTs: the RAM, its port letters, the
    reading port's clock and the LUTs its data outputs feed."""
    ram: str
    ports: str
    clock: list
    luts: set[str]


def _lut_at_zero(lut: dict) -> str:
    """The LUT4's output with its constant inputs as tied and every other input 0."""
    index = sum(1 << i for i, pin in enumerate(LUT_PINS)
                if _constant(lut["connections"][pin]) == "1")
    init = str(lut["parameters"]["INIT"]).rjust(16, "0")
    return init[15 - index]


def _select_check(cells: dict, loads: dict, drivers: dict, name: str, clock: list,
                  ports: set[tuple[str, str]]) -> tuple[str, tuple] | str:
    """(the register, its enable) of a LUT between RAM outputs and one register, or why the
    register cannot move behind it: its inputs must be the data outputs of the ports still
    taken or flip-flops' outputs."""
    lut = cells[name]
    fed = loads.get(lut["connections"]["Z"][0], [])
    if len(fed) != 1 or fed[0][1] != "DI" or cells.get(fed[0][0], {}).get("type") != "TRELLIS_FF":
        return "a data output feeds logic or more than one register"
    register = fed[0][0]
    enable = _register_enable(cells[register], clock)
    if isinstance(enable, str):
        return enable
    if _lut_at_zero(lut) != "0":
        return "its select LUT is not 0 on zero inputs"
    for pin in LUT_PINS:
        bit = lut["connections"][pin][0]
        if not isinstance(bit, int):
            continue
        source, source_pin = drivers.get(bit, ("", ""))
        kind = cells.get(source, {}).get("type")
        if kind == "DP16KD":
            if (source, source_pin[2]) not in ports:
                return "its select LUT reads a RAM port that keeps NOREG"
        elif kind != "TRELLIS_FF" or source_pin != "Q":
            return "its select LUT has an input other than RAMs and flip-flops"
    return register, enable


def _absorb_selects(module: dict, loads: dict, candidates: list[_Port], done: Absorption) -> None:
    """Each candidate port whose data reaches its registers through one LUT each (the module
    docstring's conditions) takes its output register, the LUTs' flip-flop inputs their
    delayed copies, and the LUTs drive what the registers drove; the others are refused."""
    cells = module["cells"]
    drivers = _drivers(module)
    taken = {(c.ram, c.ports): c for c in candidates}

    def port_pins() -> set[tuple[str, str]]:  # (RAM, port letter) of every port still taken
        return {(c.ram, letter) for c in taken.values() for letter in c.ports}

    verdicts: dict[tuple[str, str], list[tuple[str, tuple]]] = {}
    refusing = True
    while refusing:  # a port refused unseats the LUTs reading it, and so their other ports
        pins, refusing, verdicts = port_pins(), False, {}
        for key, port in list(taken.items()):
            found = [_select_check(cells, loads, drivers, lut, port.clock, pins)
                     for lut in sorted(port.luts)]
            why = next((f for f in found if isinstance(f, str)), None)
            checked = [f for f in found if not isinstance(f, str)]
            if why is None and len({enable for _, enable in checked}) != 1:
                why = "its registers have different enables"
            if why is None:
                verdicts[key] = checked
            else:
                done.refused[why] += 1
                del taken[key]
                refusing = True
    registers: dict[str, tuple] = {}  # LUT -> (its register, enable)
    for port in taken.values():
        ram = cells[port.ram]
        enable = verdicts[(port.ram, port.ports)][0][1]
        for letter in port.ports:
            ram["parameters"][f"REGMODE_{letter}"] = "OUTREG"
            ram["connections"][f"OCE{letter}"] = list(enable)
        registers.update(zip(sorted(port.luts), verdicts[(port.ram, port.ports)], strict=True))
    next_bit = 1 + max((bit for cell in cells.values() for bits in cell["connections"].values()
                        for bit in bits if isinstance(bit, int)), default=1)
    flip_flop_outputs = {bit for bit, (name, _) in drivers.items()
                         if cells[name]["type"] == "TRELLIS_FF"}
    copies: dict[tuple[int, tuple], int] = {}  # (a flip-flop's output, enable) -> its copy's
    for lut_name, (register_name, enable) in sorted(registers.items()):
        lut, register = cells[lut_name], cells.pop(register_name)
        for pin in LUT_PINS:
            bit = lut["connections"][pin][0]
            if bit not in flip_flop_outputs:
                continue
            if (bit, enable) not in copies:
                copies[(bit, enable)] = next_bit
                cells[f"{register_name}$outreg_select{next_bit}"] = {
                    **register, "attributes": {},
                    "connections": {**register["connections"], "DI": [bit], "Q": [next_bit]}}
                next_bit += 1
            lut["connections"][pin] = [copies[(bit, enable)]]
        lut["connections"]["Z"] = register["connections"]["Q"]
    done.ports += len(taken)
    done.through_selects += len(taken)
    done.flip_flops += len(registers) - len(copies)


def absorb(netlist: dict, reach: Reach = Reach()) -> Absorption:
    """Every qualifying DP16KD port of the netlist's top module takes its output register (the
    netlist is changed in place), as far as reach says."""
    top = next(name for name, module in netlist["modules"].items()
               if module.get("attributes", {}).get("top"))
    module = netlist["modules"][top]
    cells = module["cells"]
    loads = _loads(module)
    done = Absorption()
    behind_luts: list[_Port] = []
    for ram_name, ram in [(n, c) for n, c in cells.items() if c["type"] == "DP16KD"]:
        connections, parameters = ram["connections"], ram["parameters"]
        wide = int(str(parameters.get("DATA_WIDTH_B", "18")), 2) == WIDE_READ
        if wide:  # one read port, B, over both halves
            groups = [("AB", [f"DO{p}{i}" for p in "AB" for i in range(18)], "B")]
        else:  # (the ports whose register is taken, their data pins, the reading port)
            groups = [(p, [f"DO{p}{i}" for i in range(18)], p) for p in "AB"]
        for ports, data_pins, reader in groups:
            if any(parameters.get(f"REGMODE_{p}", "NOREG") != "NOREG" for p in ports):
                continue
            if parameters.get(f"CLK{reader}MUX", f"CLK{reader}") != f"CLK{reader}":
                done.refused["the port's clock is inverted"] += 1
                continue
            clock = connections[f"CLK{reader}"]
            found = _port_registers(module, loads, ram, data_pins, clock)
            if found is None:
                continue
            if isinstance(found, str):
                fed = [load for pin in data_pins for b in connections[pin]
                       if isinstance(b, int) for load in loads.get(b, [])]
                if reach.selects and all(cells.get(load, {}).get("type") == "LUT4"
                                         and pin in LUT_PINS for load, pin in fed):
                    behind_luts.append(_Port(ram_name, ports, clock, {load for load, _ in fed}))
                else:
                    done.refused[found] += 1
                continue
            registers, enable = found
            for pin, flop in registers.items():
                connections[pin] = cells.pop(flop)["connections"]["Q"]
            for port in ports:
                parameters[f"REGMODE_{port}"] = "OUTREG"
                connections[f"OCE{port}"] = enable
            done.ports += 1
            done.flip_flops += len(registers)
    _absorb_selects(module, loads, behind_luts, done)
    return done


def absorb_file(source: Path, target: Path, reach: Reach = Reach()) -> Absorption:
    """absorb on a netlist file, written to target."""
    netlist = json.loads(source.read_text())
    done = absorb(netlist, reach)
    target.write_text(json.dumps(netlist))
    return done
