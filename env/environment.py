"""The sampler's UVM-lite environment and its tests (pyuvm 5 on cocotb 2.1).

SamplerEnv: source agent (sequencer, driver, monitor) on s_axis, sink agent (tready driver,
monitor) on m_axis, the handshake monitor, protocol checker, handshake checker (the cycle model
of the shell), in-order scoreboard, accuracy checker, latency checker, coverage; the same
environment serves the top (axis_vndf_sampler) and the GGX block (axis_ggx_vndf, u given
directly), chosen by EnvConfig.level. Tests are run by sampler_uvm.env.runner; each prints its
seed and the command that reproduces it.
"""

from __future__ import annotations

import random

import cocotb
import pyuvm
from cocotb.triggers import ClockCycles
from pyuvm import ConfigDB, uvm_env, uvm_sequencer, uvm_test

from sampler_uvm.coverage.sampler_coverage import RESET_SITUATIONS, SamplerCoverage
from sampler_uvm.env.axis import (
    AxisMonitor,
    AxisProtocolChecker,
    AxisSinkDriver,
    AxisSourceDriver,
    CycleScheduler,
    HandshakeMonitor,
)
from sampler_uvm.env.bus import ProfileBus
from sampler_uvm.env.coverage_closure import CoverageDrivenSequence
from sampler_uvm.scoreboards.handshake import HandshakeChecker, HangChecker
from sampler_uvm.scoreboards.scoreboard import AccuracyChecker, InOrderScoreboard, LatencyChecker
from sampler_uvm.sequences import library
from sampler_uvm.vocabulary.run_config import Checker, EnvConfig
from sampler_uvm.vocabulary.traffic import (
    SINK_PROFILES,
    AlwaysReady,
    LongStalls,
    PeriodicStalls,
    RandomPauses,
    StallWhenFull,
)

# the component of each checker; a run builds those it does not leave out
CHECKERS = {Checker.PROTOCOL: AxisProtocolChecker, Checker.HANDSHAKE: HandshakeChecker,
            Checker.SCOREBOARD: InOrderScoreboard, Checker.ACCURACY: AccuracyChecker,
            Checker.LATENCY: LatencyChecker}


class SamplerEnv(uvm_env):
    def build_phase(self):
        self.config: EnvConfig = ConfigDB().get(self, "", "env_config")
        # the DUT's pins and localparams, bound once from its profile for every component
        self.bus = ProfileBus(cocotb.top, self.config.profile)
        ConfigDB().set(None, "*", "bus", self.bus)
        level = self.config.port_level
        self.scheduler = CycleScheduler("scheduler", self)
        self.handshake_monitor = HandshakeMonitor("handshake_monitor", self)
        self.sequencer = uvm_sequencer("sequencer", self)
        self.source = AxisSourceDriver("source", self)
        self.request_monitor = AxisMonitor("request_monitor", self, "input",
                                           level.request_beats)
        self.sink = AxisSinkDriver("sink", self)
        self.response_monitor = AxisMonitor("response_monitor", self, "output",
                                            level.response_beats)
        self.checkers = {checker: component(checker.value, self)
                         for checker, component in CHECKERS.items()
                         if self.config.checks(checker)}
        self.hang = HangChecker("hang", self)
        self.coverage = SamplerCoverage("coverage", self)

    def connect_phase(self):
        self.source.seq_item_port.connect(self.sequencer.seq_item_export)
        # drivers write at the falling edge; the handshake monitor samples in ReadOnly
        for driver in (self.source, self.sink):
            self.scheduler.drive_ap.connect(driver.drive_export)
        self.scheduler.sample_ap.connect(self.handshake_monitor.tick_export)
        # the drivers first (the source learns its beat was taken), then the checker, then the
        # beat monitors, whose subscribers see each cycle's stalls before its beats
        on = self.checkers.get
        handshakes = self.handshake_monitor.ap
        for observer in (self.source, self.sink, on(Checker.PROTOCOL), on(Checker.HANDSHAKE),
                         on(Checker.LATENCY), self.hang, self.coverage, self.request_monitor,
                         self.response_monitor):
            if observer is not None:
                handshakes.connect(observer.handshake_export)
        for observer in (on(Checker.PROTOCOL), on(Checker.SCOREBOARD), on(Checker.ACCURACY),
                         on(Checker.LATENCY), self.coverage):
            if observer is not None:
                self.handshake_monitor.reset_ap.connect(observer.reset_export)
        for observer in (on(Checker.SCOREBOARD), on(Checker.ACCURACY), on(Checker.LATENCY),
                         self.coverage):
            if observer is not None:
                self.request_monitor.ap.connect(observer.request_export)
        for observer in (on(Checker.SCOREBOARD), on(Checker.ACCURACY), on(Checker.LATENCY)):
            if observer is not None:
                self.response_monitor.ap.connect(observer.response_export)

    async def drained(self) -> None:
        """Wait until the source has nothing left and every accepted request is answered (or
        dropped by a reset); the hang checker fails the run if that never comes."""
        while not (self.source.idle and self.handshake_monitor.in_flight == 0):
            await ClockCycles(self.bus.clock, 16)


