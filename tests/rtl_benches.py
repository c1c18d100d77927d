"""cocotb benches: each RTL block against the bit-exact model, on Verilator or Icarus.

tests/test_rtl.py builds a block and runs the bench of the same name here; the run's settings
come in environment variables (SAMPLER_SEED, SAMPLER_COUNT, SAMPLER_CONFIG, SAMPLER_REPRO).
Kernels (clock enable, no handshake) get a random clock enable and a tag on in_aux, which
checks both their LATENCY and that the sideband stays aligned. AXI-Stream blocks get random
valid gaps and random backpressure, and a check that their s_axis_tready is a register; the top
also gets a gap-free stretch that checks II = 1 and the LATENCY it declares. The blocks with the
pipeline shell (the top, axis_ggx_vndf, axis_owen_scrambler) have every cycle's s_axis_tready
and m_axis_tvalid compared with the shell's cycle model, and resets under a stalled sink after
which nothing from before may leave and the next request answers after exactly LATENCY.
"""

from __future__ import annotations

import json
import os

import cocotb
import numpy as np
from cocotb.clock import Clock
from cocotb.triggers import FallingEdge, ReadOnly, RisingEdge, Timer

from sampler_uvm.dut import model, ports
from sampler_uvm.dut.handshake_model import HandshakeModel, HandshakeTracker
from sampler_uvm.dut.layout import Port
from sampler_uvm.dut.ports import GGX_BLOCK, TOP
from sampler_uvm.sequences import stimulus
from sampler_uvm.stats import accuracy


class Settings:
    def __init__(self) -> None:
        self.seed = int(os.environ.get("SAMPLER_SEED", "1"))
        self.count = int(os.environ.get("SAMPLER_COUNT", "10000"))
        self.config = model.SamplerConfig(**json.loads(os.environ.get("SAMPLER_CONFIG", "{}")))
        self.repro = os.environ.get("SAMPLER_REPRO", "(no reproduce command given)")
        # off only in the proofs that the benches' other checks see a fault on their own
        self.handshake_check = os.environ.get("SAMPLER_HANDSHAKE_CHECK", "1") == "1"
        self.rng = np.random.default_rng(self.seed)


def _mask(width: int) -> int:
    return (1 << width) - 1


def _read(handle) -> int | None:
    value = handle.value
    return int(value) if value.is_resolvable else None


def _field(words, low: int, width: int, signed: bool = False) -> np.ndarray:
    """Bit field of Python-int words as an int64 array."""
    out = np.array([(w >> low) & _mask(width) for w in words], dtype=np.int64)
    if signed:
        out = np.where(out >= 1 << (width - 1), out - (1 << width), out)
    return out


def fail_on_mismatch(settings: Settings, what: str, expected: np.ndarray, actual: np.ndarray,
                     inputs: dict[str, np.ndarray], extra: str = "") -> None:
    """Raise with the first mismatching beats: inputs, expected, actual, differing bits."""
    expected = np.asarray(expected)
    actual = np.asarray(actual)
    if expected.shape != actual.shape:
        raise AssertionError(
            f"{what}: expected {expected.shape[0]} results, got {actual.shape[0]}\n"
            f"reproduce: {settings.repro}"
        )
    rows = np.nonzero((expected != actual).reshape(len(expected), -1).any(axis=1))[0]
    if len(rows) == 0:
        return
    lines = [f"{what}: {len(rows)} of {len(expected)} beats differ from the model "
             f"(seed {settings.seed}, {settings.config.name})"]
    for i in rows[:5]:
        fields = ", ".join(f"{k}={np.asarray(v)[i].tolist()}" for k, v in inputs.items())
        exp_i, act_i = np.atleast_1d(expected[i]), np.atleast_1d(actual[i])
        diff = [hex((int(e) ^ int(a)) & 0xFFFFFFFFFFFFFFFF)
                for e, a in zip(exp_i, act_i, strict=True)]
        lines.append(f"  beat {i}: {fields}\n    expected {exp_i.tolist()}\n"
                     f"    actual   {act_i.tolist()}\n    xor      {diff}")
    lines.append(extra)
    lines.append(f"reproduce: {settings.repro}")
    raise AssertionError("\n".join(lines))


