"""The sampler's cover points as values, in one place: each point's name, its bins and its goal
(the minimum hits of each bin); each bin its label (the cocotb-coverage bin), its range and how
a request is steered into it. coverage/sampler_coverage.py declares the points from here, the
goals and the report read them, and the coverage-driven sequence asks a bin to steer a request
rather than parsing its name. Importing it declares no cover point.
"""

from __future__ import annotations

import functools
import itertools
from dataclasses import dataclass

import numpy as np

from sampler_uvm.coverage.bins import U_BOUNDARY, U_UNIFORM
from sampler_uvm.dut import fixed_point, model
from sampler_uvm.dut.inverses import sample_indices_for
from sampler_uvm.dut.ports import PortLevel

ALPHA_EDGES = [0.001, 0.01, 0.1, 0.3, 0.6, 0.99]
VIEW_EDGES = [30.0, 60.0, 80.0, 89.0]


@dataclass(frozen=True)
class Bin:
    """A bin that no request can be steered into: the tests' traffic and resets hit it."""

    label: str

    def steer(self, arrays: dict[str, np.ndarray], row: int, rng: np.random.Generator,
              level: PortLevel) -> bool:
        """Rewrite request row of arrays so that it lands in this bin; False if no request can."""
        return False


@dataclass(frozen=True)
class UBin(Bin):
    """u0 or u1 in [low, high) (u32 bounds): at a level that takes u directly, set; else the
    sample index that gives it at the row's pixel, through the inverted chain."""

    axis: str
    low: int
    high: int

    def steer(self, arrays, row, rng, level) -> bool:
        u = rng.integers(self.low, self.high, 1, dtype=np.uint64)
        if level.u_given:
            arrays[self.axis][row] = u[0]
        else:
            pixel = arrays["pixel_id"][row:row + 1]
            arrays["sample_index"][row] = sample_indices_for(pixel_id=pixel,
                                                             **{self.axis: u})[0]
        return True


@dataclass(frozen=True)
class AlphaBin(Bin):
    low: float
    high: float

    def steer(self, arrays, row, rng, level) -> bool:
        alpha = fixed_point.q31(rng.uniform(self.low, self.high))
        arrays["alpha"][row] = max(1, min(alpha, model.Q31_ONE))
        return True


@dataclass(frozen=True)
class ViewBin(Bin):
    """The view's polar angle in [low, high) degrees; the normal itself when high is 0."""

    low: float
    high: float

    def steer(self, arrays, row, rng, level) -> bool:
        if self.high == 0.0:
            arrays["wi"][row] = model.UNIT_Z_Q31.astype(np.int64)
            return True
        theta = np.radians(rng.uniform(self.low + 1e-6, self.high))
        phi = rng.uniform(0.0, 2.0 * np.pi)
        arrays["wi"][row] = fixed_point.q31(fixed_point.direction(theta, phi))
        return True


@dataclass(frozen=True)
class ErrorBin(Bin):
    """A request the datapath flags: the alpha and view that make it so (None: keep the row's)."""

    alpha_q31: int | None
    view: tuple[float, float, float] | None

    def steer(self, arrays, row, rng, level) -> bool:
        if self.alpha_q31 is not None:
            arrays["alpha"][row] = self.alpha_q31
        if self.view is not None:
            arrays["wi"][row] = fixed_point.q31(list(self.view))
        return True


@dataclass(frozen=True)
class CrossBin(Bin):
    """One cell of a cross: every part's bin at once (its label the parts' labels, as
    cocotb-coverage names a cross's bins)."""

    parts: tuple[Bin, ...]

    def steer(self, arrays, row, rng, level) -> bool:
        return all([part.steer(arrays, row, rng, level) for part in self.parts])


@dataclass(frozen=True)
class Point:
    name: str
    bins: tuple[Bin, ...]
    goal: int  # minimum hits of each bin
    crossed: tuple[str, ...] = ()  # a cross: the points it crosses

    @functools.cached_property
    def labels(self) -> list:
        """The bins' labels as cocotb-coverage keys them (a cross's as tuples)."""
        return [tuple(p.label for p in b.parts) if isinstance(b, CrossBin) else b.label
                for b in self.bins]

    def bin(self, label) -> Bin:
        """The bin of a label as a database holds it (a cross's a tuple, or its text once
        exported)."""
        for bin_, own in zip(self.bins, self.labels, strict=True):
            if label == own or str(label) == str(own):
                return bin_
        raise KeyError(f"{self.name} has no bin {label!r}")


