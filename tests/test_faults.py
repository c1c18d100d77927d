"""Proof that the environment's checkers fire: each test builds a copy of the RTL with one
deliberate fault (in its own build folder, never in dut/rtl) and asserts that the environment
fails with the message that names the fault."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest

from sampler_uvm.dut import toolchain
from sampler_uvm.dut.run_config import EnvConfig, Profile
from sampler_uvm.env.runner import default_build_root, run_env_test

FAULT_ROOT = default_build_root() / "faults"

# name: (file, original text, faulty text, environment test, expected message as a regex)
FAULTS = {
    # the paper's u > 0.51 failure: u1 (Q0.32) sign-extended as if it were Q1.31
    "u_read_as_signed": (
        "ggx_vndf.v",
        "wire [32:0] one_minus_u1 = 33'h1_0000_0000 - {1'b0, u1_ws};",
        "wire [32:0] one_minus_u1 = 33'h1_0000_0000 - {u1_ws[31], u1_ws};",
        "RandomTest", r"differs from the model[^\n]*\n[^\n]*u1=\d+ \(0\.[5-9]"),
    # alpha and wi reach the GGX core one cycle after their sample
    "shim_one_cycle_late": (
        "axis_vndf_sampler.v",
        "    .in_alpha(request_u[REQUEST_TUSER_LSB + REQ_ALPHA_LSB +: 32]),\n"
        "    .in_wi_x(request_u[REQUEST_TUSER_LSB + REQ_WI_X_LSB +: 32]),\n"
        "    .in_wi_y(request_u[REQUEST_TUSER_LSB + REQ_WI_Y_LSB +: 32]),\n"
        "    .in_wi_z(request_u[REQUEST_TUSER_LSB + REQ_WI_Z_LSB +: 32]),",
        "    .in_alpha(late_sideband[31:0]),\n    .in_wi_x(late_sideband[63:32]),\n"
        "    .in_wi_y(late_sideband[95:64]),\n    .in_wi_z(late_sideband[127:96]),",
        "RandomTest", r"sideband shim off by -1 cycles"),
    # the input skid buffer always ready, so a request arriving while it holds one overwrites it
    "beat_dropped_under_backpressure": (
        "axis_skid_buffer.v",
        "assign s_axis_tready = !skid_valid;",
        "assign s_axis_tready = 1'b1;",
        "RandomTest", r"1 beat\(s\) lost"),
    # tvalid toggles while the sink stalls; the pipeline still holds (its enable sees the true
    # valid), so no beat is lost and only the protocol checker can see it
    "tvalid_dropped_before_handshake": (
        "axis_vndf_sampler.v",
        "    .out_valid(m_axis_tvalid)\n);",
        "    .out_valid(held_valid)\n);\nreg flicker;\n"
        "always @(posedge clk) flicker <= rst ? 1'b0 : !flicker;\n"
        "assign m_axis_tvalid = held_valid && (m_axis_tready || flicker);",
        "RandomTest", r"tvalid dropped before its handshake"),
}
TRUE_VALID_ENABLE = ("wire ce = !m_axis_tvalid || m_axis_tready;",
                     "wire held_valid;\nwire ce = !held_valid || m_axis_tready;")
LATE_SIDEBAND = ("wire signed [31:0] m_x, m_y, m_z;\nwire error;\nwire [64:0] ids_last;",
                 "wire signed [31:0] m_x, m_y, m_z;\nwire error;\nwire [64:0] ids_last;\n"
                 "reg [127:0] late_sideband;\n"
                 "always @(posedge clk) if (ce) late_sideband <= request_u[REQUEST_TUSER_LSB +: "
                 "128];")


def faulty_rtl(name: str) -> Path:
    """A copy of dut/rtl with the named fault applied; fails if the original text is gone."""
    file, original, faulty, _, _ = FAULTS[name]
    rtl_dir = FAULT_ROOT / name / "rtl"
    if rtl_dir.exists():
        shutil.rmtree(rtl_dir)
    shutil.copytree(toolchain.RTL_DIR, rtl_dir)
    path = rtl_dir / file
    text = path.read_text()
    extra = {"shim_one_cycle_late": [LATE_SIDEBAND],
             "tvalid_dropped_before_handshake": [TRUE_VALID_ENABLE]}
    edits = [(original, faulty)] + extra.get(name, [])
    for old, new in edits:
        assert text.count(old) == 1, f"fault {name}: the RTL no longer contains {old!r}"
        text = text.replace(old, new)
    path.write_text(text)
    return rtl_dir


@pytest.mark.rtl
@pytest.mark.parametrize("name", list(FAULTS))
def test_environment_catches_fault(name, sampler_seed):
    _, _, _, test, message = FAULTS[name]
    config = EnvConfig(seed=sampler_seed, count=1500,
                       source=Profile(kind="random", probability=0.2),
                       sink=Profile(kind="random", probability=0.4),
                       repro=f"python -m pytest tests/test_faults.py -k {name} "
                             f"--sampler-seed {sampler_seed}")
    result = run_env_test(test, config, FAULT_ROOT / name, run_name="run",
                          rtl_dir=faulty_rtl(name))
    assert not result.passed, f"fault {name} went unnoticed; log {result.run_dir / 'sim.log'}"
    assert re.search(message, result.log), (
        f"fault {name} failed the run but without {message!r}; log tail:\n{result.tail()}")