async def start(dut, has_reset: bool) -> None:
    """Start the clock; a block with a reset (every AXI-Stream block) is reset for three cycles
    with s_axis_tvalid and m_axis_tready driven low, as AXI4-Stream asks: an undriven tvalid
    reads X on Icarus and puts an X beat into the valid pipeline the cycle reset ends."""
    cocotb.start_soon(Clock(dut.clk, 10, unit="ns").start())
    if has_reset:
        dut.s_axis_tvalid.value = 0
        dut.m_axis_tready.value = 0
        dut.rst.value = 1
        for _ in range(3):
            await RisingEdge(dut.clk)
        await FallingEdge(dut.clk)
        dut.rst.value = 0


async def run_kernel(dut, settings: Settings, inputs: dict[str, np.ndarray],
                     outputs: list[str], ce_probability: float = 0.8) -> dict[str, list[int]]:
    """Drive a clock-enabled kernel one input per enabled cycle, tagged on in_aux.

    Checks that every tag comes out exactly once, in order, LATENCY enabled cycles after it went
    in; returns the outputs per tag as unsigned ints.
    """
    await start(dut, has_reset=False)
    latency = int(dut.LATENCY.value.to_unsigned())
    n = len(next(iter(inputs.values())))
    handles = {name: getattr(dut, name) for name in inputs}
    widths = {name: len(h) for name, h in handles.items()}
    results: dict[str, list[int]] = {name: [] for name in outputs}
    entered_at: list[int] = []
    seen_at: list[int] = []
    enabled_edges = 0
    fed = 0
    while len(seen_at) < n:
        await FallingEdge(dut.clk)
        # the outputs now show the state after the last rising edge
        tag = _read(dut.out_aux)
        if tag is not None and tag == len(seen_at) + 1:
            seen_at.append(enabled_edges)
            for name in outputs:
                results[name].append(_read(getattr(dut, name)))
        enable = fed < n and settings.rng.random() < ce_probability or fed >= n
        dut.ce.value = int(enable)
        if enable and fed < n:
            for name, handle in handles.items():
                handle.value = int(inputs[name][fed]) & _mask(widths[name])
            dut.in_aux.value = fed + 1
            entered_at.append(enabled_edges + 1)
            fed += 1
        elif enable:
            dut.in_aux.value = 0
        if enable:
            enabled_edges += 1
        if enabled_edges > (n + latency) * 2 + 100:
            raise AssertionError(
                f"{len(seen_at)} of {n} tags came out after {enabled_edges} enabled cycles "
                f"(LATENCY {latency}); reproduce: {settings.repro}"
            )
    measured = np.array(seen_at) - np.array(entered_at) + 1
    if not np.all(measured == latency):
        bad = int(np.nonzero(measured != latency)[0][0])
        raise AssertionError(
            f"tag {bad + 1} took {measured[bad]} enabled cycles, LATENCY says {latency}; "
            f"reproduce: {settings.repro}"
        )
    dut._log.info("%d beats, LATENCY %d enabled cycles confirmed for every beat", n, latency)
    return results


def port_beats(port: Port, columns: dict[str, np.ndarray]) -> list[dict[str, int]]:
    """s_axis_* signal values of each beat of a port from its field columns."""
    words = port.pack(columns)
    return [dict(zip((f"s_axis_{bus}" for bus in words), beat, strict=True))
            for beat in zip(*words.values(), strict=True)]


def port_signals(port: Port) -> list[str]:
    return [f"m_axis_{bus}" for bus in port.widths]


def port_values(port: Port, beats: list[dict[str, int]]) -> dict[str, np.ndarray]:
    """Field columns of a port from the m_axis_* signal values of each beat."""
    return port.unpack({bus: [b[f"m_axis_{bus}"] for b in beats] for bus in port.widths})


def compare_port(settings: Settings, what: str, port: Port, expected: dict[str, np.ndarray],
                 actual: dict[str, np.ndarray], inputs: dict[str, np.ndarray],
                 extra: str = "") -> None:
    """fail_on_mismatch over every field of a port, named in the message."""
    fail_on_mismatch(settings, f"{what} {{{', '.join(port.names)}}}",
                     np.stack([np.asarray(expected[k], dtype=np.int64) for k in port.names], -1),
                     np.stack([actual[k] for k in port.names], -1), inputs, extra)


