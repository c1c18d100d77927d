"""The port descriptions (dut/layout.py, read from profiles/ours/ by dut/ports.py): packing and
unpacking invert each other on every path (one beat, numpy columns, 32-bit words), and the
RTL's offsets header says the same layout."""

from __future__ import annotations

import re

import numpy as np
import pytest

from sampler_uvm.dut import ports
from sampler_uvm.dut.layout import Port
from sampler_uvm.flow import toolchain

HEADER = toolchain.RTL_DIR / "sampler_ports.vh"


def _random_columns(port: Port, rng: np.random.Generator, n: int) -> dict[str, np.ndarray]:
    columns = {}
    for f in port.fields:
        width = min(f.width, 63)  # int64 columns: a 64-bit tag is drawn below 2^63
        low = -(1 << (width - 1)) if f.signed else 0
        high = (1 << (width - 1)) if f.signed else 1 << width
        columns[f.name] = rng.integers(low, high, n, dtype=np.int64)
    return columns


ALL_PORTS = {f"{level.name}.{side}": getattr(level, side) for level in ports.LEVELS.values()
             for side in ("request", "response")}
ALL_PORTS |= dict(zip(("owen_scrambler.request", "owen_scrambler.response"),
                      ports.profile_ports(ports.OWEN_SCRAMBLER_PROFILE), strict=True))
ALL_PORTS |= {"sobol.request": ports.SOBOL_REQUEST, "sobol.response": ports.SOBOL_RESPONSE}


@pytest.mark.parametrize("name", list(ALL_PORTS))
def test_pack_unpack_round_trip(name, sampler_seed):
    port = ALL_PORTS[name]
    rng = np.random.default_rng(sampler_seed)
    columns = _random_columns(port, rng, 500)
    words = port.pack(columns)
    back = port.unpack(words)
    for f in port.fields:
        assert np.array_equal(back[f.name], columns[f.name]), f"{name}: field {f.name}"
    for i in (0, 1, 499):
        beat = {bus: words[bus][i] for bus in words}
        assert port.pack_beat(port.unpack_beat(beat)) == beat, f"{name}: beat {i}"
        assert port.unpack_beat(beat) == {f.name: int(columns[f.name][i]) for f in port.fields}
    _assert_words_round_trip(port, port, columns, name)


def _assert_words_round_trip(codec, port, columns, label):
    """codec (a Port or its Lanes) packs columns into the harness's words and back, tlast
    aside (the batch runner's buses)."""
    buses = tuple(b for b in port.widths if b != "tlast")
    back = codec.unpack_words(codec.pack_words(columns, buses), buses)
    for f in port.fields:
        if f.bus in buses:
            assert np.array_equal(back[f.name], columns[f.name]), f"{label}: {f.name} words"


def test_fields_do_not_overlap_and_fit_their_bus():
    for name, port in ALL_PORTS.items():
        for bus, width in port.widths.items():
            used = np.zeros(width, dtype=int)
            for f in port.fields:
                if f.bus == bus:
                    used[f.lsb:f.lsb + f.width] += 1
            assert used.max() <= 1, f"{name}: fields overlap on {bus}"


def test_vector_columns_stand_for_their_components():
    wi = np.array([[1, -2, 3], [-(1 << 31), (1 << 31) - 1, 0]])
    columns = {"alpha": np.array([5, 6]), "wi": wi, "sample_index": np.array([7, 8]),
               "pixel_id": np.array([9, 10])}
    back = ports.TOP.request.unpack(ports.TOP.request.pack(columns))
    assert np.array_equal(back["wi"], wi)
    assert back["wi_y"].tolist() == [-2, (1 << 31) - 1]


def test_rtl_header_has_the_same_offsets():
    text = HEADER.read_text()
    offsets = {name: int(value) for name, value in
               re.findall(r"localparam integer (\w+)_LSB = (\d+);", text)}
    expected = {}
    for level in ports.LEVELS.values():
        for prefix, port in (("REQ", level.request), ("RESP", level.response)):
            for f in port.fields:
                if f.bus != "tlast":
                    expected.setdefault(f"{prefix}_{f.name.upper()}", set()).add(f.lsb)
    assert set(offsets) == set(expected), (
        f"{HEADER.name} names {sorted(set(offsets) ^ set(expected))} that the profiles do not "
        "(or the reverse)")
    for name, lsbs in expected.items():
        assert lsbs == {offsets[name]}, (f"{name}: the profiles say {sorted(lsbs)}, "
                                         f"{HEADER.name} says {offsets[name]}")


@pytest.mark.parametrize("lanes", [1, 2, 3])
@pytest.mark.parametrize("side", ["request", "response"])
def test_lanes_place_each_request_at_its_lane_and_share_tlast(lanes, side, sampler_seed):
    """Request j is lane j % lanes of beat j // lanes, its fields at lane times the lane's
    width; tlast is the beat's, set when any of its requests ends a packet; every path (beat,
    columns, words) inverts its packer."""
    lane_port = getattr(ports.TOP, side)
    beats = getattr(ports.with_lanes(ports.TOP, lanes), f"{side}_beats")
    rng = np.random.default_rng(sampler_seed)
    n = 4 * lanes
    columns = _random_columns(lane_port, rng, n)
    columns["last"] = np.zeros(n, dtype=np.int64)
    columns["last"][lanes - 1] = 1  # the first beat's last lane ends a packet
    words = beats.pack(columns)
    assert len(words["tdata"]) == n // lanes
    assert [w for w in words["tlast"]] == [1] + [0] * (n // lanes - 1)
    for beat in range(n // lanes):
        decoded = beats.unpack_beat({bus: words[bus][beat] for bus in words})
        for lane, values in enumerate(decoded):
            request = beat * lanes + lane
            single = lane_port.pack_beat({name: int(columns[name][request])
                                          for name in lane_port.names})
            for bus, width in lane_port.widths.items():
                if bus != "tlast":
                    assert words[bus][beat] >> lane * width & ((1 << width) - 1) == single[bus]
            expected = {name: int(columns[name][request]) for name in lane_port.names}
            expected["last"] = int(beat == 0)
            assert values == expected, f"beat {beat} lane {lane}"
    _assert_words_round_trip(beats, lane_port, columns, side)


def test_lanes_are_the_tops_and_at_least_one():
    assert ports.with_lanes(ports.TOP, 1) is ports.TOP
    assert ports.with_lanes(ports.TOP, 2).toplevel == ports.LANES_TOPLEVEL
    with pytest.raises(ValueError, match="lanes must be 1 or more, got 0"):
        ports.with_lanes(ports.TOP, 0)
    with pytest.raises(ValueError, match="not the 'block' level's"):
        ports.with_lanes(ports.GGX_BLOCK, 2)
    with pytest.raises(ValueError, match="do not fill beats of 2 lanes"):
        ports.with_lanes(ports.TOP, 2).request_beats.pack({"alpha": np.zeros(3)})


def test_a_short_last_beat_is_filled_with_the_last_request():
    beats = ports.with_lanes(ports.TOP, 3).request_beats
    columns = {"alpha": np.arange(4), "wi": np.arange(12).reshape(4, 3)}
    filled = beats.filled(columns)
    assert filled["alpha"].tolist() == [0, 1, 2, 3, 3, 3]
    assert filled["wi"][-1].tolist() == [9, 10, 11] and len(filled["wi"]) == 6
    whole = {"alpha": np.arange(6)}
    assert beats.filled(whole) is whole