class BaseTest(uvm_test):
    """Reads the run's EnvConfig, seeds numpy from it, builds the environment; subclasses say
    which sequences to run in run_sequences()."""

    def build_phase(self):
        self.config = EnvConfig.from_environment()
        ConfigDB().set(None, "*", "env_config", self.config)
        random.seed(self.config.seed)  # nothing here draws from it, but a user extension may
        self.logger.info(f"seed {self.config.seed}; {self.config.rtl.name}, level "
                         f"{self.config.level}, source {self.config.source.kind}, sink "
                         f"{self.config.sink.kind}; reproduce: {self.config.repro}")
        self.env = SamplerEnv("env", self)

    async def run_sequences(self) -> None:
        await library.RandomSequence("random", self.config.count,
                                     self.config.port_level).start(self.env.sequencer)

    async def run_phase(self):
        self.raise_objection()
        await self.run_sequences()
        await self.env.drained()
        self.drop_objection()

    def report_phase(self):
        env = self.env
        scoreboard = env.checkers.get(Checker.SCOREBOARD)
        compared = (f"{scoreboard.checked} responses equal to the model"
                    if scoreboard is not None else "the scoreboard left out")
        self.logger.info(f"{compared}; {env.request_monitor.count} requests, "
                         f"{env.response_monitor.count} responses")


@pyuvm.test()
class SmokeTest(BaseTest):
    """A short gap-free run with tready high: exact LATENCY and II = 1."""

    async def run_sequences(self):
        await library.RandomSequence("smoke", min(self.config.count, 256),
                                     self.config.port_level).start(self.env.sequencer)