async def run_axis(dut, settings: Settings, beats: list[dict[str, int]], outputs: list[str],
                   valid_probability: float, ready_probability: float,
                   expected_outputs: int | None = None
                   ) -> tuple[list[dict[str, int]], list[int], list[int]]:
    """Stream beats (values of s_axis_* signals) through an AXI-Stream block with random valid
    gaps and random tready, holding each beat until its handshake. Returns the output beats
    (values of the m_axis_* signals named in outputs) and the cycle of each input and output
    handshake; expected_outputs defaults to one per beat. The caller has started the clock and
    reset the block."""
    expected_outputs = len(beats) if expected_outputs is None else expected_outputs
    out_beats: list[dict[str, int]] = []
    in_cycles: list[int] = []
    out_cycles: list[int] = []
    sent = 0
    offering = False
    cycle = 0
    limit = 50 * max(len(beats), expected_outputs) + 1000
    await FallingEdge(dut.clk)
    while len(out_beats) < expected_outputs or sent < len(beats):
        if not offering and sent < len(beats) and settings.rng.random() < valid_probability:
            for name, value in beats[sent].items():
                getattr(dut, name).value = value
            offering = True
        dut.s_axis_tvalid.value = int(offering)
        dut.m_axis_tready.value = int(settings.rng.random() < ready_probability)
        await ReadOnly()
        handshake = (dut.s_axis_tready.value, dut.m_axis_tvalid.value)
        if not all(value.is_resolvable for value in handshake):
            raise AssertionError(
                f"s_axis_tready={handshake[0]} m_axis_tvalid={handshake[1]} at cycle {cycle}: "
                f"a handshake signal is X or Z after reset; reproduce: {settings.repro}"
            )
        if offering and dut.s_axis_tready.value == 1:
            in_cycles.append(cycle)
            sent += 1
            offering = False
        if dut.m_axis_tvalid.value == 1 and dut.m_axis_tready.value == 1:
            out_beats.append({name: _read(getattr(dut, name)) for name in outputs})
            out_cycles.append(cycle)
        await FallingEdge(dut.clk)
        cycle += 1
        if cycle > limit:
            raise AssertionError(
                f"stalled: {sent} of {len(beats)} requests accepted, {len(out_beats)} responses "
                f"after {cycle} cycles (last request accepted at cycle "
                f"{in_cycles[-1] if in_cycles else None}, last response at cycle "
                f"{out_cycles[-1] if out_cycles else None}); reproduce: {settings.repro}"
            )
    return out_beats, in_cycles, out_cycles


async def check_handshake(dut, settings: Settings) -> None:
    """Every cycle's s_axis_tready and m_axis_tvalid of a block with the pipeline shell against
    its cycle model (dut/handshake_model.py), from the first reset on: a bubble, a lost cycle or
    a response that outlives a reset fails at the cycle it happens. Samples once the bench has
    driven the cycle's inputs (they hold until the rising edge); runs until cancelled."""
    if not settings.handshake_check:
        dut._log.warning("the handshake check is off (SAMPLER_HANDSHAKE_CHECK=0)")
        return
    tracker = HandshakeTracker(HandshakeModel(int(dut.LATENCY.value.to_unsigned()),
                                              int(dut.FIFO_DEPTH.value.to_unsigned())))
    cycle = 0
    while True:
        await FallingEdge(dut.clk)
        await ReadOnly()
        error = tracker.step(cycle, _read(dut.rst) == 1, _read(dut.s_axis_tvalid),
                             _read(dut.m_axis_tready), _read(dut.s_axis_tready),
                             _read(dut.m_axis_tvalid))
        if error:
            raise AssertionError(f"handshake at bench cycle {cycle}: {error}; reproduce: "
                                 f"{settings.repro}")
        cycle += 1


async def start_shell(dut, settings: Settings):
    """Start the clock and the handshake check, then reset: the check sees the reset edges.
    Returns the check's task (cancel it before driving between clock edges)."""
    task = cocotb.start_soon(check_handshake(dut, settings))
    await start(dut, has_reset=True)
    return task


