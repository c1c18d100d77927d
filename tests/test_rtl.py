"""RTL against the bit-exact model: every block of dut/rtl, on Verilator and Icarus, in each
configuration it depends on; 10^4 random beats plus corners per Verilator run, an eighth of
the random beats on Icarus (ICARUS_SHARE; see rtl_benches.py)."""

from __future__ import annotations

import json
import os
import re
from dataclasses import asdict, replace
from pathlib import Path

import pytest
from cocotb_tools.check_results import get_results

from sampler_uvm.dut.model import CONFIGS, NARROW_WIDTHS_CONFIG, PAPER_CONFIG
from sampler_uvm.env.runner import default_build_root
from sampler_uvm.flow import catalogue, toolchain

BUILD_ROOT = Path(os.environ.get("SAMPLER_BUILD_ROOT", "build")) / "rtl"
# the benches build where the environment does, so a top or a block both run is built once
# (60 s of Verilator for the top); each bench runs in its own folder under BUILD_ROOT
SHARED_BUILDS = default_build_root() / "builds"
KERNEL_AUX = {"AUX_WIDTH": 32}
RTL_CONFIGS = {**CONFIGS, "narrow_widths": NARROW_WIDTHS_CONFIG,
               "paper_guard": replace(PAPER_CONFIG, visible_guard=True)}
# Icarus, the second simulator, is there for four-state X and agreement with Verilator on the
# same corners and seed: it runs this share of the random beats (the corners all), since it
# simulates the top at about 190 cycles a second, 15x slower than Verilator
ICARUS_SHARE = 8

# (bench, toplevel, extra parameters, configurations that change it)
BLOCKS = [
    ("fixed_inv_sqrt_newton", "fixed_inv_sqrt_newton", KERNEL_AUX, ["paper", "narrow_widths"]),
    ("fixed_norm3", "fixed_norm3", {**KERNEL_AUX, "IN_WIDTH": 32}, ["paper"]),
    ("fixed_norm3", "fixed_norm3", {**KERNEL_AUX, "IN_WIDTH": 64}, ["paper"]),
    ("sincos_lut", "sincos_lut", KERNEL_AUX, ["paper", "high_precision"]),
    ("sobol", "sobol", KERNEL_AUX, ["paper"]),
    ("nested_uniform_scramble", "nested_uniform_scramble", KERNEL_AUX, ["paper"]),
    ("pixel_seed_hash", "pixel_seed_hash", KERNEL_AUX, ["paper"]),
    ("axis_owen_scrambler", "axis_owen_scrambler", {}, ["paper"]),
    ("axis_sobol", "axis_sobol", {}, ["paper"]),
    ("axis_ggx_vndf", "axis_ggx_vndf", {}, ["paper", "high_precision", "narrow_widths",
                                            "paper_guard"]),
    ("axis_vndf_sampler", "axis_vndf_sampler", {},
     ["paper", "high_precision", "signed_off", "advised"]),
]
# the top as ECP5 synthesis builds it, its multiplies on the MULT18X18D model: Verilator takes
# 300 s to build its 120 instances of bit-wide ports, so it runs in nox -s rtl, not the gate
# (which runs the model's own bench at three shapes)
ECP5_TOP = ("axis_vndf_sampler", "axis_vndf_sampler", {"MUL_SPLIT": 2}, "paper", "verilator")


def _case_id(bench, parameters, config_name, simulator) -> str:
    extra = "-".join(f"{k}{v}" for k, v in parameters.items() if k != "AUX_WIDTH")
    return "-".join(filter(None, [bench, extra, config_name, simulator]))


# every top and ggx_vndf datapath on Icarus is in nox -s rtl (each runs on Verilator in the
# gate): the tops take 44 to 100 s of the gate each on this machine, the datapaths 25 to 40 s,
# and the gate had reached 20 minutes. The gate's second simulator is the environment's: the
# paper top on Icarus under random traffic, a reset during traffic and the smoke test, against
# the reference model (tests/test_env.py), and the fault controls' Icarus runs
ICARUS_IN_NOX_ONLY = {"axis_vndf_sampler", "axis_ggx_vndf"}


def _cases():
    for simulator in toolchain.SIMULATORS:
        for bench, toplevel, parameters, configs in BLOCKS:
            for config_name in configs:
                slow = ([pytest.mark.slow] if simulator == "icarus"
                        and bench in ICARUS_IN_NOX_ONLY else [])
                yield pytest.param(bench, toplevel, parameters, config_name, simulator,
                                   id=_case_id(bench, parameters, config_name, simulator),
                                   marks=[pytest.mark.rtl, *slow])
    bench, _, parameters, config_name, simulator = ECP5_TOP
    yield pytest.param(*ECP5_TOP, id=_case_id(bench, parameters, config_name, simulator),
                       marks=[pytest.mark.rtl, pytest.mark.slow])


