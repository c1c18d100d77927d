"""Stability maps: where each GGX sampling method (stats/methods.py) fails, over roughness, view
angle and the edges of u.

Every cell of the map is one (alpha, view angle) pair, the view at azimuth 30 degrees (general
position: no symmetry hides an error); its points are every pair of the u edges U_EDGES (0,
2^-32, 0.5 -+ 2^-32, 0.5, 1 - 2^-32) and random interior pairs. Per method and cell:

- nan: the share of points with a NaN or infinite m or claimed pdf;
- norm: the largest | |m| - 1 |;
- below: the share of half-vectors below the horizon (m_z < 0);
- angle, angle_edge: the largest angle (radians) to the mapping evaluated at 50 digits
  (methods.reference_sample) from the same float64 inputs, where both are finite, over the
  random interior points and over the edge pairs (where the caps cancel: ALGORITHMS.md 4);
- zero_pdf: the share of returned samples whose claimed pdf is 0 (f / pdf is infinite);
- pdf: the largest relative error of the claimed pdf against the mapping's density at the
  method's own m (50 digits, methods.reference_pdf), where that density is positive (the
  model of the RTL claims no pdf: its zero_pdf and pdf are NaN, not measured);
and on a coarser grid the chi-square p-value (stats/chi2_vndf.py, the stretched-frame test) of
N random samples against the mapping's own density (the bounded one's cut at its k).

A cell fails a measure by FAILURE_RULES; failure_table says, per method and measure, the
region of the failing cells and the first values (the largest alpha, the smallest view angle)
at which the failure appears.

    maps = build_maps(FULL_GRID, seed=1, progress=True)   # nox -s stability (a slow test
                                                          # that records it for the report)
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from sampler_uvm.dut import fixed_point
from sampler_uvm.stats import chi2_vndf, golden, methods

U_EDGES = (0.0, 2.0**-32, 0.5 - 2.0**-32, 0.5, 0.5 + 2.0**-32, 1.0 - 2.0**-32)
VIEW_AZIMUTH_DEGREES = 30.0
MEASURES = ("nan", "norm", "below", "angle", "angle_edge", "zero_pdf", "pdf")
# the benign region, where a method's ordinary angle error is measured
BENIGN_ALPHA = 0.01
BENIGN_VIEW_DEGREES = 80.0
# no angle error below this is a failure: 400 times below a 4K pixel's footprint at a 90 degree
# field of view (4e-4 rad), near float32's own resolution of a direction (6e-8 per component)
ANGLE_FLOOR_RAD = 1e-6
# (threshold, what failing means); the angle's threshold is relative to the method's own error
FAILURE_RULES = {
    "nan": (0.0, "NaN or infinite output"),
    "norm": (1e-3, "|m| off 1 by more than 1e-3"),
    "below": (0.0, "half-vector below the horizon"),
    "angle": (10.0, "angle error over 10x the method's largest in the benign region and 1e-6 "
                    "rad"),
    "angle_edge": (10.0, "angle error at the u edges over 10x the method's largest inside "
                         "the benign region and 1e-6 rad"),
    "zero_pdf": (0.0, "a returned sample whose claimed pdf is 0 (an infinite estimate)"),
    "pdf": (1e-2, "claimed pdf off the density at its m by more than 1%"),
    "chi2": (0.01, "chi-square rejects (0.01, Sidak over the method's cells)"),
}


@dataclass(frozen=True)
class Grid:
    name: str
    alphas: tuple[float, ...]
    views_degrees: tuple[float, ...]
    random_points: int  # interior (u0, u1) pairs per cell beside the edge pairs
    chi2_alphas: tuple[float, ...]
    chi2_views_degrees: tuple[float, ...]
    chi2_samples: int


FULL_GRID = Grid(
    "full",
    alphas=tuple(float(a) for a in np.logspace(-4, 0, 9)),
    views_degrees=(0.0, 30.0, 60.0, 80.0, 89.0, 89.9, 89.99, 90.0, 91.0, 120.0, 180.0),
    random_points=64,
    chi2_alphas=(1e-3, 1e-2, 0.1, 0.5, 1.0),
    chi2_views_degrees=(0.0, 45.0, 80.0, 89.0, 89.9),
    chi2_samples=1 << 17,
)
# the gate's slice: the corners where the failures of ALGORITHMS.md section 4 live
GATE_GRID = Grid(
    "gate",
    alphas=(1e-4, 0.01, 1.0),
    views_degrees=(0.0, 60.0, 89.99, 180.0),
    random_points=16,
    chi2_alphas=(0.1,),
    chi2_views_degrees=(60.0,),
    chi2_samples=1 << 14,
)


def view(theta_degrees: float) -> np.ndarray:
    return fixed_point.direction(np.radians(theta_degrees), np.radians(VIEW_AZIMUTH_DEGREES))


EDGE_PAIRS = len(U_EDGES) ** 2  # a cell's first points: every pair of the u edges


def cell_points(rng: np.random.Generator, count: int) -> tuple[np.ndarray, np.ndarray]:
    edges = np.array(U_EDGES)
    u0, u1 = (g.ravel() for g in np.meshgrid(edges, edges, indexing="ij"))
    return np.concatenate([u0, rng.random(count)]), np.concatenate([u1, rng.random(count)])


def measure_cell(method: methods.Method, sampled: tuple[np.ndarray, np.ndarray],
                 reference: np.ndarray, alpha: float, wi: np.ndarray) -> dict[str, float]:
    """The measures of one method on one cell's points (see the module docstring)."""
    m, pdf = sampled
    n = len(m)
    finite = np.isfinite(m).all(axis=1)
    if method.claims_pdf:
        finite &= np.isfinite(pdf)
    measures = {name: float("nan") for name in MEASURES}
    measures["nan"] = float(1 - finite.mean())
    if not finite.any():
        return measures
    with np.errstate(all="ignore"):
        measures["norm"] = float(np.abs(np.linalg.norm(m[finite], axis=1) - 1).max())
        measures["below"] = float((m[finite, 2] < 0).mean())
        both = finite & np.isfinite(reference).all(axis=1)
        angle = np.full(n, np.nan)
        angle[both] = golden.angle_between(m[both], reference[both])
        for name, part in (("angle_edge", angle[:EDGE_PAIRS]), ("angle", angle[EDGE_PAIRS:])):
            if not np.isnan(part).all():
                measures[name] = float(np.nanmax(part))
        if method.claims_pdf:
            measures["zero_pdf"] = float((pdf[finite] <= 0).mean())
            density = methods.reference_pdf(method.mapping, np.where(finite[:, None], m, 0.0),
                                            np.full(n, alpha), np.broadcast_to(wi, (n, 3)))
            positive = finite & (density > 0)
            if positive.any():
                measures["pdf"] = float(np.abs(pdf[positive] / density[positive] - 1).max())
    return measures