async def check_reset_under_stall(dut, settings: Settings, beats: list[dict[str, int]],
                                  outputs: list[str]) -> list[dict[str, int]]:
    """Resets while the sink holds tready low, after part of a burst of beats was delivered
    (the datapath and the output FIFO hold beats): 1 to 4 cycles long with the source idle
    through the reset (AXI4-Stream), then one with a beat held on s_axis through the reset (the
    block must drop it), then two back to back. After each reset no response may leave until a fresh
    request (beats[k] after reset k), whose response must leave exactly LATENCY cycles after it
    was taken. Returns those responses, values of the signals named in outputs."""
    latency = int(dut.LATENCY.value.to_unsigned())
    rng = settings.rng
    resets = [(length, False, 0) for length in (1, 2, 3, 4)] + [(1, True, 0), (1, False, 1)]
    responses = []
    cycle = 0

    async def clock(what: str) -> None:
        nonlocal cycle
        await FallingEdge(dut.clk)
        cycle += 1
        if cycle > 100 * (len(resets) + latency) + 10 * len(beats):
            raise AssertionError(f"reset under stall: stuck while {what}; reproduce: "
                                 f"{settings.repro}")

    for reset_number, (length, valid_in_reset, gap_after) in enumerate(resets):
        delivered, offered = int(rng.integers(0, latency + 1)), 0
        stalled_for = 0
        await FallingEdge(dut.clk)
        while stalled_for < latency + 3:  # the datapath full and beats in the FIFO
            beat = beats[offered % len(beats)]
            for name, value in beat.items():
                getattr(dut, name).value = value
            dut.s_axis_tvalid.value = 1
            dut.m_axis_tready.value = int(delivered > 0)
            await ReadOnly()
            taken = dut.s_axis_tready.value == 1
            delivered -= int(dut.m_axis_tvalid.value == 1 and delivered > 0)
            stalled_for += int(delivered == 0)
            offered += int(taken)
            await clock("filling before a reset")
        dut.s_axis_tvalid.value = int(valid_in_reset)
        dut.rst.value = 1
        for _ in range(length):
            await clock("in reset")
        if gap_after:  # a second reset one cycle after the first
            dut.rst.value = 0
            for _ in range(gap_after):
                await clock("between back-to-back resets")
            dut.rst.value = 1
            await clock("in the second of back-to-back resets")
        dut.rst.value = 0
        dut.s_axis_tvalid.value = 0
        dut.m_axis_tready.value = 1
        for quiet in range(latency + 2):
            await ReadOnly()
            if dut.m_axis_tvalid.value != 0:
                raise AssertionError(
                    f"reset {reset_number} ({length} cycle(s), sink stalled through it, "
                    f"{'a beat held on s_axis' if valid_in_reset else 'source idle'} in reset): "
                    f"m_axis_tvalid high {quiet} cycle(s) after it with no request since, "
                    f"expected low: a response of a request from before the reset; reproduce: "
                    f"{settings.repro}")
            await clock("waiting after a reset")
        for name, value in beats[reset_number].items():
            getattr(dut, name).value = value
        dut.s_axis_tvalid.value = 1
        await ReadOnly()
        if dut.s_axis_tready.value != 1:
            raise AssertionError(f"s_axis_tready low {latency + 2} cycles after reset "
                                 f"{reset_number} with nothing inside; reproduce: "
                                 f"{settings.repro}")
        await clock("offering the first request after a reset")
        dut.s_axis_tvalid.value = 0
        waited = 1  # cycles since the edge that took the request
        await ReadOnly()
        while dut.m_axis_tvalid.value != 1 and waited <= latency:
            await clock("waiting for the first response after a reset")
            waited += 1
            await ReadOnly()
        if dut.m_axis_tvalid.value != 1 or waited != latency:
            raise AssertionError(
                f"the first request after reset {reset_number} answered after "
                f"{waited if dut.m_axis_tvalid.value == 1 else 'more than ' + str(latency)} "
                f"cycles, LATENCY says {latency}; reproduce: {settings.repro}")
        responses.append({name: _read(getattr(dut, name)) for name in outputs})
        await clock("taking the first response after a reset")
    dut._log.info("%d resets under a stalled sink: nothing from before them left, the next "
                  "request answered after LATENCY %d", len(resets), latency)
    return responses


def _operand_range(width: int, signed: bool) -> tuple[int, int]:
    return (-(1 << (width - 1)), (1 << (width - 1)) - 1) if signed else (0, (1 << width) - 1)


