"""The coverage-driven sequence: it reads the coverage database and steers requests at the bins
still below goal, so it stands above both sequences and coverage."""

from __future__ import annotations

import ast

import numpy as np
from cocotb_coverage.coverage import coverage_db

from sampler_uvm.coverage import bins
from sampler_uvm.coverage import sampler_coverage as cov
from sampler_uvm.coverage.goals import unmet_goals
from sampler_uvm.dut import fixed_point, model
from sampler_uvm.dut.inverses import sample_indices_for
from sampler_uvm.dut.ports import PortLevel
from sampler_uvm.sequences import stimulus
from sampler_uvm.sequences.library import RequestSequence

# bins hit by the tests' traffic and resets, not by requests
UNSTEERABLE = ("sampler.handshake", "sampler.reset.", "sampler.cross.reset")


class CoverageDrivenSequence(RequestSequence):
    """Keeps sending batches until every coverage goal is met or count requests are sent: half
    of each batch random, the rest steered at bins still below goal (u ranges through the
    inverted chain at top level, alpha and view directly); says which goals it could not
    reach (handshake events, for instance, come from the tests' traffic, not from requests).
    After each batch (every item handed to the DUT) the collector counts what it has seen."""

    def __init__(self, name: str, count: int, level: PortLevel, collector: cov.SamplerCoverage,
                 batch: int = 256, first_tag: int = 0):
        super().__init__(name, count, level, first_tag)
        self.collector = collector
        self.batch = batch
        self.unreached: list[str] = []

    async def body(self):
        rng = self.rng()
        while self.sent < self.count:
            missing = [m for m in unmet_goals(coverage_db) if not m.startswith(UNSTEERABLE)]
            if not missing:
                break
            arrays = stimulus.random_requests(self.level, rng, self.batch)
            for row, entry in enumerate(missing[: self.batch // 2], start=self.batch // 2):
                self.steer(arrays, row, entry.rsplit(":", 1)[0], rng)
            await self.send(arrays, np.zeros(self.batch, dtype=bool))
            self.collector.sample_batch()
        self.unreached = unmet_goals(coverage_db)

    def steer(self, arrays: dict[str, np.ndarray], row: int, entry: str,
              rng: np.random.Generator) -> None:
        """Rewrite request row so that it lands in the bin named by entry."""
        point, _, label = entry.partition("/")
        if point.startswith("sampler.cross."):
            u1_label, other = ast.literal_eval(label)
            self.steer(arrays, row, f"sampler.u1.uniform/{u1_label}", rng)
            kind = "alpha" if point.endswith("alpha") else "view"
            self.steer(arrays, row, f"sampler.{kind}/{other}", rng)
        elif point.startswith("sampler.u"):
            axis = point.split(".")[1]
            if point.endswith("uniform"):
                k = bins.U_UNIFORM.index(label)
                low, high = k << 28, (k + 1) << 28
            else:
                low, high = next((lo, hi) for name, lo, hi in bins.U_BOUNDARY if name == label)
            u = rng.integers(low, high, 1, dtype=np.uint64)
            if self.level.u_given:
                arrays[axis][row] = u[0]
            else:
                pixel = arrays["pixel_id"][row:row + 1]
                arrays["sample_index"][row] = sample_indices_for(pixel_id=pixel,
                                                                 **{axis: u})[0]
        elif point == "sampler.alpha":
            edges = [1e-4, *cov.ALPHA_EDGES, 1.0]
            k = cov.ALPHA_BINS.index(label)
            arrays["alpha"][row] = max(1, min(fixed_point.q31(rng.uniform(edges[k],
                                                                           edges[k + 1])),
                                              model.Q31_ONE))
        elif point == "sampler.view":
            arrays["wi"][row] = _view_in_bin(rng, cov.VIEW_BINS.index(label), cov.VIEW_EDGES)
        elif point == "sampler.error":
            arrays["alpha"][row], arrays["wi"][row] = {
                "alpha<=0": (0, arrays["wi"][row]),
                "|wi|<0.5": (arrays["alpha"][row], fixed_point.q31([0.0, 0.3, 0.0])),
                "stretched view zero": (1, fixed_point.q31([0.9, 0.0, 0.0])),
            }[label]


def _view_in_bin(rng: np.random.Generator, index: int, edges: list[float]) -> np.ndarray:
    """A unit view vector (Q1.31) whose polar angle lies in view bin index."""
    if index == 0:
        return model.UNIT_Z_Q31.astype(np.int64)
    bounds = [0.0, *edges, 90.0, 180.0]
    theta = np.radians(rng.uniform(bounds[index - 1] + 1e-6, bounds[index]))
    phi = rng.uniform(0.0, 2.0 * np.pi)
    return fixed_point.q31(fixed_point.direction(theta, phi))
