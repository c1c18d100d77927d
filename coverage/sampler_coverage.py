"""Functional coverage of the sampler (cocotb-coverage): what requests reached the DUT and what
the handshakes did. Bin labels are computed in numpy for a batch of requests and counted into the
cover points below (the u > 0.51 boundary included).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from cocotb_coverage.coverage import CoverCross, CoverPoint, coverage_db
from pyuvm import ConfigDB, uvm_component, uvm_subscriber

from sampler_uvm.coverage import points
from sampler_uvm.coverage.bins import add_hits, u_labels
from sampler_uvm.dut import fixed_point, model
from sampler_uvm.vocabulary.messages import Beat, BeatLog, HandshakeSample, ResetEvent
from sampler_uvm.vocabulary.run_config import EnvConfig

AnalysisImp = uvm_subscriber.uvm_AnalysisImp  # an analysis export that calls one method

ALPHA_BINS = points.POINTS["sampler.alpha"].labels
VIEW_BINS = points.POINTS["sampler.view"].labels
ERROR_BINS = points.POINTS["sampler.error"].labels
RESET_SITUATIONS = points.POINTS["sampler.reset.situation"].labels


def alpha_labels(alpha_q31: np.ndarray) -> list[str]:
    alpha = fixed_point.from_q31(alpha_q31)
    index = np.searchsorted(points.ALPHA_EDGES, alpha, side="left")
    edges = points.ALPHA_EDGES
    index = np.where(alpha == edges[-1], len(edges) - 1, index)  # 0.99 is inside
    return [ALPHA_BINS[k] for k in index.tolist()]


def view_labels(wi_q31: np.ndarray) -> list[str]:
    wi = np.asarray(wi_q31, dtype=np.int64)
    length = np.maximum(np.linalg.norm(wi.astype(np.float64), axis=1), 1.0)
    theta = np.degrees(np.arccos(np.clip(wi[:, 2] / length, -1.0, 1.0)))
    index = 1 + np.searchsorted(points.VIEW_EDGES, theta, side="right")
    index = np.where(np.all(wi == model.UNIT_Z_Q31, axis=1), 0, index)
    index = np.where(wi[:, 2] < 0, len(VIEW_BINS) - 1, index)
    return [VIEW_BINS[k] for k in index.tolist()]


def error_labels(alpha_q31: np.ndarray, wi_q31: np.ndarray) -> list[str | None]:
    alpha = np.asarray(alpha_q31, dtype=np.int64)
    wi = fixed_point.from_q31(wi_q31)
    short = np.sum(wi * wi, axis=1) < 0.25
    flagged = model.ggx_vndf_error(alpha, wi_q31)
    labels: list[str | None] = [None] * len(alpha)
    for i in np.nonzero(flagged)[0].tolist():
        labels[i] = ERROR_BINS[0] if alpha[i] <= 0 else ERROR_BINS[1] if short[i] else \
            ERROR_BINS[2]
    return labels


# The cover points and crosses, as cocotb-coverage items (its database, export and merge). They
# are not sampled one call per request: each call costs O(bins) in that library (it recounts the
# item's coverage), a quarter of the environment's time at 112-bin crosses. A batch's labels are
# counted instead and added to each item's bins in one step (add_hits).
REQUEST_BINS = {p.name: p.labels for p in points.REQUEST_POINTS}
# the crosses of request points (the reset cross crosses event points: sampled apart)
CROSSED = {name: c.crossed for name, c in points.CROSSES.items()
           if set(c.crossed) <= set(REQUEST_BINS)}
REQUEST_POINTS = {name: CoverPoint(name, bins=bins) for name, bins in REQUEST_BINS.items()}
CROSSES = {name: CoverCross(name, items=list(items)) for name, items in CROSSED.items()}
HANDSHAKE = CoverPoint("sampler.handshake", bins=points.POINTS["sampler.handshake"].labels)
RESET_POINTS = {name: CoverPoint(name, bins=points.POINTS[name].labels)
                for name in points.CROSSES["sampler.cross.reset"].crossed}
RESET_CROSS = CoverCross("sampler.cross.reset", items=list(RESET_POINTS))
# every point's bins and every cross's points, for the report
POINT_BINS = {p.name: p.labels for p in points.POINTS.values()}
ALL_CROSSES = {name: c.crossed for name, c in points.CROSSES.items()}


class SamplerCoverage(uvm_component):
    """Samples request bins (in batches) from the request monitor and handshake events from the
    handshake samples and resets; writes the run's database."""

    BATCH = 256

    def build_phase(self):
        self.config: EnvConfig = ConfigDB().get(self, "", "env_config")
        self.requests = BeatLog(self.config.port_level.request)
        self.latency = ConfigDB().get(self, "", "bus").localparams["latency"]  # from its profile
        self.sampled = 0
        self.previous_cycle = None
        self.held_since = -2  # last cycle a request waited on s_axis_tready
        self.last_stall = -1  # last cycle m_axis_tready was low
        self.handshakes: list[str] = []  # events since the last batch
        self.resets: list[tuple[str, str]] = []  # (cycles, situation) since the last batch
        self.last_request_closed = True  # the last request had tlast (or none came yet)
        self.request_export = AnalysisImp("request_export", self, self.write_request)
        self.handshake_export = AnalysisImp("handshake_export", self, self.write_handshake)
        self.reset_export = AnalysisImp("reset_export", self, self.write_reset)

    def write_request(self, beat: Beat) -> None:
        self.requests.append(beat)
        self.last_request_closed = bool(beat.values["last"])
        if self.previous_cycle is not None:
            gap = beat.cycle - self.previous_cycle
            self.handshakes.append("back_to_back" if gap == 1 else "bubble")
        self.previous_cycle = beat.cycle
        if len(self.requests) - self.sampled >= self.BATCH:
            self.sample_batch()

    def write_handshake(self, sample: HandshakeSample) -> None:
        cycle = sample.cycle
        if sample.s_valid == 1:
            if sample.s_ready != 1:
                # every credit is spent: count each such wait once
                if self.held_since != cycle - 1:
                    self.handshakes.append("input_held_no_credit")
                self.held_since = cycle
            elif sample.m_valid == 1 and sample.m_ready == 0:
                self.handshakes.append("taken_while_output_waits")
        if sample.m_ready == 0:
            if self.last_stall != cycle - 1 and sample.in_flight >= self.latency:
                self.handshakes.append("stall_pipeline_full")
            self.last_stall = cycle

    def write_reset(self, event: ResetEvent) -> None:
        if event.dropped > 0:
            self.handshakes.append("reset_during_traffic")
        self.previous_cycle = None
        if event.since_previous is not None and event.since_previous <= self.latency:
            situation = "back_to_back"
        elif event.sink_stalled:
            situation = "sink_stalled"
        elif not self.last_request_closed:
            situation = "mid_packet"
        else:
            situation = "between_packets"
        self.resets.append((str(event.cycles), situation))
        self.last_request_closed = True

    def sample_batch(self) -> None:
        """Count the requests and handshake events since the last batch into the bins."""
        add_hits(HANDSHAKE, self.handshakes)
        self.handshakes = []
        for k, item in enumerate(RESET_POINTS.values()):
            add_hits(item, [reset[k] for reset in self.resets])
        add_hits(RESET_CROSS, self.resets)
        self.resets = []
        if self.sampled == len(self.requests):
            return
        columns = self.requests.columns(self.sampled, len(self.requests))
        self.sampled = len(self.requests)
        u0, u1 = self.config.port_level.u(columns)
        per_point: list[list[str] | list[str | None]] = [
            *u_labels(u0), *u_labels(u1), alpha_labels(columns["alpha"]),
            view_labels(columns["wi"]), error_labels(columns["alpha"], columns["wi"])]
        labels = dict(zip(REQUEST_BINS, per_point, strict=True))
        for name, item in REQUEST_POINTS.items():
            add_hits(item, labels[name])
        for name, (first, second) in CROSSED.items():
            add_hits(CROSSES[name], list(zip(labels[first], labels[second], strict=True)))

    def report_phase(self):
        self.sample_batch()
        if self.config.coverage_file:
            path = Path(self.config.coverage_file)
            path.parent.mkdir(parents=True, exist_ok=True)
            coverage_db.export_to_yaml(str(path))
            self.logger.info(f"coverage database written to {path}")