@cocotb.test()
async def pipelined_multiply(dut):
    """Every product exact, as Python integers (operands reach 36 bits, products 68): the
    operands' extremes and digit boundaries paired with each other, then random operands, under
    a random clock enable; the product of the operands entered MULTIPLY_LATENCY enabled cycles
    before."""
    settings = Settings()
    widths = [int(dut.A_WIDTH.value.to_signed()), int(dut.B_WIDTH.value.to_signed())]
    signs = [bool(int(dut.A_SIGNED.value.to_signed())), bool(int(dut.B_SIGNED.value.to_signed()))]
    latency = int(dut.LATENCY.value.to_signed())
    ranges = [_operand_range(w, s) for w, s in zip(widths, signs, strict=True)]
    corners = [sorted({low, low + 1, -1 if low < 0 else 1, 0, high - 1, high,
                       *[v for v in ((1 << 17) - 1, 1 << 17, (1 << 18) - 1, 1 << 18, -(1 << 17),
                                     -(1 << 18)) if low <= v <= high]})
               for low, high in ranges]
    pairs = [(a, b) for a in corners[0] for b in corners[1]]
    pairs += [(int(settings.rng.integers(ranges[0][0], ranges[0][1], endpoint=True)),
               int(settings.rng.integers(ranges[1][0], ranges[1][1], endpoint=True)))
              for _ in range(settings.count)]
    product_width = widths[0] + widths[1]
    await start(dut, has_reset=False)
    in_flight: list[tuple[int, int] | None] = [None] * (latency - 1)
    checked = 0
    fed = 0
    while checked < len(pairs):
        await FallingEdge(dut.clk)
        enable = settings.rng.random() < 0.8
        dut.ce.value = int(enable)
        if not enable:
            continue
        operands = pairs[fed] if fed < len(pairs) else (0, 0)
        dut.in_a.value = operands[0] & _mask(widths[0])
        dut.in_b.value = operands[1] & _mask(widths[1])
        fed += 1
        in_flight.append(operands)
        await RisingEdge(dut.clk)
        await ReadOnly()
        done = in_flight.pop(0)
        if done is None:
            continue
        expected = done[0] * done[1] & _mask(product_width)
        actual = _read(dut.out_product)
        if actual != expected:
            raise AssertionError(
                f"pipelined_multiply {widths[0]}{'s' if signs[0] else 'u'} x {widths[1]}"
                f"{'s' if signs[1] else 'u'} (SPLIT {int(dut.SPLIT.value.to_signed())}): "
                f"{done[0]} * {done[1]} expected {expected:#x}, got "
                f"{'X' if actual is None else hex(actual)} (pair {checked} of {len(pairs)}, "
                f"seed {settings.seed}); reproduce: {settings.repro}")
        checked += 1
    dut._log.info("%d products exact (%d corner pairs), LATENCY %d", checked,
                  len(corners[0]) * len(corners[1]), latency)


def _inv_sqrt_inputs(rng: np.random.Generator, n: int) -> np.ndarray:
    corners = np.array([0, 1, 2, 3, (1 << 29) - 1, 1 << 29, (1 << 31) - 1, (1 << 30) - 1, 1 << 30,
                        1 << 16, -1, -(1 << 31)], dtype=np.int64)
    random = rng.integers(1, 1 << 31, n, dtype=np.int64) >> rng.integers(0, 31, n)
    return stimulus.with_corners(corners, np.maximum(random, 1))


@cocotb.test()
async def fixed_inv_sqrt_newton(dut):
    settings = Settings()
    x = _inv_sqrt_inputs(settings.rng, settings.count)
    out = await run_kernel(dut, settings, {"in_x": x}, ["out_mant", "out_exp"])
    mant, exponent = model.inv_sqrt(x, settings.config)
    fail_on_mismatch(settings, "fixed_inv_sqrt_newton", np.stack([mant, exponent], -1),
                     np.stack([out["out_mant"], out["out_exp"]], -1), {"x": x})


def _norm3_inputs(rng: np.random.Generator, n: int, width: int) -> np.ndarray:
    limit = (1 << (width - 1)) - 1
    raw = rng.integers(-limit, limit, (n, 3), dtype=np.int64, endpoint=True)
    v = raw >> rng.integers(0, width - 1, (n, 1))  # magnitudes from one LSB to full scale
    # the output saturates to -(1 - 2^-31) from below it (-5 on an axis rounds to -2^31 - 2^13)
    # and from exactly -2^31 (the last three, one per component: about 3 in 10^5 vectors round
    # there, so random stimulus misses it; found by search over the model)
    corners = np.array([[0, 0, 0], [1, 0, 0], [0, -1, 0], [0, 0, 1], [limit, limit, limit],
                        [-limit - 1, 0, 0], [-limit - 1, -limit - 1, -limit - 1],
                        [1 << 7, -(1 << 7), 1 << 6], [3, 4, 0], [-5, 0, 0], [0, 0, -5],
                        [-1694685, 4, 6], [4, -2626565, -6], [7, -8, -393213]], dtype=np.int64)
    v[: len(corners)] = corners
    return v


@cocotb.test()
async def fixed_norm3(dut):
    settings = Settings()
    width = len(dut.in_x)
    v = _norm3_inputs(settings.rng, settings.count, width)
    out = await run_kernel(dut, settings, {"in_x": v[:, 0], "in_y": v[:, 1], "in_z": v[:, 2]},
                           ["out_x", "out_y", "out_z"])
    actual = np.stack([_field(out[k], 0, 32, signed=True) for k in ("out_x", "out_y", "out_z")], -1)
    fail_on_mismatch(settings, f"fixed_norm3 (IN_WIDTH {width})",
                     model.norm3(v, settings.config, in_width=width), actual, {"v": v})