def _run_bench(bench: str, spec: toolchain.BuildSpec, build_root: Path, sampler_seed: int,
               sampler_count: int, repro: str, plusargs: list[str] | None = None,
               extra_env: dict[str, str] | None = None, log_name: str | None = None
               ) -> tuple[int, int, Path]:
    """Build spec and run its cocotb bench: (tests, failed, log file, named log_name or after
    the bench)."""
    runner, build_dir = toolchain.build(spec, SHARED_BUILDS)
    run_dir = toolchain.run_folder(build_dir, build_root / build_dir.name)
    log_file = run_dir / f"{log_name or bench}.log"
    try:
        results = runner.test(
            test_module="sampler_uvm.tests.rtl_benches",
            test_filter=rf"\.{bench}$",
            hdl_toplevel=spec.toplevel,
            build_dir=build_dir,
            test_dir=run_dir,
            extra_env={
                "SAMPLER_SEED": str(sampler_seed),
                "SAMPLER_COUNT": str(sampler_count),
                "SAMPLER_CONFIG": json.dumps(asdict(spec.config)),
                "SAMPLER_REPRO": repro,
                **(extra_env or {}),
            },
            log_file=log_file,
            plusargs=plusargs or [],
        )
        tests, failed = get_results(results)
    except SystemExit:  # the runner exits when a cocotb test fails; report its log instead
        tests, failed = 1, 1
    return tests, failed, log_file


@pytest.mark.parametrize("bench, toplevel, parameters, config_name, simulator", list(_cases()))
def test_block_matches_model(bench, toplevel, parameters, config_name, simulator, sampler_seed,
                             sampler_count, request):
    if simulator == "icarus" and not toolchain.icarus_available():
        pytest.skip(toolchain.ICARUS_INSTALL_HINT)
    config = RTL_CONFIGS[config_name]
    spec = toolchain.BuildSpec(toplevel, simulator, config, parameters,
                               optimised=sampler_count >= toolchain.OPTIMISED_FROM_SAMPLES)
    repro = (f"python -m pytest tests/test_rtl.py -k '{request.node.callspec.id}' "
             f"--sampler-seed {sampler_seed} --sampler-count {sampler_count}")
    share = ICARUS_SHARE if simulator == "icarus" else 1
    beats = sampler_count // share
    print(f"seed {sampler_seed}, {beats} random beats; reproduce: {repro}")
    tests, failed, log_file = _run_bench(bench, spec, BUILD_ROOT, sampler_seed, beats, repro)
    if tests != 1 or failed:
        log_tail = "\n".join(log_file.read_text().splitlines()[-80:])
        pytest.fail(f"{bench} on {simulator} ({config.name}): {failed} of {tests} cocotb tests "
                    f"failed; log {log_file}:\n{log_tail}\nreproduce: {repro}", pytrace=False)


# pipelined_multiply at the datapath's shapes: (A_WIDTH, B_WIDTH, A_SIGNED, B_SIGNED) of the
# narrow x wide products, Newton's y e (unsigned x signed, a digit boundary in the signed
# operand) and its last x q, the interpolation, the cap height. Every block's bench runs the
# 18 x 18 digits inferred (SPLIT 1) at all of them; here, four of them in that form on Verilator
# and the first and the last (two and four partial products) on Icarus, three on the
# MULT18X18D model (SPLIT 2: the digits' signs as the primitive's SIGNEDA/B, its 36-bit
# product extended) and two whole (DSP48E1)
MULTIPLY_SHAPES = {
    (1, "verilator"): [(25, 18, 1, 1), (24, 19, 0, 1), (33, 20, 1, 0), (32, 33, 0, 0)],
    (1, "icarus"): [(25, 18, 1, 1), (32, 33, 0, 0)],
    (2, "verilator"): [(24, 19, 0, 1), (33, 20, 1, 0), (32, 33, 0, 0)],
    (0, "verilator"): [(25, 18, 1, 1), (24, 34, 0, 0)],
}
# the random share beside the corner pairs (every operand's extremes and digit boundaries
# against each other), which are where a digit's sign or weight goes wrong
MULTIPLY_SHARE = 10


