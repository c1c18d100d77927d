"""AXI-Stream agents for cocotb 2.1 (cocotbext-axi and forastero do not support it).

All per-cycle work runs in one loop, CycleScheduler, which awaits two triggers a cycle: at the
falling edge it publishes the cycle on drive_ap and every driver writes its signals for the next
rising edge; then in the ReadOnly phase of the same time step it publishes the cycle on
sample_ap, where HandshakeMonitor reads both ports' tvalid and tready once (through
env.bus.read: pin access is the environment's largest cost) and publishes a HandshakeSample to
every observer: the beat monitors, the protocol checker, coverage, the latency checker and the
sink's occupancy. Components are connected only through these analysis ports, in
connect_phase.
"""

from __future__ import annotations

from collections import deque
from typing import NamedTuple, cast

import cocotb
from cocotb.clock import Clock
from cocotb.triggers import FallingEdge, ReadOnly
from pyuvm import (
    ConfigDB,
    uvm_analysis_port,
    uvm_component,
    uvm_driver,
    uvm_monitor,
    uvm_subscriber,
)

from sampler_uvm.dut.layout import Lanes
from sampler_uvm.env.bus import ProfileBus, StreamBus, read
from sampler_uvm.vocabulary.messages import Beat, HandshakeSample, ResetEvent
from sampler_uvm.vocabulary.run_config import EnvConfig
from sampler_uvm.vocabulary.traffic import Traffic

CLOCK_PERIOD_NS = 10
RESET_CYCLES = 3
AnalysisImp = uvm_subscriber.uvm_AnalysisImp  # an analysis export that calls one method


class Tick(NamedTuple):
    """One clock cycle as the scheduler announces it."""

    cycle: int
    in_reset: bool


def dut_bus(component) -> ProfileBus:
    """The DUT's pins, bound once by the environment (SamplerEnv) and shared through ConfigDB."""
    return ConfigDB().get(component, "", "bus")


class CycleScheduler(uvm_component):
    """Owns the clock, the reset and the one per-cycle loop (see the module docstring)."""

    def build_phase(self):
        self.bus = dut_bus(self)
        self.drive_ap = uvm_analysis_port("drive_ap", self)
        self.sample_ap = uvm_analysis_port("sample_ap", self)
        self.in_reset = True
        self._reset_left = RESET_CYCLES

    def request_reset(self, cycles: int = RESET_CYCLES) -> None:
        """Assert rst for the given number of cycles, starting at the next falling edge."""
        self._reset_left = cycles

    async def run_phase(self):
        bus = self.bus
        for clock in bus.clocks:
            cocotb.start_soon(Clock(clock, CLOCK_PERIOD_NS, unit="ns").start())
        cycle = 0
        while True:
            await FallingEdge(bus.clock)
            self.in_reset = self._reset_left > 0
            bus.drive_reset(self.in_reset)
            self._reset_left -= int(self.in_reset)
            tick = Tick(cycle, self.in_reset)
            self.drive_ap.write(tick)
            await ReadOnly()
            self.sample_ap.write(tick)
            cycle += 1


class HandshakeMonitor(uvm_monitor):
    """Publishes each cycle's HandshakeSample on ap: both ports' tvalid and tready as the rising
    edge sees them, and the beats in flight inside the DUT (accepted requests not yet answered).
    A reset drops them all: when one ends, a ResetEvent goes out on reset_ap before the sample of
    that cycle. Nothing transfers while rst is high (a registered tvalid may still read 1 in the
    first cycle of reset)."""

    def build_phase(self):
        bus = dut_bus(self)
        self.ap = uvm_analysis_port("ap", self)
        self.reset_ap = uvm_analysis_port("reset_ap", self)
        self.tick_export = AnalysisImp("tick_export", self, self.write_tick)
        self.handles = (bus.input.valid, bus.input.ready, bus.output.valid, bus.output.ready)
        self.in_flight = 0
        self.was_in_reset = True  # the run starts in reset, which is no event
        self.reset = None  # (start cycle, beats dropped, sink stalled so far) of this reset
        self.previous_reset_end = None

    def write_tick(self, tick: Tick) -> None:
        in_reset = tick.in_reset
        s_valid, s_ready, m_valid, m_ready = map(read, self.handles)
        if in_reset and not self.was_in_reset:
            self.reset = (tick.cycle, self.in_flight, True)
        if in_reset:
            self.in_flight = 0
            if self.reset is not None:
                start, dropped, stalled = self.reset
                self.reset = (start, dropped, stalled and m_ready == 0)
        elif self.was_in_reset and self.reset is not None:
            start, dropped, stalled = self.reset
            since = None if self.previous_reset_end is None else start - self.previous_reset_end
            self.reset_ap.write(ResetEvent(start, tick.cycle - start, dropped, stalled, since))
            self.previous_reset_end = tick.cycle
            self.reset = None
        self.was_in_reset = in_reset
        request = not in_reset and s_valid == 1 and s_ready == 1
        response = not in_reset and m_valid == 1 and m_ready == 1
        sample = HandshakeSample(tick.cycle, in_reset, s_valid, s_ready, m_valid, m_ready,
                                 self.in_flight, request, response)
        self.ap.write(sample)
        self.in_flight = sample.in_flight_after


