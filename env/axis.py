"""AXI-Stream agents for cocotb 2.1 (cocotbext-axi and forastero do not support it).

All per-cycle work runs in one loop, CycleScheduler, which awaits two triggers a cycle: at the
falling edge every driver writes its signals for the next rising edge, then in the ReadOnly
phase of the same time step every sampler reads what that rising edge will see (so a
combinational tready is already settled). Drivers, monitors and checkers are pyuvm components
that register with the scheduler in connect_phase and do one job each.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import cocotb
from cocotb.clock import Clock
from cocotb.triggers import FallingEdge, ReadOnly
from pyuvm import ConfigDB, uvm_analysis_port, uvm_component, uvm_driver, uvm_monitor

from sampler_uvm.env.config import EnvConfig, Profile

CLOCK_PERIOD_NS = 10
RESET_CYCLES = 3


@dataclass
class AxisBeat:
    """One accepted AXI-Stream transfer and the cycle of its handshake."""

    data: int
    user: int
    last: int
    cycle: int


def _value(handle) -> int | None:
    value = handle.value
    return int(value) if value.is_resolvable else None


class CycleScheduler(uvm_component):
    """Owns the clock, the reset and the one per-cycle loop. After the drivers it reads the two
    ports' tvalid and tready once (handshake[prefix] = (valid, ready), None for X or Z) for all
    the samplers: reading a signal builds a value object, the environment's largest cost."""

    def build_phase(self):
        self.dut = cocotb.top
        self.config: EnvConfig = ConfigDB().get(self, "", "env_config")
        self.handshake_handles = {prefix: (getattr(self.dut, f"{prefix}_tvalid"),
                                           getattr(self.dut, f"{prefix}_tready"))
                                  for prefix in ("s_axis", "m_axis")}
        self.handshake: dict[str, tuple[int | None, int | None]] = {}
        self.drivers = []
        self.samplers = []
        self.reset_listeners = []
        self.cycle = 0
        self.in_reset = True
        self._reset_left = RESET_CYCLES

    def add_driver(self, driver) -> None:
        self.drivers.append(driver)

    def add_sampler(self, sampler) -> None:
        self.samplers.append(sampler)

    def request_reset(self, cycles: int = RESET_CYCLES) -> None:
        """Assert rst for the given number of cycles, starting at the next falling edge."""
        self._reset_left = cycles

    async def run_phase(self):
        cocotb.start_soon(Clock(self.dut.clk, CLOCK_PERIOD_NS, unit="ns").start())
        dut = self.dut
        while True:
            await FallingEdge(dut.clk)
            entering = self._reset_left > 0
            if entering and not self.in_reset:
                for listener in self.reset_listeners:
                    listener.on_reset(self.cycle)
            self.in_reset = entering
            dut.rst.value = int(entering)
            self._reset_left -= int(entering)
            for driver in self.drivers:
                driver.drive(self.cycle)
            await ReadOnly()
            self.handshake = {prefix: (_value(valid), _value(ready))
                              for prefix, (valid, ready) in self.handshake_handles.items()}
            for sampler in self.samplers:
                sampler.sample(self.cycle)
            self.cycle += 1


class _PauseGenerator:
    """Yes/no per cycle from a Profile: random gaps, periodic on/off, or rare long pauses."""

    def __init__(self, profile: Profile, rng, active_kinds: dict[str, str]):
        self.profile = profile
        self.rng = rng
        self.mode = active_kinds.get(profile.kind, profile.kind)
        self._pause_left = 0

    def pause(self, cycle: int) -> bool:
        profile = self.profile
        if self.mode == "random":
            return self.rng.random() < profile.probability
        if self.mode == "periodic":
            return cycle % profile.period >= profile.duty
        if self.mode == "long":
            if self._pause_left:
                self._pause_left -= 1
                return True
            if self.rng.random() < 1.0 / (4 * profile.idle):
                self._pause_left = profile.idle
            return False
        return False


