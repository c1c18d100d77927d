"""Rows carried over an RTL change only by proof (flow/carry.py): the equivalence check holds a
behaviour-keeping edit equivalent and refuses one that changes behaviour, and a row keeps its
key unless it was measured at the revision given."""

from __future__ import annotations

import shutil

import pytest

from sampler_uvm.flow import carry, formal, synth, toolchain

pytestmark = pytest.mark.skipif(bool(formal.missing_tools()), reason=formal.missing_tools()
                                or "the formal tools are installed")
SHELL = {"WIDTH": "65", "OUT_WIDTH": "33", "LATENCY": "13", "DEPTH": "16"}  # the scrambler's


GGX_VNDF = {"LUT_BITS": "10", "INTERP": "0", "NR_ITERS": "3", "MUL_WIDE": "25",
            "MUL_NARROW": "18", "CAP_WIDTH": "18", "MUL_SPLIT": "0", "AUX_WIDTH": "1"}  # paper
ZERO_VIEW = "wire error_q10 = invalid_q10 || (v_x_zero_q10 && v_y_zero_q10 && wi_z_zero_q10);"


def _edited(tmp_path, name, original, replacement, module="axis_pipeline_shell"):
    rtl = tmp_path / name
    shutil.copytree(toolchain.RTL_DIR, rtl)
    path = rtl / f"{module}.v"
    text = path.read_text()
    assert text.count(original) == 1
    path.write_text(text.replace(original, replacement))
    return rtl


@pytest.mark.parametrize("replacement, kept", [
    ("assign s_axis_tready = credit || (1'b0 && rst);", True),  # a constant-false term
    ("assign s_axis_tready = credit && m_axis_tready;", False),  # a combinational ready
])
def test_the_check_proves_only_what_keeps_the_design(tmp_path, replacement, kept):
    new = _edited(tmp_path, "new", "assign s_axis_tready = credit;", replacement)
    shown, detail = carry.prove("axis_pipeline_shell", SHELL, toolchain.RTL_DIR, new,
                                tmp_path / "work")
    assert shown is kept, detail


def test_a_row_not_measured_at_the_revision_stays_stale(tmp_path):
    block = next(b for b in synth._blocks() if b.name == "axis_pipeline_shell")
    judge = carry.Judge(toolchain.RTL_DIR, toolchain.RTL_DIR, tmp_path)
    row = {"key": "measured elsewhere"}
    assert carry.carry_row(row, block, judge) == "stale, and not measured at the revision given"
    assert row == {"key": "measured elsewhere"}
    current = {"key": block.cache_key()}
    assert carry.carry_row(current, block, judge) == "current"


@pytest.mark.parametrize("replacement, kept", [
    # the view's zero test as one register before: equal only by induction (the flags hold
    # under ce), which models every cell, across black boxes (ggx_vndf's multipliers, norm3s,
    # tables, delay lines)
    ("reg error_q10;\nalways @(posedge clk) if (ce) error_q10 <= invalid_q9 || (v_x_q9 == 0 "
     "&& v_y_q9 == 0 && wi_z_q9 == 0);", True),
    ("wire error_q10 = invalid_q10 || (v_x_zero_q10 && v_y_zero_q10);", False),  # wi_z ignored
])
def test_the_check_proves_an_edit_between_black_boxes(tmp_path, replacement, kept):
    old = _edited(tmp_path, "old", ZERO_VIEW, replacement, module="ggx_vndf")
    shown, detail = carry.prove("ggx_vndf", GGX_VNDF, old, toolchain.RTL_DIR, tmp_path / "work")
    assert shown is kept, detail
