"""Lanes per device (stats/lanes.py): the fit of copies beside a shared part, and the projection
from the committed synthesis rows."""

from __future__ import annotations

import json

import pytest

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


def _samplers_record(tmp_path, monkeypatch, rows) -> None:
    monkeypatch.setenv("SAMPLER_BUILD_ROOT", str(tmp_path))
    (tmp_path / "results").mkdir()
    (tmp_path / "results" / f"{lanes.SAMPLERS_BENCH}.json").write_text(json.dumps(
        {"reproduce": "python -m sampler_uvm.benches.bench_samplers --seed 1", "rows": rows}))


def _row(method, rate, peer=True, **extra):
    return {"method": method, "samples_per_s": rate, "rate_min": rate / 2,
            "rate_max": rate * 2, "peer": peer, **extra}


def test_the_cpu_figure_is_the_fastest_software_peer_not_a_clock(tmp_path, monkeypatch):
    _samplers_record(tmp_path, monkeypatch, [
        _row("C++ float32 caps", 1.7e7), _row("compiled model paper", 1.1e7),
        _row("numpy float64 caps (golden)", 9e7, peer=False),  # not a peer: not chosen
        _row("FPGA paper (ECP5 speed 6)", 1.3e8, fmax_mhz=130.0)])  # a clock, not the CPU
    peer = lanes.cpu_peer()
    assert peer is not None
    assert (peer.method, peer.samples_per_s, peer.spread) == ("C++ float32 caps", 1.7e7,
                                                              (8.5e6, 3.4e7))


def test_no_cpu_figure_without_the_bench_and_a_malformed_record_is_exit_2(
        tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("SAMPLER_BUILD_ROOT", str(tmp_path))
    assert lanes.cpu_peer() is None
    _samplers_record(tmp_path, monkeypatch, [{"method": "C++ float32 caps"}])
    with pytest.raises(ValueError, match="not the samplers bench's record"):
        lanes.cpu_peer()
    assert lanes.main() == 2
    assert "not the samplers bench's record" in capsys.readouterr().err
