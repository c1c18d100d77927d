"""The cocotb bench of a DUT profile: any design described by a profile file (dut/profile.py)
driven and recorded cycle by cycle, judged afterwards in Python (scoreboards/profile_checks.py).

The profile's pins are bound once into a ProfileBus (as cocotbext-axi's from_prefix binds a
bus) and the loop reads only its handles. Each cycle, at the falling edge, the bench presents
the next request (after a random valid gap), drives its side inputs (with the beat and held to
the next, or held for the run) and the sink's tready (always, or random backpressure); in the
ReadOnly phase of the same step it reads what the rising edge will take: the request taken if
tvalid and tready, the response taken if tvalid and tready, and every probe whose valid is high.
It records a held-beat rule broken (a response that changed or went away while the sink
stalled) with its cycle. The run is described by a JSON file named in SAMPLER_PROFILE_RUN and
its record written beside it (capture.json): cycles of every request and response, response
words as hex, probe values per valid cycle.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import cocotb
import numpy as np
from cocotb.clock import Clock
from cocotb.triggers import FallingEdge, ReadOnly, RisingEdge

from sampler_uvm.dut.profile import load
from sampler_uvm.env.bus import ProfileBus, read

RUN_VARIABLE = "SAMPLER_PROFILE_RUN"
CLOCK_PERIOD_NS = 10
RESET_CYCLES = 4


def _mask(handle) -> int:
    return (1 << len(handle)) - 1


class Settings:
    def __init__(self, run: dict) -> None:
        self.seed = int(run["seed"])
        self.gap = float(run.get("gap", 0.0))
        self.spacing = int(run.get("spacing", 0))  # idle cycles after each request taken
        self.stall = float(run.get("stall", 0.0))
        self.responses = int(run.get("responses", 0))  # a free-running source: beats to take
        self.max_cycles = int(run.get("max_cycles", 200_000))
        self.drain = int(run.get("drain", 400))
        self.probes = bool(run.get("probes", False))
        # a reset in the middle of traffic: from this cycle (-1: none), this many cycles
        self.reset_at = int(run.get("reset_at", -1))
        # a directed run (a proof's counterexample): [rst, tvalid, tready] of each cycle from
        # the first; after it no new request, the sink ready, the run drains
        self.schedule = [tuple(map(bool, row)) for row in run.get("schedule", [])]
        self.handshake = bool(run.get("handshake", False))  # record every cycle's handshake
        self.reset_cycles = int(run.get("reset_cycles", RESET_CYCLES))
        self.rng = np.random.default_rng(self.seed)


@cocotb.test()
async def profile_run(dut):
    """Drive the stimulus of the run file through the profile's ports and record the run."""
    run_file = Path(os.environ[RUN_VARIABLE])
    run = json.loads(run_file.read_text())
    profile = load(run["profile"])
    settings = Settings(run)
    stimulus = np.load(run["stimulus"])
    bus = ProfileBus(dut, profile)
    fields = {name: stimulus[name] for name in profile.input.port.names if name in stimulus}
    side = {name: stimulus[name] for name in bus.side}
    requests = len(next(iter(fields.values()))) if fields else 0
    request_words = profile.input.port.pack(fields) if fields else {}

    for clock in bus.clocks:
        cocotb.start_soon(Clock(clock, CLOCK_PERIOD_NS, unit="ns").start())
    if bus.input.valid is not None:
        bus.input.valid.value = 0
        for handle, value in bus.input.constants:
            handle.value = value & _mask(handle)
    if bus.output.ready is not None:
        bus.output.ready.value = 0
    _drive_side(bus, side, 0)
    bus.drive_reset(True)
    for _ in range(RESET_CYCLES):
        await RisingEdge(bus.clock)
    await FallingEdge(bus.clock)
    bus.drive_reset(False)

    record = {"request_cycles": [], "request_indices": [], "response_cycles": [],
              "responses": {b: [] for b in bus.output.buses}, "held_beat_broken": [],
              "unknown_responses": 0, "dropped_by_reset": [],
              "probes": [[] for _ in bus.probes], "probe_cycles": [[] for _ in bus.probes]}
    reset_end = settings.reset_at + settings.reset_cycles
    if settings.reset_at >= 0:
        record["reset_window"] = [settings.reset_at, reset_end]
    presented = None  # the request on the bus, not yet taken
    fed = 0
    hold_off = 0
    idle = 0
    stalled_beat = None  # (valid, words) of a response the sink did not take
    cycle = 0
    record["handshake"] = []  # [rst, s_valid, s_ready, m_valid, m_ready] per cycle (None: X/Z)
    directed = settings.schedule
    while cycle < settings.max_cycles:
        in_reset = 0 <= settings.reset_at <= cycle < reset_end
        if directed:
            if cycle == len(directed):
                requests = fed  # the counterexample's requests only; the sink stays ready
            in_reset = cycle < len(directed) and directed[cycle][0]
            bus.drive_reset(in_reset)
            if in_reset or (cycle < len(directed) and not directed[cycle][1]):
                presented = None  # the source withdraws its beat only as the trace does
            if in_reset:
                stalled_beat = None
        elif cycle == settings.reset_at:  # nothing transfers in reset: the request offered goes
            bus.drive_reset(True)
            if presented is not None:
                record["dropped_by_reset"].append(presented)
                presented = None
            stalled_beat = None
        elif cycle == reset_end and settings.reset_at >= 0:
            bus.drive_reset(False)
        offer = (directed[cycle][1] if cycle < len(directed) else presented is not None) \
            if directed else settings.rng.random() >= settings.gap
        if bus.input.kind != "none" and in_reset and not directed:
            bus.input.valid.value = 0
        elif bus.input.kind != "none":
            hold_off -= int(hold_off > 0)
            if presented is None and fed < requests and not hold_off and offer:
                presented = fed
                fed += 1
                for name, handle in bus.input.buses.items():
                    handle.value = request_words[name][presented]
                _drive_side(bus, side, presented)
            bus.input.valid.value = int(presented is not None)
        ready = (directed[cycle][2] if cycle < len(directed) else True) if directed \
            else settings.rng.random() >= settings.stall
        if bus.output.ready is not None:
            bus.output.ready.value = int(ready)
        await ReadOnly()
        if settings.handshake:
            record["handshake"].append([
                int(in_reset), read(bus.input.valid) if bus.input.valid is not None else 1,
                read(bus.input.ready) if bus.input.ready is not None else 1,
                read(bus.output.valid), int(ready)])
        if in_reset:
            await FallingEdge(bus.clock)
            cycle += 1
            continue
        taken = presented is not None and (bus.input.ready is None
                                           or read(bus.input.ready) == 1)
        if taken:
            record["request_cycles"].append(cycle)
            record["request_indices"].append(presented)
            presented = None
            hold_off = settings.spacing + 1
            idle = 0  # the drain counts from the last request as well as the last response
        out_valid = read(bus.output.valid)
        words = None
        if out_valid == 1 or stalled_beat is not None:
            words = {name: read(h) for name, h in bus.output.buses.items()}
        if stalled_beat is not None and (out_valid != 1 or words != stalled_beat):
            record["held_beat_broken"].append(cycle)
        accepted = out_valid == 1 and (bus.output.ready is None or ready)
        if accepted:
            record["response_cycles"].append(cycle)
            for name, value in words.items():
                record["responses"][name].append(None if value is None else hex(value))
            record["unknown_responses"] += int(any(v is None for v in words.values()))
            idle = 0
        else:
            idle += 1
        stalled_beat = words if out_valid == 1 and not accepted else None
        if settings.probes:
            for k, (valid, handles) in enumerate(bus.probes):
                if read(valid) == 1:
                    record["probe_cycles"][k].append(cycle)
                    record["probes"][k].append([read(h) for h in handles])
        await FallingEdge(bus.clock)
        cycle += 1
        if requests and fed == requests and presented is None and idle > settings.drain:
            break
        if not requests and len(record["response_cycles"]) >= settings.responses:
            break
    record["cycles"] = cycle
    record["requests_presented"] = fed
    record["localparams"] = bus.localparams
    Path(run["capture"]).write_text(json.dumps(record))


def _drive_side(bus: ProfileBus, side: dict[str, np.ndarray], index: int) -> None:
    """Side inputs of request index (a run's constant side input is the same for every index)."""
    for name, handles in bus.side.items():
        values = np.atleast_1d(side[name][min(index, len(side[name]) - 1)])
        for handle, value in zip(handles, values, strict=True):
            handle.value = int(value) & _mask(handle)