class AxisSourceDriver(uvm_driver):
    """Drives s_axis_* from the sequencer's items, inserting valid gaps from the source profile
    and holding each beat (tvalid high, data still) until its handshake."""

    def build_phase(self):
        self.config: EnvConfig = ConfigDB().get(self, "", "env_config")
        self.rng = ConfigDB().get(self, "", "rng")
        self.dut = cocotb.top
        self.pending: deque = deque()
        self.offering = None
        self.gaps = _PauseGenerator(self.config.source, self.rng,
                                    {"bursts": "periodic", "long_idles": "long"})
        self.coverage = None  # set by the environment
        self.held_since = -2  # last cycle a beat waited on s_axis_tready
        self.valid_written = None

    async def run_phase(self):
        while True:
            item = await self.seq_item_port.get_next_item()
            self.pending.append(item)
            self.seq_item_port.item_done()

    @property
    def idle(self) -> bool:
        return self.offering is None and not self.pending

    def drive(self, cycle: int) -> None:
        dut = self.dut
        scheduler_reset = self.scheduler.in_reset
        if scheduler_reset:
            self.offering = None  # a beat offered into reset is withdrawn, not lost silently
        elif self.offering is None and self.pending and not self.gaps.pause(cycle):
            self.offering = self.pending.popleft()
            data, user, last = self.offering.beat(self.config.level)
            dut.s_axis_tdata.value = data
            dut.s_axis_tuser.value = user
            dut.s_axis_tlast.value = last
        valid = int(self.offering is not None)
        if valid != self.valid_written:  # writes cost as much as reads: only changes
            dut.s_axis_tvalid.value = valid
            self.valid_written = valid

    def sample(self, cycle: int) -> None:
        if self.offering is None:
            return
        handshake = self.scheduler.handshake
        if handshake["s_axis"][1] != 1:
            # the DUT's input skid buffer is full: count each such wait once
            if self.held_since != cycle - 1:
                self.coverage.handshake_event("input_held_skid_full")
            self.held_since = cycle
            return
        if handshake["m_axis"] == (1, 0):
            self.coverage.handshake_event("beat_into_skid")  # taken while the pipeline holds
        self.offering = None


class AxisSinkDriver(uvm_component):
    """Drives m_axis_tready from the sink profile; stall_when_full stalls exactly while the
    pipeline holds LATENCY beats (its occupancy comes from the two monitors)."""

    def build_phase(self):
        self.config: EnvConfig = ConfigDB().get(self, "", "env_config")
        self.rng = ConfigDB().get(self, "", "rng")
        self.dut = cocotb.top
        self.latency = int(self.dut.LATENCY.value)
        self.use_profile(self.config.sink)
        self.in_flight = 0  # kept by the environment from the two monitors
        self.ready_written = None
        self.coverage = None  # set by the environment
        self.full_stall_left = 0
        self.last_stall_cycle = -1

    def use_profile(self, profile: Profile) -> None:
        """Switch the backpressure profile (BackpressureTest walks through all of them)."""
        self.profile = profile
        self.stalls = _PauseGenerator(profile, self.rng, {"long_stalls": "long",
                                                          "always": "none"})

    def drive(self, cycle: int) -> None:
        if self.profile.kind == "stall_when_full":
            # stall for a while each time the pipeline holds LATENCY beats, then stay ready for
            # a period before the next such stall
            profile = self.profile
            if self.full_stall_left == 0 and self.in_flight >= self.latency and \
                    cycle - self.last_stall_cycle > profile.period:
                self.full_stall_left = profile.idle // 10 + 1
            stall = self.full_stall_left > 0
            self.full_stall_left -= int(stall)
        else:
            stall = self.stalls.pause(cycle)
        if stall:
            if self.last_stall_cycle != cycle - 1 and self.in_flight >= self.latency:
                self.coverage.handshake_event("stall_pipeline_full")
            self.last_stall_cycle = cycle
        ready = int(not stall)
        if ready != self.ready_written:  # writes cost as much as reads: only changes
            self.dut.m_axis_tready.value = ready
            self.ready_written = ready