@cocotb.test()
async def sincos_lut(dut):
    settings = Settings()
    u = stimulus.with_corners(stimulus.U_CORNERS, stimulus.random_u32(settings.rng, settings.count))
    out = await run_kernel(dut, settings, {"in_u": u}, ["out_cos", "out_sin"])
    expected = np.stack(model.sincos(u, settings.config), -1)
    actual = np.stack([_field(out[k], 0, 32, signed=True) for k in ("out_cos", "out_sin")], -1)
    fail_on_mismatch(settings, "sincos_lut", expected, actual, {"u": u})


@cocotb.test()
async def sobol(dut):
    settings = Settings()
    corners = np.array([0, 1, 2, 3, 5, 8, 13, 1000, 65535, 123456789, (1 << 32) - 1],
                       dtype=np.uint64)
    index = stimulus.with_corners(corners, stimulus.random_u32(settings.rng, settings.count))
    out = await run_kernel(dut, settings, {"in_index": index}, ["out_x0", "out_x1"])
    expected = np.stack([model.sobol(index, 0), model.sobol(index, 1)], -1).astype(np.int64)
    fail_on_mismatch(settings, "sobol", expected, np.stack([out["out_x0"], out["out_x1"]], -1),
                     {"index": index})


@cocotb.test()
async def nested_uniform_scramble(dut):
    settings = Settings()
    x = stimulus.with_corners(stimulus.U_CORNERS, stimulus.random_u32(settings.rng, settings.count))
    seed = stimulus.random_u32(settings.rng, len(x))
    seed[:4] = [0, 1, (1 << 32) - 1, 0xDEADBEEF]
    out = await run_kernel(dut, settings, {"in_x": x, "in_seed": seed}, ["out_x"])
    fail_on_mismatch(settings, "nested_uniform_scramble",
                     model.nested_uniform_scramble(x, seed).astype(np.int64),
                     np.array(out["out_x"], dtype=np.int64), {"x": x, "seed": seed})


@cocotb.test()
async def pixel_seed_hash(dut):
    settings = Settings()
    pixel = stimulus.with_corners(np.array([0, 1, (1 << 32) - 1], dtype=np.uint64),
                                  stimulus.random_u32(settings.rng, settings.count))
    names = ["out_seed_shuffle", "out_seed_u0", "out_seed_u1"]
    out = await run_kernel(dut, settings, {"in_pixel_id": pixel}, names)
    expected = np.stack(model.pixel_seeds(pixel), -1).astype(np.int64)
    fail_on_mismatch(settings, "pixel_seed_hash", expected,
                     np.stack([out[k] for k in names], -1), {"pixel_id": pixel})


async def check_ready_is_registered(dut, settings: Settings, beat: dict[str, int]) -> None:
    """s_axis_tready may not follow m_axis_tready within a cycle (the shell's credit is a
    register): with a response waiting at the output, flip m_axis_tready between clock edges
    and read s_axis_tready after each flip, first with one beat inside, then with two (one
    waiting in the FIFO). Each beat is offered with the sink ready and held until taken."""
    await FallingEdge(dut.clk)
    for inside in (1, 2):
        dut.m_axis_tready.value = 1
        for _ in range(inside):
            for name, value in beat.items():
                getattr(dut, name).value = value
            dut.s_axis_tvalid.value = 1
            for _ in range(100):
                await ReadOnly()
                taken = dut.s_axis_tready.value == 1
                await FallingEdge(dut.clk)
                if taken:
                    break
            else:
                raise AssertionError(f"a beat not taken within 100 cycles with the sink ready; "
                                     f"reproduce: {settings.repro}")
        dut.s_axis_tvalid.value = 0
        dut.m_axis_tready.value = 0
        for _ in range(1000):
            if dut.m_axis_tvalid.value == 1:
                break
            await FallingEdge(dut.clk)
        if dut.m_axis_tvalid.value != 1:
            raise AssertionError(f"no response within 1000 cycles; reproduce: {settings.repro}")
        readings = []
        for ready in (1, 0):
            dut.m_axis_tready.value = ready
            await Timer(1, unit="ns")
            readings.append(int(dut.s_axis_tready.value))
        if readings[0] != readings[1]:
            raise AssertionError(
                f"s_axis_tready followed m_axis_tready within a cycle (read {readings} for "
                f"m_axis_tready 1, 0 with {inside} beat(s) inside): a combinational path, "
                f"expected a registered tready; reproduce: {settings.repro}")
    dut._log.info("s_axis_tready is registered: it does not follow m_axis_tready in a cycle")


