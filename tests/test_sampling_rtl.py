"""Sampling quality of the RTL's point sets (the paper's Fig. 5, and discrepancy against N):
pseudo-random (sample 0 of N independently seeded pixels), raw Sobol (axis_sobol) and the
Owen-scrambled points of one pixel (the batch runner's u probe). Nets converge near N^-1, a
pseudo-random set as N^-1/2; the fitted log-log slopes must say so. Recorded for the report."""

from __future__ import annotations

import numpy as np
import pytest

from sampler_uvm.stats import shards

LOG2N_MAX = 16  # the exact star discrepancy of 2^16 points takes about a second
SIZES = [1 << k for k in range(4, LOG2N_MAX + 1)]
FIG5_POINTS = 1024
# fitted slope ranges: nets N^-1 (log N)^d / N flattens the fit a little; pseudo-random -1/2
SLOPES = {"pseudo-random": (-0.65, -0.35), "raw Sobol": (-1.2, -0.8),
          "Owen-scrambled": (-1.2, -0.8)}


@pytest.mark.rtl
def test_rtl_point_sets_converge_at_their_rates(figures, record):
    sets = shards.rtl_point_sets(SIZES[-1])  # a prefix of n points is the sweep's point at n
    measures = shards.DISCREPANCY_MEASURES
    rows, slopes = [], {}
    for measure, function in measures.items():
        for name, points in sets.items():
            values = [function(points[:n]) for n in SIZES]
            slope = float(np.polyfit(np.log(SIZES), np.log(values), 1)[0])
            slopes[(measure, name)] = slope
            rows += [{"measure": measure, "set": name, "N": n, "discrepancy": v,
                      "fitted_slope": slope} for n, v in zip(SIZES, values, strict=True)]
    figures.append("RTL point sets, fitted discrepancy slopes: " + ", ".join(
        f"{name} {measure.split()[0]} {slope:+.2f}" for (measure, name), slope in slopes.items()))
    record("sampling", sizes=SIZES, rows=rows, slope_ranges=SLOPES,
           fig5={name: points[:FIG5_POINTS] for name, points in sets.items()})
    wrong = [f"{name} {measure}: slope {slope:+.2f} outside {SLOPES[name]}"
             for (measure, name), slope in slopes.items()
             if not SLOPES[name][0] < slope < SLOPES[name][1]]
    assert not wrong, "; ".join(wrong)