def _multiply_cases():
    for (split, simulator), shapes in MULTIPLY_SHAPES.items():
        for a_width, b_width, a_signed, b_signed in shapes:
            shape = f"{a_width}{'s' if a_signed else 'u'}x{b_width}{'s' if b_signed else 'u'}"
            yield pytest.param(
                {"A_WIDTH": a_width, "B_WIDTH": b_width, "A_SIGNED": a_signed,
                 "B_SIGNED": b_signed, "SPLIT": split}, simulator,
                id=f"{shape}-split{split}-{simulator}", marks=pytest.mark.rtl)


@pytest.mark.parametrize("parameters, simulator", list(_multiply_cases()))
def test_pipelined_multiply_exact(parameters, simulator, sampler_seed, sampler_count, request):
    if simulator == "icarus" and not toolchain.icarus_available():
        pytest.skip(toolchain.ICARUS_INSTALL_HINT)
    spec = toolchain.BuildSpec("pipelined_multiply", simulator, PAPER_CONFIG, parameters)
    repro = (f"python -m pytest tests/test_rtl.py -k '{request.node.callspec.id}' "
             f"--sampler-seed {sampler_seed} --sampler-count {sampler_count}")
    beats = sampler_count // MULTIPLY_SHARE
    print(f"seed {sampler_seed}, {beats} random products; reproduce: {repro}")
    tests, failed, log_file = _run_bench("pipelined_multiply", spec, BUILD_ROOT, sampler_seed,
                                         beats, repro)
    if tests != 1 or failed:
        log_tail = "\n".join(log_file.read_text().splitlines()[-40:])
        pytest.fail(f"pipelined_multiply {request.node.callspec.id}: {failed} of {tests} cocotb "
                    f"tests failed; log {log_file}:\n{log_tail}\nreproduce: {repro}",
                    pytrace=False)


# The block benches' own checks of the pipeline shell, each proven on a fault of the fault build
# (flow/catalogue.toml) of axis_owen_scrambler, the smallest block with the shell: name: (fault,
# what the bench log must say, whether the bench's cycle-model check of the handshake runs; off, the
# bench's other checks must see the fault alone). With it on, a stale valid bit after a reset is
# seen by both it and the reset check in the same cycle, whichever runs first reports it.
BENCH_PROOFS = {
    "registered_ready": ("combinational_ready",
                         r"s_axis_tready followed m_axis_tready within a cycle", False),
    "handshake_combinational_ready": ("combinational_ready",
                                      r"s_axis_tready low, the model says high", True),
    "handshake_bubble_after_stall": (
        "ready_extra_stall", r"s_axis_tready low, the model says high: a bubble \(\d+ of \d+ "
                             r"credits in use, \d+ cycle\(s\) after the stall", True),
    "reset_stale_valid": ("fifo_kept_through_reset",
                          r"with no request since, expected low: a response of a request from "
                          r"before the reset", False),
    "reset_beat_taken_in_reset": ("beat_taken_in_reset",
                                  r"a beat held on s_axis in reset\): m_axis_tvalid high", False),
    "handshake_beat_taken_in_reset": ("beat_taken_in_reset",
                                      r"s_axis_tready high, the model says low", True),
}


@pytest.mark.rtl
@pytest.mark.parametrize("proof", [pytest.param(proof, marks=pytest.mark.fault(fault))
                                   for proof, (fault, _, _) in BENCH_PROOFS.items()])
def test_bench_check_fires(proof, sampler_seed):
    """Each shell check of the block benches fails the bench on its fault, with its message."""
    fault, pattern, handshake_check = BENCH_PROOFS[proof]
    spec = toolchain.BuildSpec("axis_owen_scrambler", faults=True)
    tests, failed, log_file = _run_bench(
        "axis_owen_scrambler", spec, BUILD_ROOT / "faults", sampler_seed, 1000,
        f"python -m pytest tests/test_rtl.py -k 'test_bench_check_fires and {proof}' "
        f"--sampler-seed {sampler_seed}",
        catalogue.plusargs(fault), {"SAMPLER_HANDSHAKE_CHECK": str(int(handshake_check))},
        log_name=f"proof_{proof}")
    log = log_file.read_text()
    assert failed == 1, f"fault {fault} went unnoticed by the bench; log {log_file}"
    assert re.search(pattern, log), (f"fault {fault} failed the bench, but not with /{pattern}/; "
                                     f"log {log_file}")


def test_paper_config_is_the_rtl_default():
    """The Verilog parameter defaults are the paper's configuration the model defaults to."""
    text = (toolchain.RTL_DIR / "axis_vndf_sampler.v").read_text()
    for name, value in PAPER_CONFIG.parameters.items():
        assert f"parameter integer {name} = {value}" in text, name
