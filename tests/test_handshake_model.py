"""The cycle model of the AXI-Stream shell (dut/handshake_model.py) on hand-made traces: one beat
per cycle with the sink ready, a stall taking one beat into the skid buffer, reset."""

from __future__ import annotations

from sampler_uvm.dut.handshake_model import HandshakeModel

LATENCY = 4


def _run(model: HandshakeModel, trace: list[tuple[bool, bool, bool]]) -> list[tuple[int, int]]:
    """(s_ready, m_valid) seen in each cycle of a trace of (rst, s_valid, m_ready)."""
    seen = []
    for rst, s_valid, m_ready in trace:
        seen.append((int(model.s_ready), int(model.m_valid)))
        model.clock(rst, s_valid, m_ready)
    return seen


def test_unknown_until_the_first_reset_edge():
    model = HandshakeModel(LATENCY)
    assert not model.known
    model.clock(True, False, True)
    assert model.known and model.s_ready and not model.m_valid


def test_gap_free_stream_answers_after_latency_at_one_per_cycle():
    model = HandshakeModel(LATENCY)
    seen = _run(model, [(True, False, True)] + [(False, True, True)] * 10)
    assert [v for _, v in seen] == [0] * (1 + LATENCY) + [1] * (10 - LATENCY)
    assert all(r == 1 for r, _ in seen[1:])


def test_stall_takes_one_beat_into_the_skid_then_holds_and_drains_without_a_bubble():
    model = HandshakeModel(LATENCY)
    fill = [(True, False, True)] + [(False, True, True)] * LATENCY  # the first response waits
    stall = [(False, True, False)] * 3
    seen = _run(model, fill + stall + [(False, True, True)] * 3)
    ready = [r for r, _ in seen[len(fill):]]
    # the first stalled cycle still takes a beat (into the skid), then tready is low until the
    # cycle after the stall ends, then high again
    assert ready == [1, 0, 0, 0, 1, 1]
    assert model.occupancy == LATENCY


def test_reset_empties_skid_and_pipeline():
    model = HandshakeModel(LATENCY)
    _run(model, [(True, False, True)] + [(False, True, False)] * 8)
    assert model.occupancy > 0 and not model.s_ready
    model.clock(True, False, False)
    assert model.occupancy == 0 and model.s_ready and not model.m_valid
