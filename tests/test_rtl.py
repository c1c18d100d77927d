"""RTL against the bit-exact model: every block of dut/rtl, on Verilator and Icarus, in each
configuration it depends on; >= 10^4 random beats plus corners per run (see rtl_benches.py)."""

from __future__ import annotations

import json
import os
from dataclasses import asdict
from pathlib import Path

import pytest
from cocotb_tools.check_results import get_results

from sampler_uvm.dut import faults, toolchain
from sampler_uvm.dut.model import CONFIGS, NARROW_WIDTHS_CONFIG, PAPER_CONFIG

BUILD_ROOT = Path(os.environ.get("SAMPLER_BUILD_ROOT", "build")) / "rtl"
KERNEL_AUX = {"AUX_WIDTH": 32}
RTL_CONFIGS = {**CONFIGS, "narrow_widths": NARROW_WIDTHS_CONFIG}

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
    ("axis_ggx_vndf", "axis_ggx_vndf", {}, ["paper", "high_precision", "narrow_widths"]),
    ("axis_vndf_sampler", "axis_vndf_sampler", {}, ["paper", "high_precision"]),
]


def _cases():
    for simulator in toolchain.SIMULATORS:
        for bench, toplevel, parameters, configs in BLOCKS:
            for config_name in configs:
                extra = "-".join(f"{k}{v}" for k, v in parameters.items() if k != "AUX_WIDTH")
                case_id = "-".join(filter(None, [bench, extra, config_name, simulator]))
                yield pytest.param(bench, toplevel, parameters, config_name, simulator,
                                   id=case_id, marks=pytest.mark.rtl)


def _run_bench(bench: str, spec: toolchain.BuildSpec, build_root: Path, sampler_seed: int,
               sampler_count: int, repro: str, plusargs: list[str] | None = None
               ) -> tuple[int, int, Path]:
    """Build spec and run its cocotb bench: (tests, failed, log file)."""
    runner, build_dir = toolchain.build(spec, build_root)
    log_file = build_dir / f"{bench}.log"
    try:
        results = runner.test(
            test_module="sampler_uvm.tests.rtl_benches",
            test_filter=rf"\.{bench}$",
            hdl_toplevel=spec.toplevel,
            build_dir=build_dir,
            test_dir=build_dir,
            extra_env={
                "SAMPLER_SEED": str(sampler_seed),
                "SAMPLER_COUNT": str(sampler_count),
                "SAMPLER_CONFIG": json.dumps(asdict(spec.config)),
                "SAMPLER_REPRO": repro,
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
    spec = toolchain.BuildSpec(toplevel, simulator, config, parameters)
    repro = (f"python -m pytest tests/test_rtl.py -k '{request.node.callspec.id}' "
             f"--sampler-seed {sampler_seed} --sampler-count {sampler_count}")
    print(f"seed {sampler_seed}; reproduce: {repro}")
    tests, failed, log_file = _run_bench(bench, spec, BUILD_ROOT, sampler_seed, sampler_count,
                                         repro)
    if tests != 1 or failed:
        log_tail = "\n".join(log_file.read_text().splitlines()[-80:])
        pytest.fail(f"{bench} on {simulator} ({config.name}): {failed} of {tests} cocotb tests "
                    f"failed; log {log_file}:\n{log_tail}\nreproduce: {repro}", pytrace=False)


@pytest.mark.rtl
def test_registered_ready_check_fires(sampler_seed):
    """The benches' registered-tready check, proven on a skid buffer whose s_axis_tready is
    gated by m_axis_tready (the combinational path every block had before the buffer): the
    fault build (dut/faults.py) with that fault chosen."""
    spec = toolchain.BuildSpec("axis_owen_scrambler", defines=(faults.DEFINE,))
    tests, failed, log_file = _run_bench("axis_owen_scrambler", spec, BUILD_ROOT / "faults",
                                         sampler_seed, 1000,
                                         "python -m pytest tests/test_rtl.py -k fires",
                                         faults.plusargs("combinational_ready"))
    assert failed == 1, f"the combinational tready went unnoticed; log {log_file}"
    assert "s_axis_tready followed m_axis_tready within a cycle" in log_file.read_text()


def test_paper_config_is_the_rtl_default():
    """The Verilog parameter defaults are the paper's configuration the model defaults to."""
    text = (toolchain.RTL_DIR / "axis_vndf_sampler.v").read_text()
    for name, value in PAPER_CONFIG.parameters.items():
        assert f"parameter integer {name} = {value}" in text, name
