"""The cycle models of the AXI-Stream shell and the skid buffer (dut/handshake_model.py) on
hand-made traces: one beat per cycle with the sink ready, a stall the FIFO absorbs until the
credits are spent, a beat the skid keeps through a stall, reset."""

from __future__ import annotations

import pytest

from sampler_uvm.dut.handshake_model import (
    SHELL_LATENCY,
    HandshakeModel,
    HandshakeTracker,
    SkidBufferModel,
)

LATENCY = 6  # four datapath stages, then the FIFO's write and its read
DEPTH = 8  # the shell's: a power of two >= LATENCY + 1


def _run(model: HandshakeModel, trace: list[tuple[bool, bool, bool]]) -> list[tuple[int, int]]:
    """(s_ready, m_valid) seen in each cycle of a trace of (rst, s_valid, m_ready)."""
    seen = []
    for rst, s_valid, m_ready in trace:
        seen.append((int(model.s_ready), int(model.m_valid)))
        model.clock(rst, s_valid, m_ready)
    return seen


def test_unknown_until_the_first_reset_edge():
    model = HandshakeModel(LATENCY, DEPTH)
    assert not model.known
    model.clock(True, False, True)
    assert model.known and model.s_ready and not model.m_valid


def test_a_fifo_too_shallow_for_one_beat_per_cycle_is_refused():
    with pytest.raises(ValueError, match="below LATENCY"):
        HandshakeModel(LATENCY, LATENCY)
    with pytest.raises(ValueError, match="at least one stage"):
        HandshakeModel(SHELL_LATENCY, DEPTH)


def test_gap_free_stream_answers_after_latency_at_one_per_cycle():
    model = HandshakeModel(LATENCY, DEPTH)
    seen = _run(model, [(True, False, True)] + [(False, True, True)] * 20)
    assert [v for _, v in seen] == [0] * (1 + LATENCY) + [1] * (20 - LATENCY)
    assert all(r == 1 for r, _ in seen[1:])  # the credits never run out
    assert model.occupancy == LATENCY


def test_stall_fills_the_fifo_until_the_credits_are_spent_then_drains_without_a_bubble():
    model = HandshakeModel(LATENCY, DEPTH)
    fill = [(True, False, True)] + [(False, True, True)] * LATENCY  # the first response waits
    stall = [(False, True, False)] * 4
    seen = _run(model, fill + stall + [(False, True, True)] * 4)
    ready = [r for r, _ in seen[len(fill):]]
    # LATENCY beats outstanding when the stall begins: DEPTH - LATENCY more are taken, then
    # tready is low until the cycle after the first beat is handed over, then high again
    assert ready == [1, 1, 0, 0, 0, 1, 1, 1]
    assert [v for _, v in seen[len(fill):]] == [1] * 8  # the output never drops its beat
    assert model.occupancy == DEPTH - 1


def test_reset_empties_fifo_datapath_and_credits():
    model = HandshakeModel(LATENCY, DEPTH)
    _run(model, [(True, False, True)] + [(False, True, False)] * 20)
    assert model.occupancy == DEPTH and not model.s_ready and model.m_valid
    model.clock(True, False, False)
    assert model.occupancy == 0 and model.s_ready and not model.m_valid


def test_the_skid_buffer_passes_beats_through_and_keeps_one_through_a_stall():
    """axis_skid_buffer's model: tvalid passes straight through; a beat taken while the sink
    stalls waits in the skid register (tready low) and leaves first; reset empties it."""
    model = SkidBufferModel()
    model.clock(True, True, False)
    assert model.known and model.s_ready and model.m_valid_given(True)
    assert not model.m_valid_given(False)
    model.clock(False, True, False)  # taken while the sink holds: kept
    assert not model.s_ready and model.m_valid_given(False) and model.occupancy == 1
    model.clock(False, True, False)  # refused: the skid is full, the beat stays offered
    assert not model.s_ready
    model.clock(False, True, True)  # the kept beat leaves, the offered one is taken next
    assert model.s_ready and model.occupancy == 0
    model.clock(False, True, False)
    model.clock(True, True, False)  # reset empties the skid whatever the sink does
    assert model.s_ready and model.occupancy == 0


def test_the_tracker_names_a_skid_buffer_that_refuses_with_room():
    tracker = HandshakeTracker(SkidBufferModel())
    assert tracker.step(0, True, 0, 0, 1, 0) is None
    error = tracker.step(1, False, 0, 0, 0, 0)  # tready low with the skid empty
    assert error is not None and error.startswith("s_axis_tready low, the model says high: a "
                                                  "bubble (0 of 2 places in use"), error
