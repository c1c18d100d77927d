"""The latency histogram of the runs."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from sampler_uvm.reports.page import Report
from sampler_uvm.scoreboards.scoreboard import LATENCY_FILE


def latency_section(report: Report, env_dir: Path) -> None:
    files = sorted((env_dir / "runs").glob(f"*/{LATENCY_FILE}"))
    if not files:
        return
    latencies = pd.concat([pd.read_csv(f) for f in files])["latency_cycles"]
    fig, ax = plt.subplots(figsize=(7, 3))
    ax.hist(latencies, bins=list(np.arange(latencies.min(), latencies.max() + 2) - 0.5), log=True)
    ax.set_xlabel("request to response, cycles")
    ax.set_ylabel("responses")
    counts = latencies.value_counts().sort_index()
    report.heading("Latency")
    report.figure("latency", fig, pd.DataFrame({"latency_cycles": counts.index,
                                                "responses": counts.values}),
                  f"{len(latencies)} responses over {len(files)} runs; the minimum is the "
                  "fixed LATENCY, the tail is backpressure")