def _chi2_density(mapping: str, alpha: float, wi: np.ndarray) -> tuple[np.ndarray, float]:
    """(the view, the cut k) of the stretched-frame VNDF density the mapping's samples follow
    (chi2_vndf.hemisphere_pdf): walter2007's D(m) cos theta_m is the VNDF at normal incidence;
    the bounded mapping's is the VNDF's cut at k (golden's bounded k); the others the VNDF."""
    if mapping == "walter2007":
        return np.array([0.0, 0.0, 1.0]), 1.0
    if mapping == "eto_tokuyoshi2023":
        return wi, float(golden._bounded_k(np.array([alpha]), wi[None, :])[0])
    return wi, 1.0


def chi2_cells(grid: Grid, every: dict[str, methods.Method], seed: int) -> list[dict]:
    rows = []
    cells = [(alpha, theta) for alpha in grid.chi2_alphas for theta in grid.chi2_views_degrees]
    significance = chi2_vndf.sidak(FAILURE_RULES["chi2"][0], len(cells))
    for name, method in every.items():
        for index, (alpha, theta) in enumerate(cells):
            hemisphere_view, lower_scale = _chi2_density(method.mapping, alpha, view(theta))
            rng = np.random.default_rng([seed, index])
            u0, u1 = rng.random(grid.chi2_samples), rng.random(grid.chi2_samples)
            wi = np.broadcast_to(view(theta), (grid.chi2_samples, 3))
            m, _ = method.sample(u0, u1, np.full(grid.chi2_samples, alpha), wi)
            finite = np.isfinite(m).all(axis=1)
            result = chi2_vndf.chi2_test(m[finite], alpha, hemisphere_view, lower_scale)
            rows.append({"method": name, "alpha": alpha, "view_degrees": theta,
                         "samples": grid.chi2_samples, "p_value": result.p_value,
                         "zero_cell_hits": result.zero_cell_hits,
                         "fails": bool(result.rejects(significance) or not finite.all())})
    return rows


