"""The baseline of the environment's speed: one plain cocotb coroutine driving the same top with
the same requests (RandomSequence's, from the same seed), gap-free and always ready, checking
the responses against the model once at the end. Run by sampler_uvm.env.bench_env."""

from __future__ import annotations

import cocotb
import numpy as np
from cocotb.clock import Clock
from cocotb.triggers import FallingEdge, ReadOnly

from sampler_uvm.dut import model
from sampler_uvm.env.config import EnvConfig
from sampler_uvm.scoreboards.scoreboard import AxisBeat, decode_response
from sampler_uvm.sequences import stimulus
from sampler_uvm.sequences.items import items_from_arrays


@cocotb.test()
async def BareLoop(dut):
    config = EnvConfig.from_environment()
    requests = stimulus.sampler_requests(np.random.default_rng(config.seed), config.count)
    beats = [item.beat("top") for item in items_from_arrays(requests)]
    cocotb.start_soon(Clock(dut.clk, 10, unit="ns").start())
    dut.rst.value = 1
    dut.s_axis_tvalid.value = 0
    dut.m_axis_tready.value = 1
    for _ in range(3):
        await FallingEdge(dut.clk)
    dut.rst.value = 0
    responses = []
    sent = 0
    cycle = 0
    while len(responses) < len(beats):
        await FallingEdge(dut.clk)
        if sent < len(beats):
            data, user, last = beats[sent]
            dut.s_axis_tdata.value = data
            dut.s_axis_tuser.value = user
            dut.s_axis_tlast.value = last
        dut.s_axis_tvalid.value = int(sent < len(beats))
        await ReadOnly()
        if sent < len(beats) and dut.s_axis_tready.value == 1:
            sent += 1
        if dut.m_axis_tvalid.value == 1:
            responses.append(AxisBeat(int(dut.m_axis_tdata.value), int(dut.m_axis_tuser.value),
                                      int(dut.m_axis_tlast.value), cycle))
        cycle += 1
    m, error = model.sample(requests["sample_index"], requests["pixel_id"], requests["alpha"],
                            requests["wi"], config.rtl)
    got = [decode_response(b, "top") for b in responses]
    actual = np.array([[r["m_x"], r["m_y"], r["m_z"], r["error"]] for r in got])
    assert np.array_equal(actual, np.concatenate([m, error[:, None]], axis=1)), \
        f"bare loop: responses differ from the model; reproduce: {config.repro}"
