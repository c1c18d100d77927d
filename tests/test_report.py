"""The reviewer's report: built from this checkout, self-contained, a CSV beside every figure."""

from __future__ import annotations

import re
import subprocess
import sys

import pytest

from sampler_uvm.reports.build_report import REPORTS_DIR


@pytest.mark.rtl
def test_report_is_self_contained(sampler_seed):
    run = f"test-{sampler_seed}"
    subprocess.run([sys.executable, "-m", "sampler_uvm.reports.build_report", "--run", run,
                    "--seed", str(sampler_seed)], check=True)
    page = (REPORTS_DIR / run / "index.html").read_text()
    assert not re.search(r"https?://|<script|<link|@import", page), "fetches from the network"
    figures = re.findall(r'<img alt="([^"]+)" src="data:image/png;base64,', page)
    assert {"fig5_points", "discrepancy", "vndf_chi2", "pulled_back_discrepancy",
            "config_sweep", "convergence"} <= set(figures)
    for name in figures:
        assert (REPORTS_DIR / run / f"{name}.csv").stat().st_size > 0, name
    assert "git revision" in page and "Functional coverage" in page
