"""The software samplers beside the RTL's model."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from sampler_uvm.reports import results
from sampler_uvm.reports.page import Report
from sampler_uvm.stats import lanes


def samplers_section(report: Report) -> None:
    """nox -s bench's samplers benchmark, where it ran on this machine (not part of the gate)."""
    data = results.read(lanes.SAMPLERS_BENCH)
    if data is None:
        return
    report.heading("Software beside hardware: samples/s against accuracy")
    table = pd.DataFrame(data["rows"])
    fig, ax = plt.subplots(figsize=(8, 5))
    for row in data["rows"]:
        accuracy, rate = row["angle_p999"], row["samples_per_s"]
        if not (np.isfinite(accuracy) and np.isfinite(rate)) or accuracy <= 0:
            continue
        ax.scatter(accuracy, rate)
        ax.annotate(row["method"], (accuracy, rate), fontsize=7)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("angle error, 99.9th percentile (rad), against its mapping's float64 golden")
    ax.set_ylabel("samples/s (median of interleaved repeats)")
    report.figure("samplers", fig, table,
                  "every sampler on this machine (rows without a finite figure are in the table "
                  "only: float64 against itself, FPGA rows without a committed Fmax); Mitsuba "
                  "3 against the float64 of its own mapping (stats/mitsuba.py)")
    report.table(table)
    report.provenance(data)