def build_maps(grid: Grid, seed: int, progress: bool = False,
               methods_by_name: dict[str, methods.Method] | None = None) -> dict:
    """The measures of every method (methods.all_methods(), or those given) on every cell of
    the grid, the chi-square cells, the failure table."""
    every = methods_by_name or methods.all_methods()
    started = time.monotonic()
    cells = []
    mappings = sorted({m.mapping for m in every.values()})
    for cell_index, (alpha, theta) in enumerate((a, t) for a in grid.alphas
                                                for t in grid.views_degrees):
        u0, u1 = cell_points(np.random.default_rng([seed, cell_index]), grid.random_points)
        wi = np.broadcast_to(view(theta), (len(u0), 3))
        alphas = np.full(len(u0), alpha)
        references = {mapping: methods.reference_sample(mapping, u0, u1, alphas, wi)
                      for mapping in mappings}
        for name, method in every.items():
            sampled = method.sample(u0, u1, alphas, wi)
            cells.append({"method": name, "alpha": alpha, "view_degrees": theta,
                          **measure_cell(method, sampled, references[method.mapping], alpha,
                                         view(theta))})
        if progress:
            print(f"  cell {cell_index + 1} of {len(grid.alphas) * len(grid.views_degrees)} "
                  f"(alpha {alpha:.3g}, view {theta} deg), {time.monotonic() - started:.0f} s",
                  flush=True)
    chi2_rows = chi2_cells(grid, every, seed)
    return {"grid": grid.name, "seed": seed, "u_edges": list(U_EDGES), "cells": cells,
            "chi2": chi2_rows, "failures": failure_table(cells, chi2_rows),
            "methods": {name: {"mapping": m.mapping, "arithmetic": m.arithmetic}
                        for name, m in every.items()}}


def _fails(cell: dict, measure: str, angle_limit: float) -> bool:
    value = cell[measure]
    if np.isnan(value):
        return False
    if measure in ("angle", "angle_edge"):
        return value > angle_limit
    return value > FAILURE_RULES[measure][0]


def angle_limit(cells: list[dict]) -> float:
    """10x the largest angle error inside the method's benign cells (alpha >= 0.01, views <=
    80 degrees, the random interior points), at least ANGLE_FLOOR_RAD."""
    benign = [c["angle"] for c in cells if c["alpha"] >= BENIGN_ALPHA
              and c["view_degrees"] <= BENIGN_VIEW_DEGREES and not np.isnan(c["angle"])]
    return max(FAILURE_RULES["angle"][0] * max(benign, default=0.0), ANGLE_FLOOR_RAD)


def _region(failing: list[dict], total: int, measure: str, description: str,
            method: str) -> dict:
    alphas = [c["alpha"] for c in failing]
    views = [c["view_degrees"] for c in failing]
    return {"method": method, "measure": measure, "failure": description,
            "cells": f"{len(failing)} of {total}",
            "alpha": f"{min(alphas):.3g} .. {max(alphas):.3g}",
            "view_degrees": f"{min(views):g} .. {max(views):g}",
            "first_alpha": max(alphas), "first_view_degrees": min(views)}


def failure_table(cells: list[dict], chi2_rows: list[dict]) -> list[dict]:
    """Per method and measure with failing cells: the failure, the region it covers and the
    first values at which it appears (the largest alpha, the smallest view angle)."""
    rows = []
    for method in dict.fromkeys(c["method"] for c in cells):
        own = [c for c in cells if c["method"] == method]
        limit = angle_limit(own)
        for measure in MEASURES:
            failing = [c for c in own if _fails(c, measure, limit)]
            if failing:
                description = FAILURE_RULES[measure][1]
                if measure in ("angle", "angle_edge"):
                    description += f" ({limit:.2g} rad)"
                rows.append(_region(failing, len(own), measure, description, method))
        own_chi2 = [r for r in chi2_rows if r["method"] == method]
        failing = [r for r in own_chi2 if r["fails"]]
        if failing:
            rows.append(_region(failing, len(own_chi2), "chi2", FAILURE_RULES["chi2"][1],
                                method))
    return rows
