"""The baseline of the environment's speed: one plain cocotb coroutine driving the same top with
the same requests (RandomSequence's, from the same seed), gap-free and always ready, checking
the responses against the model once at the end. Run by sampler_uvm.benches.bench_env.

BareLoop reads pins as any cocotb test does (`pin.value`); BareLoopFastReads through the
environment's own reader (env.bus.read), so that the environment's skeleton is also measured
apart from the reader it gains from."""

from __future__ import annotations

import cocotb
import numpy as np
from cocotb.clock import Clock
from cocotb.triggers import FallingEdge, ReadOnly

from sampler_uvm.dut.ports import TOP
from sampler_uvm.env.bus import read
from sampler_uvm.sequences import library, stimulus
from sampler_uvm.vocabulary.run_config import EnvConfig


def _cocotb_read(pin) -> int:
    return int(pin.value)


async def _loop(dut, read_pin):
    config = EnvConfig.from_environment()
    requests = stimulus.sampler_requests(config.rng(library.stream_name("random", 0)),
                                         config.count)
    words = TOP.request.pack({**requests, "last": np.zeros(config.count, dtype=bool)})
    beats = list(zip(words["tdata"], words["tuser"], words["tlast"], strict=True))
    cocotb.start_soon(Clock(dut.clk, 10, unit="ns").start())
    dut.rst.value = 1
    dut.s_axis_tvalid.value = 0
    dut.m_axis_tready.value = 1
    for _ in range(3):
        await FallingEdge(dut.clk)
    dut.rst.value = 0
    responses = []
    sent = 0
    while len(responses) < len(beats):
        await FallingEdge(dut.clk)
        if sent < len(beats):
            data, user, last = beats[sent]
            dut.s_axis_tdata.value = data
            dut.s_axis_tuser.value = user
            dut.s_axis_tlast.value = last
        dut.s_axis_tvalid.value = int(sent < len(beats))
        await ReadOnly()
        if sent < len(beats) and read_pin(dut.s_axis_tready) == 1:
            sent += 1
        if read_pin(dut.m_axis_tvalid) == 1:
            responses.append((read_pin(dut.m_axis_tdata), read_pin(dut.m_axis_tuser),
                              read_pin(dut.m_axis_tlast)))
    expected = TOP.expected({**requests, "last": np.zeros(config.count, dtype=np.int64)},
                            config.rtl)
    tdata, tuser, tlast = (list(column) for column in zip(*responses, strict=True))
    actual = TOP.response.unpack({"tdata": tdata, "tuser": tuser, "tlast": tlast})
    assert all(np.array_equal(actual[k], v) for k, v in expected.items()), \
        f"bare loop: responses differ from the model; reproduce: {config.repro}"


@cocotb.test()
async def BareLoop(dut):
    await _loop(dut, _cocotb_read)


@cocotb.test()
async def BareLoopFastReads(dut):
    await _loop(dut, read)