@cocotb.test()
async def axis_owen_scrambler(dut):
    settings = Settings()
    x = stimulus.with_corners(stimulus.U_CORNERS, stimulus.random_u32(settings.rng, settings.count))
    seed = stimulus.random_u32(settings.rng, len(x))
    last = settings.rng.random(len(x)) < 0.1
    request, response = ports.profile_ports(ports.OWEN_SCRAMBLER_PROFILE)
    beats = port_beats(request, {"x": x, "seed": seed, "last": last})
    signals = port_signals(response)
    handshake = await start_shell(dut, settings)
    out, _, _ = await run_axis(dut, settings, beats, signals, 0.7, 0.7)
    out += await check_reset_under_stall(dut, settings, beats, signals)
    req = _again({"x": x, "seed": seed, "last": last}, len(out))
    expected = {"x": model.nested_uniform_scramble(req["x"], req["seed"]).astype(np.int64),
                "last": req["last"].astype(np.int64)}
    compare_port(settings, "axis_owen_scrambler", response, expected,
                 port_values(response, out), req)
    handshake.cancel()
    await check_ready_is_registered(dut, settings, beats[0])


@cocotb.test()
async def axis_sobol(dut):
    settings = Settings()
    rng = settings.rng
    commands = [(0, 16), (5, 1), (7, 0), ((1 << 32) - 3, 6), (1000, 3)]
    total = sum(c for _, c in commands)
    while total < settings.count:
        start_index, count = int(rng.integers(0, 1 << 32)), int(rng.integers(1, 200))
        commands.append((start_index, count))
        total += count
    starts, counts = (np.array(column, dtype=np.uint64) for column in zip(*commands, strict=True))
    beats = port_beats(ports.SOBOL_REQUEST, {"start": starts, "count": counts})
    await start(dut, has_reset=True)
    out, _, _ = await run_axis(dut, settings, beats, port_signals(ports.SOBOL_RESPONSE), 0.8, 0.7,
                               expected_outputs=total)
    index = np.concatenate([(s + np.arange(c, dtype=np.uint64)) % (1 << 32)
                            for s, c in commands if c])
    gray = model.sobol_gray(index).astype(np.int64)
    expected = {"x0": gray[:, 0], "x1": gray[:, 1],
                "last": np.concatenate([np.arange(c) == c - 1 for _, c in commands if c])}
    compare_port(settings, "axis_sobol in Gray-code order", ports.SOBOL_RESPONSE, expected,
                 port_values(ports.SOBOL_RESPONSE, out), {"n": index})
    await _sobol_reset_mid_stream(dut, settings)
    await check_ready_is_registered(dut, settings, port_beats(
        ports.SOBOL_REQUEST, {"start": np.zeros(1), "count": np.ones(1)})[0])


async def _sobol_reset_mid_stream(dut, settings: Settings) -> None:
    """A reset of one cycle (the shortest; source idle, sink ready) while a stream is half sent
    and the next command waits in the input skid buffer ends both: no point leaves until a
    command after the reset, whose points start afresh. (A longer reset would hide a skid buffer
    that ignores it: by its second cycle the datapath is ready and takes the waiting command
    into its own reset.)"""

    async def command(start_index: int, count: int) -> None:
        beat = port_beats(ports.SOBOL_REQUEST, {"start": np.array([start_index], np.uint64),
                                                "count": np.array([count], np.uint64)})[0]
        for name, value in beat.items():
            getattr(dut, name).value = value
        dut.s_axis_tvalid.value = 1
        while True:  # s_axis_tready is a register: read before the edge that takes the beat
            taken = dut.s_axis_tready.value == 1
            await FallingEdge(dut.clk)
            if taken:
                break
        dut.s_axis_tvalid.value = 0

    await FallingEdge(dut.clk)
    dut.m_axis_tready.value = 1
    await command(0, 100)
    await command(200, 4)  # taken into the skid buffer: the stream holds the datapath
    for _ in range(10):
        await FallingEdge(dut.clk)
    if dut.s_axis_tready.value != 0:
        raise AssertionError(f"s_axis_tready high with a command waiting behind a 100-point "
                             f"stream, expected low (the skid buffer full); reproduce: "
                             f"{settings.repro}")
    dut.rst.value = 1
    await FallingEdge(dut.clk)
    dut.rst.value = 0
    for cycle in range(32):
        if dut.m_axis_tvalid.value != 0:
            raise AssertionError(f"m_axis_tvalid high {cycle} cycle(s) after a reset in the middle "
                                 f"of a 100-point stream with a command waiting, expected low "
                                 f"until the next command: a stream outlived the reset; "
                                 f"reproduce: {settings.repro}")
        await FallingEdge(dut.clk)
    await command(5, 3)
    points = []
    for _ in range(64):
        if dut.m_axis_tvalid.value == 1:
            points.append({"m_axis_tdata": int(dut.m_axis_tdata.value),
                           "m_axis_tlast": int(dut.m_axis_tlast.value)})
            if len(points) == 3:
                break
        await FallingEdge(dut.clk)
    gray = model.sobol_gray(np.arange(5, 8, dtype=np.uint64)).astype(np.int64)
    compare_port(settings, "axis_sobol's first command after a reset mid-stream",
                 ports.SOBOL_RESPONSE, {"x0": gray[:, 0], "x1": gray[:, 1],
                                        "last": np.array([0, 0, 1])},
                 port_values(ports.SOBOL_RESPONSE, points), {"n": np.arange(5, 8)})


