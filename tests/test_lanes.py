"""Lanes per device (stats/lanes.py): the fit of copies beside a shared part, and the projection
from the committed synthesis rows."""

from __future__ import annotations

from sampler_uvm.dut.model import PAPER_CONFIG
from sampler_uvm.stats import lanes


def test_the_resource_that_stops_the_next_lane_binds():
    capacity = {"DSP": 220, "LUT": 53200, "RAM": 280}
    per_lane = {"DSP": 76, "LUT": 10000, "RAM": 29}
    assert lanes.fit(per_lane, capacity) == (2, "DSP")  # 3 x 76 = 228 > 220
    assert lanes.fit({**per_lane, "DSP": 150}, capacity) == (1, "DSP")
    assert lanes.fit({"DSP": 0, "LUT": 30000}, capacity) == (1, "LUT")  # unused: no bound


def test_the_paper_top_fits_two_lanes_on_the_xc7z020_and_one_on_the_ecp5():
    paper = next(r for r in lanes.projections() if r["config"] == PAPER_CONFIG.name)
    # 76 DSP48E1 a lane against 220; 120 MULT18X18D a lane against 156
    assert (paper["xc7z020 lanes"], paper["xc7z020 binds"]) == (2, "DSP48E1")
    assert (paper["LFE5U-85F lanes"], paper["LFE5U-85F binds"]) == (1, "MULT18X18D")
    assert paper["ECP5 samples/s"] == paper["fmax_mhz"] * 1e6


def test_the_built_two_lane_top_takes_twice_the_paper_tops_resources():
    """The synthesis row of axis_vndf_sampler_lanes at two paper lanes against the projection's
    two whole samplers: the DSP48E1, MULT18X18D and block RAM exactly, the logic within 1%."""
    check = lanes.two_lane_check()
    differs = [row for row in check if not row["agrees"]]
    assert not differs, f"built against projected: {differs}; reproduce: python -m " \
                        "sampler_uvm.stats.lanes"
    dsp = next(r for r in check if r["resource"] == "DSP48E1")
    assert dsp["measured"] <= 220, "two paper lanes must fit the xc7z020's DSP48E1"
