"""The coverage-driven sequence: it reads the coverage database and steers requests at the bins
still below goal, so it stands above both sequences and coverage."""

from __future__ import annotations

import numpy as np
from cocotb_coverage.coverage import coverage_db

from sampler_uvm.coverage import sampler_coverage as cov
from sampler_uvm.coverage.goals import unmet_bins, unmet_goals
from sampler_uvm.dut.ports import PortLevel
from sampler_uvm.sequences import stimulus
from sampler_uvm.sequences.library import RequestSequence


class CoverageDrivenSequence(RequestSequence):
    """Keeps sending batches until every coverage goal is met or count requests are sent: half
    of each batch random, the rest steered at bins still below goal (each bin steers a request
    into itself: u ranges through the inverted chain at top level, alpha and view directly);
    says which goals it could not reach (handshake events, for instance, come from the tests'
    traffic, not from requests). After each batch (every item handed to the DUT) the collector
    counts what it has seen."""

    def __init__(self, name: str, count: int, level: PortLevel, collector: cov.SamplerCoverage,
                 batch: int = 256, first_tag: int = 0):
        super().__init__(name, count, level, first_tag)
        self.collector = collector
        self.batch = batch
        self.unreached: list[str] = []

    async def body(self):
        rng = self.rng()
        while self.sent < self.count:
            arrays = stimulus.random_requests(self.level, rng, self.batch)
            row = self.batch // 2
            for gap in unmet_bins(coverage_db):
                if row == self.batch:
                    break
                if gap.bin is not None and gap.bin.steer(arrays, row, rng, self.level):
                    row += 1
            if row == self.batch // 2:  # nothing left that a request can reach
                break
            await self.send(arrays, np.zeros(self.batch, dtype=bool))
            self.collector.sample_batch()
        self.unreached = unmet_goals(coverage_db)
