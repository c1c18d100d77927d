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


def _edited(tmp_path, name, original, replacement):
    rtl = tmp_path / name
    shutil.copytree(toolchain.RTL_DIR, rtl)
    path = rtl / "axis_pipeline_shell.v"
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
