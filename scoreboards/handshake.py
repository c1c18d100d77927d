"""The handshake checker: the DUT's s_axis_tready and m_axis_tvalid against the cycle model of
its shell (dut/handshake_model.py), every cycle, from the handshake monitor's samples; and the
run's throughput beside what the model allows under the observed tvalid and tready.
"""

from __future__ import annotations

import json
from pathlib import Path

from pyuvm import ConfigDB, uvm_component, uvm_subscriber

from sampler_uvm.dut.handshake_model import HandshakeModel, HandshakeTracker
from sampler_uvm.vocabulary.messages import HandshakeSample
from sampler_uvm.vocabulary.run_config import EnvConfig

AnalysisImp = uvm_subscriber.uvm_AnalysisImp  # an analysis export that calls one method
THROUGHPUT_FILE = "throughput.json"
HANG_CYCLES = 5_000  # no transfer for this long while work is outstanding: a hang


class HandshakeChecker(uvm_component):
    """Fails at the first cycle where the DUT's tready or tvalid differs from the model's, and
    says what kind of error it is; reports beats per cycle against the ideal."""

    def build_phase(self):
        self.config: EnvConfig = ConfigDB().get(self, "", "env_config")
        localparams = ConfigDB().get(self, "", "bus").localparams  # the DUT's, from its profile
        self.tracker = HandshakeTracker(HandshakeModel(localparams["latency"],
                                                       localparams["fifo_depth"]))
        self.handshake_export = AnalysisImp("handshake_export", self, self.write_handshake)
        self.first_request = None
        self.last_response = None
        self.responses = 0
        self.sink_ready = 0  # cycles with m_axis_tready high from the first request on
        self.sink_ready_in_span = 0  # the same, up to the last response

    def write_handshake(self, sample: HandshakeSample) -> None:
        self._account(sample)
        error = self.tracker.step(sample.cycle, sample.in_reset, sample.s_valid, sample.m_ready,
                                  sample.s_ready, sample.m_valid)
        if error:
            raise AssertionError(f"handshake at cycle {sample.cycle}: {error}; reproduce: "
                                 f"{self.config.repro}")

    def _account(self, sample: HandshakeSample) -> None:
        if sample.in_reset:
            return
        if sample.request_taken and self.first_request is None:
            self.first_request = sample.cycle
        if self.first_request is not None:
            self.sink_ready += sample.m_ready == 1
        if sample.response_taken:
            self.responses += 1
            self.last_response = sample.cycle
            self.sink_ready_in_span = self.sink_ready

    def report_phase(self):
        if not self.responses:
            return
        cycles = self.last_response - self.first_request + 1
        figures = {"responses": self.responses, "cycles": cycles,
                   "beats_per_cycle": self.responses / cycles,
                   "sink_ready_fraction": self.sink_ready_in_span / cycles,
                   "cycles_checked_against_model": self.tracker.checked}
        # the run folder is the simulator's working directory: the regression reads this file
        Path(THROUGHPUT_FILE).write_text(json.dumps(figures))
        self.logger.info(
            f"handshake: {self.tracker.checked} cycles equal to the cycle model; throughput "
            f"{figures['beats_per_cycle']:.3f} beats/cycle over {cycles} cycles with the sink "
            f"ready {figures['sink_ready_fraction']:.3f} of them (the model's own, cycle for "
            "cycle)")


class HangChecker(uvm_component):
    """Fails when nothing transfers for HANG_CYCLES cycles while a request waits to be taken or
    responses are due: the environment's only guard against a DUT that stops, since a sequence
    waits at each item for its handshake."""

    def build_phase(self):
        self.config: EnvConfig = ConfigDB().get(self, "", "env_config")
        self.handshake_export = AnalysisImp("handshake_export", self, self.write_handshake)
        self.last_transfer = 0
        self.responses = 0

    def write_handshake(self, sample: HandshakeSample) -> None:
        if sample.request_taken or sample.response_taken or sample.in_reset:
            self.last_transfer = sample.cycle
            self.responses += sample.response_taken
            return
        waiting = sample.s_valid == 1
        if (waiting or sample.in_flight > 0) and sample.cycle - self.last_transfer > HANG_CYCLES:
            raise AssertionError(
                f"hang: no response for {sample.cycle - self.last_transfer} cycles with "
                f"{'a request waiting to be taken' if waiting else 'no request waiting'} and "
                f"{sample.in_flight} in flight ({self.responses} responses before it, "
                f"s_axis_tready {sample.s_ready}, m_axis_tvalid {sample.m_valid}); "
                f"reproduce: {self.config.repro}")