def _angular_report(m_actual: np.ndarray, requests: dict[str, np.ndarray]) -> str:
    with np.errstate(all="ignore"):
        angle = accuracy.ggx_angle_error(requests["u0"], requests["u1"], requests["alpha"],
                                         requests["wi"], m_actual)
    return f"  worst angular error of the RTL against float64 caps: {np.nanmax(angle):.3e} rad"


@cocotb.test()
async def axis_ggx_vndf(dut):
    settings = Settings()
    req = stimulus.ggx_requests(settings.rng, settings.count)
    n = len(req["u0"])
    req["tag"] = np.arange(n, dtype=np.int64)
    req["last"] = settings.rng.random(n) < 0.05
    beats = port_beats(GGX_BLOCK.request, req)
    signals = port_signals(GGX_BLOCK.response)
    handshake = await start_shell(dut, settings)
    out, _, _ = await run_axis(dut, settings, beats, signals, 0.8, 0.6)
    out += await check_reset_under_stall(dut, settings, beats, signals)
    req = _again(req, len(out))
    actual = port_values(GGX_BLOCK.response, out)
    compare_port(settings, "axis_ggx_vndf", GGX_BLOCK.response,
                 GGX_BLOCK.expected(req, settings.config), actual, req,
                 _angular_report(actual["m"], req))
    handshake.cancel()
    await check_ready_is_registered(dut, settings, beats[0])


@cocotb.test()
async def axis_vndf_sampler(dut):
    settings = Settings()
    req = stimulus.sampler_requests(settings.rng, settings.count)
    n = len(req["sample_index"])
    req["last"] = settings.rng.random(n) < 0.05
    beats = port_beats(TOP.request, req)
    signals = port_signals(TOP.response)
    handshake = await start_shell(dut, settings)
    # first a gap-free stretch with tready high: LATENCY and II = 1
    burst = min(n, 256)
    out, in_cycles, out_cycles = await run_axis(dut, settings, beats[:burst], signals, 1.0, 1.0)
    latency = int(dut.LATENCY.value.to_unsigned())
    span = out_cycles[-1] - in_cycles[0] + 1
    if out_cycles[0] - in_cycles[0] != latency or span != burst + latency:
        raise AssertionError(
            f"axis_vndf_sampler: first response {out_cycles[0] - in_cycles[0]} cycles after the "
            f"first request (LATENCY {latency}); {burst} responses took {span} cycles, expected "
            f"{burst + latency} for II = 1; reproduce: {settings.repro}"
        )
    dut._log.info("LATENCY %d and II = 1 confirmed over %d back-to-back requests", latency, burst)
    rest, _, _ = await run_axis(dut, settings, beats[burst:], signals, 0.8, 0.6)
    out += rest + await check_reset_under_stall(dut, settings, beats, signals)
    req = _again(req, len(out))
    compare_port(settings, "axis_vndf_sampler", TOP.response,
                 TOP.expected(req, settings.config), port_values(TOP.response, out), req)
    handshake.cancel()
    await check_ready_is_registered(dut, settings, beats[0])


def _again(requests: dict[str, np.ndarray], n: int) -> dict[str, np.ndarray]:
    """The requests of a run whose n responses answer every request once, then the first ones
    again (the fresh requests after the resets of check_reset_under_stall)."""
    rows = np.arange(n) % len(next(iter(requests.values())))
    return {name: column[rows] for name, column in requests.items()}
