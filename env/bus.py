"""A DUT's pins bound once from its profile (dut/profile.py), as cocotbext-axi's from_prefix
binds a bus: the profile bench and the UVM-lite environment read and drive only these handles,
so neither names a pin, a polarity or a parameter of one particular design."""

from __future__ import annotations

from sampler_uvm.dut.profile import DutProfile, StreamPort


def read(pin) -> int | None:
    """A pin's value as an unsigned integer, None when a bit is X or Z. cocotb's `pin.value`
    builds a LogicArray (with its Range) on every read, three quarters of a read's cost and
    the environment's largest one; the simulator's binary string, parsed as it arrives, gives
    the same integer whenever it holds only 0 and 1 (always, on Verilator), and anything else
    (X, Z, a weak L or H) takes cocotb's own path. cocotb is pinned (pyproject.toml), and the
    string accessor is the one its LogicArrayObject.get and LogicObject.get call."""
    text = pin._handle.get_signal_val_binstr()
    try:
        return int(text, 2)
    except ValueError:
        value = pin.value
        return int(value) if value.is_resolvable else None


def handle(dut, path: str):
    """A signal by its hierarchical path from the top ("u_norm.out_x")."""
    found = dut
    for part in path.split("."):
        found = getattr(found, part)
    return found


class StreamBus:
    """The handles of one stream port: tvalid, tready, and one per logical bus (tdata, tuser,
    tlast, or a kernel's data pins)."""

    def __init__(self, dut, port: StreamPort) -> None:
        signals = port.signals
        self.kind = port.kind  # an input of kind none has pins the design never reads
        self.valid = handle(dut, signals["tvalid"]) if "tvalid" in signals else None
        self.ready = handle(dut, signals["tready"]) if port.has_ready else None
        self.buses = {bus: handle(dut, signals.get(bus, bus)) for bus in port.port.widths}
        # an input's tlast, tstrb and tkeep at their idle values: no packets, every byte valid
        self.constants = [(handle(dut, signals[name]), value) for name, value in (
            ("tlast", 0), ("tstrb", -1), ("tkeep", -1)) if name in signals]
        self.signals = {name: handle(dut, pin) for name, pin in signals.items()}

    def bus(self, name: str):
        """The handle of a logical bus or signal (tdata, tuser, tlast, ...)."""
        return self.buses[name] if name in self.buses else self.signals[name]


class ProfileBus:
    """Every pin a profile names, bound once, and the design's declared localparams."""

    def __init__(self, dut, profile: DutProfile) -> None:
        self.clocks = [handle(dut, pin) for pin in profile.clock.pins]
        self.resets = [handle(dut, pin) for pin in profile.reset.pins]
        self.reset_active = 0 if profile.reset.active_low else 1
        self._reset_driven: bool | None = None  # nothing driven yet
        self.input = StreamBus(dut, profile.input)
        self.output = StreamBus(dut, profile.output)
        self.side = {side.name: [handle(dut, pin) for pin in side.pins]
                     for side in profile.side_inputs}
        self.probes = [(handle(dut, probe.valid), [handle(dut, s) for s in probe.signals])
                       for probe in profile.probes]
        self.localparams = {role: int(handle(dut, name).value)
                            for role, name in profile.localparams.items()}

    @property
    def clock(self):
        return self.clocks[0]

    def drive_reset(self, active: bool) -> None:
        """Assert or release every reset pin; written only when the state changes, since a
        write costs as much as a read and the scheduler calls this every cycle."""
        if active == self._reset_driven:
            return
        for reset in self.resets:
            reset.value = self.reset_active if active else 1 - self.reset_active
        self._reset_driven = active