@pyuvm.test()
class RandomTest(BaseTest):
    """Random, sideband-varying and burst traffic under the configured profiles."""

    async def run_sequences(self):
        level, third = self.config.port_level, max(self.config.count // 3, 1)
        for index, sequence in enumerate((library.RandomSequence, library.SidebandVaryingSequence,
                                          library.BurstSequence)):
            await sequence(sequence.__name__, third, level, first_tag=index * third).start(
                self.env.sequencer)


@pyuvm.test()
class BackpressureTest(BaseTest):
    """Random traffic while the sink switches through every backpressure profile in turn:
    random, periodic, long stalls and a stall exactly when the pipeline is full; then one stall
    of twice the output FIFO's depth, so that every credit is spent and requests wait on
    s_axis_tready (a DUT that takes them regardless overflows its FIFO), and the drain."""

    async def run_sequences(self):
        level = self.config.port_level
        share = max(self.config.count // 4, 1)
        profiles = (RandomPauses, PeriodicStalls, LongStalls, StallWhenFull)
        for index, profile in enumerate(profiles):
            self.env.sink.use_profile(SINK_PROFILES.like(profile, self.config.sink))
            await library.RandomSequence(profile.kind, share, level,
                                         first_tag=index * share).start(self.env.sequencer)
            await self.env.drained()
        depth = self.env.bus.localparams["fifo_depth"]
        self.env.sink.use_profile(AlwaysReady())
        self.env.sink.hold(False, 2 * depth + self.env.bus.localparams["latency"])
        await library.RandomSequence("credits_spent", 2 * depth + share, level,
                                     first_tag=len(profiles) * share).start(self.env.sequencer)
        await self.env.drained()


@pyuvm.test()
class CornersTest(BaseTest):
    """Directed corners, then the corner corpus the searches found (sequences/corpus.py); at
    top level also u0 and u1 aimed at the 0.5 and 0.51 boundaries and both ends, through the
    inverted scrambling chain."""

    async def run_sequences(self):
        level = self.config.port_level
        await library.CornerSequence("corners", 0, level).start(self.env.sequencer)
        await library.CorpusSequence("corpus", 0, level).start(self.env.sequencer)
        if not level.u_given:
            ranges = [(0.0, 2**-20), (0.5 - 2**-10, 0.5), (0.5, 0.51), (0.51, 0.52),
                      (1 - 2**-20, 1.0)]
            for low, high in ranges:
                for axis in ("u0_range", "u1_range"):
                    await library.UTargetedSequence(f"{axis}_{low}", 32, level,
                                                    **{axis: (low, high)}).start(
                        self.env.sequencer)


@pyuvm.test()
class InvalidInputsTest(BaseTest):
    """Bad requests among good ones: each gets exactly one response, error = 1, h = (0, 0, 1)."""

    async def run_sequences(self):
        await library.InvalidSequence("invalid", self.config.count,
                                      self.config.port_level).start(self.env.sequencer)


@pyuvm.test()
class ResetDuringTrafficTest(BaseTest):
    """rst rises with the pipeline full; requests in flight are dropped, traffic after it is
    checked as usual."""

    async def run_sequences(self):
        level, half = self.config.port_level, max(self.config.count // 2, 1)
        sequence = library.RandomSequence("before_reset", half, level)
        before = cocotb.start_soon(sequence.start(self.env.sequencer))
        bus = self.env.bus
        await ClockCycles(bus.clock, 2 * bus.localparams["latency"] + 20)
        self.env.scheduler.request_reset()
        await before
        await self.env.drained()
        await library.RandomSequence("after_reset", half, level, first_tag=half).start(
            self.env.sequencer)


@pyuvm.test()
class ResetStimulusTest(BaseTest):
    """Resets as a stimulus: every length from 1 to 4 cycles in each situation the reset
    coverage names: the sink stalling through it (tready low from before it to after it), a
    tlast-delimited packet half delivered, back to back with a previous reset, and between
    packets (a whole packet answered). Each comes at a random moment of the traffic and is
    followed by a ready sink for LATENCY + 16 cycles, so the latency checker asserts that the
    next requests take exactly LATENCY; the scoreboard and the protocol checker, that no
    response of a request from before the reset appears."""

    async def run_sequences(self):
        env, level, clk = self.env, self.config.port_level, self.env.bus.clock
        latency = self.env.bus.localparams["latency"]
        rng = self.config.rng("reset moments")
        share = max(self.config.count // (4 * len(RESET_SITUATIONS)), 2 * latency)
        sent = 0
        for cycles in range(1, 5):
            for situation in RESET_SITUATIONS:
                packet = library.PacketSequence(f"{situation}_{cycles}", share, level,
                                                first_tag=sent)
                sent += share
                traffic = cocotb.start_soon(packet.start(env.sequencer))
                if situation == "between_packets":
                    await traffic
                    await env.drained()
                else:
                    await ClockCycles(clk, int(rng.integers(latency // 2, share // 2)))
                if situation == "sink_stalled":
                    # the first responses are due: the pipeline holds through the reset
                    await ClockCycles(clk, latency)
                    env.sink.hold(False, cycles + 4)
                    await ClockCycles(clk, 2)
                elif situation == "back_to_back":
                    first = int(rng.integers(1, 5))
                    env.scheduler.request_reset(first)
                    await ClockCycles(clk, first + int(rng.integers(1, latency // 2)))
                env.scheduler.request_reset(cycles)
                env.sink.hold(True, latency + 16)
                await ClockCycles(clk, cycles + 2)  # the reset has happened
                await traffic
                await env.drained()


@pyuvm.test()
class CoverageClosureTest(BaseTest):
    """The coverage-driven sequence: runs until every goal is met or count requests are sent."""

    async def run_sequences(self):
        sequence = CoverageDrivenSequence("closure", self.config.count, self.config.port_level,
                                          self.env.coverage)
        await sequence.start(self.env.sequencer)
        if sequence.unreached:
            self.logger.warning("coverage goals not reached after %d requests: %s",
                                sequence.sent, "; ".join(sequence.unreached))
        else:
            self.logger.info("all coverage goals met after %d requests", sequence.sent)


@pyuvm.test()
class SoakTest(BaseTest):
    """Long random run (nox -s soak: 10^5 requests) under the configured profiles."""