class AxisSourceDriver(uvm_driver):
    """Drives the DUT's input with the sequencer's request bursts, one beat at a time, pausing
    as the source profile says; holds each beat (tvalid high, payload still) until its
    handshake, and calls item_done at the handshake of a burst's last beat. It pulls bursts with
    try_next_item at the falling edge (no coroutine of its own: the sequence's next burst is
    queued in the same time step as the handshake that finished the last one). tvalid stays
    low while rst is high (AXI4-Stream); a beat offered when a reset rises is dropped with the
    requests in flight, and the burst goes on with its next beat after the reset. A run with
    source_valid_in_reset breaks that rule on purpose: the beat stays offered through the reset
    and is sent after it."""

    def build_phase(self):
        self.config: EnvConfig = ConfigDB().get(self, "", "env_config")
        port = dut_bus(self).input
        self.valid = port.valid
        self.payload = tuple(port.bus(name) for name in ("tdata", "tuser", "tlast"))
        self.cycle = 0
        self.gaps = self.config.source.pauses(self.config.rng("source gaps"), lambda: self.cycle)
        self.drive_export = AnalysisImp("drive_export", self, self.drive)
        self.handshake_export = AnalysisImp("handshake_export", self, self.write_handshake)
        self.burst = None  # the burst being driven, from try_next_item until item_done
        self.beat = 0  # the beat of the burst offered, or offered next
        self.offering = False
        # writes cost as much as reads: a pin is written only when its value changes
        self.valid_written: int | None = None
        self.payload_written: list[int | None] = [None] * len(self.payload)

    @property
    def idle(self) -> bool:
        return self.burst is None

    def _finish_beat(self) -> None:
        self.offering = False
        self.beat += 1
        if self.beat == len(self.burst.beats):
            self.burst = None
            self.seq_item_port.item_done()

    def drive(self, tick: Tick) -> None:
        self.cycle = tick.cycle
        if tick.in_reset and not self.config.source_valid_in_reset:
            if self.offering:
                self._finish_beat()
        elif not self.offering:
            if self.burst is None:
                self.burst = self.seq_item_port.try_next_item()[1]
                self.beat = 0
            if self.burst is not None and not next(self.gaps):
                written = self.payload_written
                for index, word in enumerate(self.burst.beats[self.beat]):
                    if word != written[index]:
                        self.payload[index].value = word
                        written[index] = word
                self.offering = True
        valid = int(self.offering)
        if valid != self.valid_written:
            self.valid.value = valid
            self.valid_written = valid

    def write_handshake(self, sample: HandshakeSample) -> None:
        if self.offering and sample.request_taken:
            self._finish_beat()


class AxisSinkDriver(uvm_driver):
    """Drives the output's tready from the sink profile. stall_when_full stalls while the pipeline
    holds LATENCY beats: the sink learns the occupancy from the handshake samples, as a
    reactive agent does."""

    def build_phase(self):
        self.config: EnvConfig = ConfigDB().get(self, "", "env_config")
        self.rng = self.config.rng("sink stalls")
        bus = dut_bus(self)
        self.ready = bus.output.ready
        self.latency = bus.localparams["latency"]
        self.drive_export = AnalysisImp("drive_export", self, self.drive)
        self.handshake_export = AnalysisImp("handshake_export", self, self.write_handshake)
        self.cycle = 0
        self.in_flight = 0
        self.last_stall = -1
        self.windows: deque[list] = deque()  # [ready, cycles left] overriding the profile
        self.ready_written: int | None = None
        self.use_profile(self.config.sink)

    def use_profile(self, profile: Traffic) -> None:
        """Switch the backpressure profile (BackpressureTest walks through all of them)."""
        self.stalls = profile.pauses(self.rng, lambda: self.cycle, lambda: self.in_flight,
                                     self.latency, self.last_stall)

    def hold(self, ready: bool, cycles: int) -> None:
        """After the windows already asked for, hold tready at ready for cycles, the profile
        paused (a test's stall through a reset, or a ready stretch after it)."""
        self.windows.append([ready, cycles])

    def write_handshake(self, sample: HandshakeSample) -> None:
        self.in_flight = sample.in_flight_after

    def drive(self, tick: Tick) -> None:
        self.cycle = tick.cycle
        if tick.in_reset:
            self.in_flight = 0
        if self.windows:
            window = self.windows[0]
            stall = not window[0]
            window[1] -= 1
            if window[1] <= 0:
                self.windows.popleft()
        else:
            stall = next(self.stalls)
        if stall:
            self.last_stall = tick.cycle
        ready = int(not stall)
        if ready != self.ready_written:  # writes cost as much as reads: only changes
            self.ready.value = ready
            self.ready_written = ready