def _u_points(axis: str) -> list[Point]:
    uniform = tuple(UBin(label, axis, k << 28, (k + 1) << 28)
                    for k, label in enumerate(U_UNIFORM))
    boundary = tuple(UBin(label, axis, low, high) for label, low, high in U_BOUNDARY)
    return [Point(f"sampler.{axis}.uniform", uniform, 20),
            Point(f"sampler.{axis}.boundary", boundary, 1)]


_ALPHA = tuple(AlphaBin(label, low, high) for label, low, high in zip(
    ["<0.001", "[0.001,0.01)", "[0.01,0.1)", "[0.1,0.3)", "[0.3,0.6)", "[0.6,0.99]", ">0.99"],
    [1e-4, *ALPHA_EDGES], [*ALPHA_EDGES, 1.0], strict=True))
_VIEW = tuple(ViewBin(label, low, high) for label, low, high in zip(
    ["normal", "(0,30)", "[30,60)", "[60,80)", "[80,89)", "[89,90]", "below horizon"],
    [0.0, 0.0, *VIEW_EDGES, 90.0], [0.0, *VIEW_EDGES, 90.0, 180.0], strict=True))
# the stretched view alpha * wi_xy rounds to zero (the datapath rounds to nearest) only where
# each of alpha * wi_x, alpha * wi_y is below half an LSB: at the smallest alpha, components
# below 0.5, with |wi| still >= 0.5 and wi_z 0
_ERROR = (ErrorBin("alpha<=0", 0, None), ErrorBin("|wi|<0.5", None, (0.0, 0.3, 0.0)),
          ErrorBin("stretched view zero", 1, (0.45, 0.25, 0.0)))
# taken_while_output_waits: a request taken while a response waits on m_axis_tready (the
# datapath runs on, its response joins the output FIFO's queue); input_held_no_credit: a request
# waiting on s_axis_tready because every credit is spent (the FIFO's depth is outstanding)
_HANDSHAKE = tuple(Bin(label) for label in (
    "back_to_back", "bubble", "stall_pipeline_full", "taken_while_output_waits",
    "input_held_no_credit", "reset_during_traffic"))
# resets (after the first): how long rst was high (longer resets count in the situation only),
# and what it met: a reset beginning within LATENCY cycles of the previous one's end, the sink
# stalling through it, a tlast-delimited packet half delivered (the last request before it
# without tlast), or none of these
_RESET_CYCLES = tuple(Bin(label) for label in ("1", "2", "3", "4"))
_RESET_SITUATIONS = tuple(Bin(label) for label in ("back_to_back", "sink_stalled", "mid_packet",
                                                   "between_packets"))

REQUEST_POINTS = [*_u_points("u0"), *_u_points("u1"), Point("sampler.alpha", _ALPHA, 5),
                  Point("sampler.view", _VIEW, 5), Point("sampler.error", _ERROR, 1)]
EVENT_POINTS = [Point("sampler.handshake", _HANDSHAKE, 1),
                Point("sampler.reset.cycles", _RESET_CYCLES, 1),
                Point("sampler.reset.situation", _RESET_SITUATIONS, 1)]
POINTS = {p.name: p for p in (*REQUEST_POINTS, *EVENT_POINTS)}


def _cross(name: str, first: str, second: str) -> Point:
    cells = tuple(CrossBin(f"{a.label} x {b.label}", (a, b))
                  for a, b in itertools.product(POINTS[first].bins, POINTS[second].bins))
    return Point(name, cells, 1, (first, second))


CROSSES = {c.name: c for c in (_cross("sampler.cross.u1_alpha", "sampler.u1.uniform",
                                      "sampler.alpha"),
                               _cross("sampler.cross.u1_view", "sampler.u1.uniform",
                                      "sampler.view"),
                               _cross("sampler.cross.reset", "sampler.reset.cycles",
                                      "sampler.reset.situation"))}
ALL_POINTS = {**POINTS, **CROSSES}