class AxisMonitor(uvm_monitor):
    """Publishes every accepted beat (tvalid and tready high) of one port, with its cycle.
    Nothing transfers while rst is high (a registered tvalid may still read 1 in the first
    cycle of reset)."""

    def __init__(self, name, parent, prefix: str):
        super().__init__(name, parent)
        self.prefix = prefix

    def build_phase(self):
        self.ap = uvm_analysis_port("ap", self)
        dut = cocotb.top
        self.data = getattr(dut, f"{self.prefix}_tdata")
        self.user = getattr(dut, f"{self.prefix}_tuser")
        self.last = getattr(dut, f"{self.prefix}_tlast")
        self.count = 0

    def sample(self, cycle: int) -> None:
        if self.scheduler.in_reset:
            return
        if self.scheduler.handshake[self.prefix] == (1, 1):
            self.count += 1
            self.ap.write(AxisBeat(int(self.data.value), int(self.user.value),
                                   int(self.last.value), cycle))


class AxisProtocolChecker(uvm_component):
    """Checks the DUT's master port: once high, tvalid stays high until the handshake; tdata,
    tuser and tlast hold still while tvalid is high and tready low; tvalid and tready are never
    X or Z after reset; no response comes without a request."""

    def build_phase(self):
        self.config: EnvConfig = ConfigDB().get(self, "", "env_config")
        dut = cocotb.top
        self.handles = [dut.m_axis_tvalid, dut.m_axis_tready, dut.m_axis_tdata,
                        dut.m_axis_tuser, dut.m_axis_tlast]
        self.held = None  # (data, user, last, cycle) of a beat waiting for tready
        self.requests = None  # the request and response monitors, set by the environment
        self.responses = None
        self.dropped_by_reset = 0

    def on_reset(self, cycle: int) -> None:
        self.dropped_by_reset = self.requests.count - self.responses.count

    def fail(self, cycle: int, what: str) -> None:
        raise AssertionError(f"AXI-Stream protocol violation on m_axis at cycle {cycle}: {what}"
                             f"; reproduce: {self.config.repro}")

    def sample(self, cycle: int) -> None:
        if self.scheduler.in_reset:
            self.held = None
            return
        valid, ready = self.scheduler.handshake["m_axis"]
        if valid is None or ready is None:
            valid_handle, ready_handle = self.handles[:2]
            self.fail(cycle, f"tvalid={valid_handle.value} tready={ready_handle.value} "
                             "after reset (expected 0 or 1)")
        # the payload is read only while a beat waits: reading 128-bit signals every cycle
        # would cost more than the rest of the environment
        if self.held is not None:
            if not valid:
                self.fail(cycle, f"tvalid dropped before its handshake (beat offered at cycle "
                                 f"{self.held[3]} was never accepted)")
            payload = tuple(int(h.value) for h in self.handles[2:])
            if payload != self.held[:3]:
                self.fail(cycle, "payload changed while waiting for tready: expected "
                                 f"tdata={self.held[0]:#x} tuser={self.held[1]:#x} "
                                 f"tlast={self.held[2]}, got tdata={payload[0]:#x} "
                                 f"tuser={payload[1]:#x} tlast={payload[2]}")
        if valid and not ready:
            if self.held is None:
                self.held = (*(int(h.value) for h in self.handles[2:]), cycle)
        else:
            self.held = None
        answered = self.responses.count + self.dropped_by_reset
        if valid and ready and answered >= self.requests.count:
            self.fail(cycle, f"response {self.responses.count + 1} without a request "
                             f"({self.requests.count} requests accepted, "
                             f"{self.dropped_by_reset} dropped by reset)")
