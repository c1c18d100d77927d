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
"""

from __future__ import annotations

import json
from collections import Counter, defaultdict
from dataclasses import dataclass, field
from pathlib import Path

WIDE_READ = 36  # DATA_WIDTH_B of the pseudo-dual-port form: port B reads DOA and DOB
VERSION = 1  # in the keys of the rows placed with the pass: bump when what it takes changes


@dataclass
class Absorption:
    """What the pass did: RAM ports that now hold their output register, flip-flops removed
    with them, and for each port left alone the reason."""
    ports: int = 0
    flip_flops: int = 0
    refused: Counter = field(default_factory=Counter)

    def summary(self) -> dict:
        return {"ports": self.ports, "flip_flops": self.flip_flops,
                "refused": dict(sorted(self.refused.items()))}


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
        parameters, connections = flop["parameters"], flop["connections"]
        if connections["CLK"] != clock or parameters.get("CLKMUX", "CLK") != "CLK":
            return "its register has another clock"
        if (_constant(connections.get("LSR", ["0"])) != "0"
                or parameters.get("GSR", "ENABLED") != "DISABLED"
                or parameters.get("REGSET", "RESET") != "RESET"):
            return "its register has a set or reset"  # (or powers up set: OUTREG powers up 0)
        if _constant(connections.get("M", ["x"])) not in ("x", "0"):
            return "its register uses M"
        if not all(_register_next(cells, loads, load, pin)
                   for load, pin in loads.get(connections["Q"][0], [])):
            return "its register feeds more than one LUT before a register"
        enable_mux = str(parameters.get("CEMUX", "1")).strip()
        if enable_mux == "CE":
            enables.add(tuple(connections["CE"]))
        elif enable_mux == "1":
            enables.add(("1",))
        else:
            return "its register's enable is inverted or tied low"
        registers[pin] = fed[0][0]
    if not registers:
        return None
    if len(enables) != 1:
        return "its registers have different enables"
    return registers, list(enables.pop())


def absorb(netlist: dict) -> Absorption:
    """Every qualifying DP16KD port of the netlist's top module takes its output register (the
    netlist is changed in place)."""
    top = next(name for name, module in netlist["modules"].items()
               if module.get("attributes", {}).get("top"))
    module = netlist["modules"][top]
    cells = module["cells"]
    loads = _loads(module)
    done = Absorption()
    for ram in [cell for cell in cells.values() if cell["type"] == "DP16KD"]:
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
            found = _port_registers(module, loads, ram, data_pins, connections[f"CLK{reader}"])
            if found is None:
                continue
            if isinstance(found, str):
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
    return done


def absorb_file(source: Path, target: Path) -> Absorption:
    """absorb on a netlist file, written to target."""
    netlist = json.loads(source.read_text())
    done = absorb(netlist)
    target.write_text(json.dumps(netlist))
    return done