class AxisMonitor(uvm_monitor):
    """Publishes every accepted request or response of one port (the DUT's input or output),
    decoded by its port description, with its handshake cycle: one Beat per lane of each
    transfer, lane 0 first (one lane but on a lanes top)."""

    def __init__(self, name, parent, side: str, beats: Lanes):
        super().__init__(name, parent)
        self.side = side  # "input" or "output"
        self.beats = beats

    def build_phase(self):
        self.config: EnvConfig = ConfigDB().get(self, "", "env_config")
        self.ap = uvm_analysis_port("ap", self)
        self.handshake_export = AnalysisImp("handshake_export", self, self.write_handshake)
        stream: StreamBus = getattr(dut_bus(self), self.side)
        self.handles = {bus: stream.bus(bus) for bus in self.beats.beat.widths}
        self.taken = "request_taken" if self.side == "input" else "response_taken"
        self.count = 0  # requests or responses, every lane counted
        # one lane: the lane's own port decodes the beat, no renaming per lane
        self.unpack_one = self.beats.lane.unpack_beat if self.beats.count == 1 else None

    def write_handshake(self, sample: HandshakeSample) -> None:
        if getattr(sample, self.taken):
            words = {bus: read(handle) for bus, handle in self.handles.items()}
            unknown = [bus for bus, word in words.items() if word is None]
            if unknown:
                raise AssertionError(f"X or Z on the {self.side}'s {', '.join(unknown)} in the "
                                     f"beat taken at cycle {sample.cycle} (expected 0s and 1s); "
                                     f"reproduce: {self.config.repro}")
            known = cast(dict[str, int], words)
            if self.unpack_one is not None:
                self.count += 1
                self.ap.write(Beat(self.unpack_one(known), sample.cycle))
                return
            for lane, values in enumerate(self.beats.unpack_beat(known)):
                self.count += 1
                self.ap.write(Beat(values, sample.cycle, lane))


def _payload_text(payload: tuple) -> str:
    return " ".join(f"{name}={'X' if word is None else hex(word)}"
                    for name, word in zip(("tdata", "tuser", "tlast"), payload, strict=True))


class AxisProtocolChecker(uvm_component):
    """Checks the DUT's master port from the handshake samples: once high, tvalid stays high
    until the handshake; tdata, tuser and tlast hold still while tvalid is high and tready low;
    tvalid and tready are never X or Z after reset; no response comes without a request."""

    def build_phase(self):
        self.config: EnvConfig = ConfigDB().get(self, "", "env_config")
        output = dut_bus(self).output
        self.handshake = (output.valid, output.ready)
        self.payload = tuple(output.bus(name) for name in ("tdata", "tuser", "tlast"))
        self.handshake_export = AnalysisImp("handshake_export", self, self.write_handshake)
        self.reset_export = AnalysisImp("reset_export", self, self.write_reset)
        self.held = None  # (data, user, last, cycle) of a beat waiting for tready
        self.requests = 0
        self.responses = 0
        self.dropped_by_reset = 0

    def fail(self, cycle: int, what: str) -> None:
        raise AssertionError(f"AXI-Stream protocol violation on the output at cycle {cycle}: "
                             f"{what}"
                             f"; reproduce: {self.config.repro}")

    def write_reset(self, event: ResetEvent) -> None:
        self.dropped_by_reset += event.dropped

    def write_handshake(self, sample: HandshakeSample) -> None:
        cycle = sample.cycle
        if sample.in_reset:
            self.held = None
            return
        valid, ready = sample.m_valid, sample.m_ready
        if valid is None or ready is None:
            valid_handle, ready_handle = self.handshake
            self.fail(cycle, f"tvalid={valid_handle.value} tready={ready_handle.value} "
                             "after reset (expected 0 or 1)")
        # the payload is read only while a beat waits: reading 128-bit signals every cycle
        # would cost more than the rest of the environment
        if self.held is not None:
            if not valid:
                self.fail(cycle, f"tvalid dropped before its handshake (beat offered at cycle "
                                 f"{self.held[3]} was never accepted)")
            payload = tuple(map(read, self.payload))
            if payload != self.held[:3]:
                self.fail(cycle, "payload changed while waiting for tready: expected "
                                 f"{_payload_text(self.held[:3])}, got {_payload_text(payload)}")
        if valid and not ready:
            if self.held is None:
                self.held = (*map(read, self.payload), cycle)
        else:
            self.held = None
        if sample.response_taken and sample.in_flight <= 0:
            self.fail(cycle, f"response {self.responses + 1} without a request "
                             f"({self.requests} requests accepted, {self.dropped_by_reset} "
                             "dropped by reset)")
        self.requests += sample.request_taken
        self.responses += sample.response_taken
