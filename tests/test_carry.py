"""Rows carried over an RTL change only by proof (flow/carry.py): the equivalence check holds a
behaviour-keeping edit equivalent and refuses one that changes behaviour, and a row keeps its
key unless it was measured at the revision given."""

from __future__ import annotations

import contextlib
import json
import shutil
from types import SimpleNamespace

import pytest

from sampler_uvm.flow import carry, formal, synth, toolchain
from sampler_uvm.stats import carry as stats_carry
from sampler_uvm.stats import scenes, sweep

pytestmark = pytest.mark.skipif(bool(formal.missing_tools()), reason=formal.missing_tools()
                                or "the formal tools are installed")
SHELL = {"WIDTH": "65", "OUT_WIDTH": "33", "LATENCY": "13", "DEPTH": "16"}  # the scrambler's


GGX_VNDF = {"LUT_BITS": "10", "INTERP": "0", "NR_ITERS": "3", "MUL_WIDE": "25",
            "MUL_NARROW": "18", "CAP_WIDTH": "18", "MUL_SPLIT": "0", "AUX_WIDTH": "1"}  # paper
NORM3 = {"IN_WIDTH": "32", "NR_ITERS": "3", "MUL_WIDE": "25", "MUL_NARROW": "18",
         "LENGTH_WIDTH": "18", "MUL_SPLIT": "0", "AUX_WIDTH": "1"}  # the paper view's
SATURATED_DELAY = "delay_line #(.WIDTH(3 * IN_WIDTH), .DEPTH(2)) saturated_delay ("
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


@pytest.mark.parametrize("value, kept", [("0", True), ("1", False)])
def test_a_parameter_the_measured_rtl_lacks_carries_only_at_its_default(tmp_path, value, kept):
    """A parameter added with a default that elaborates the old design (VISIBLE_GUARD): the
    measured module is checked without it where the set gives it that default."""
    new = _edited(tmp_path, "new", "    parameter integer WIDTH = 64,",
                  "    parameter integer ADDED = 0,\n    parameter integer WIDTH = 64,")
    shown, detail = carry.prove("axis_pipeline_shell", {**SHELL, "ADDED": value},
                                toolchain.RTL_DIR, new, tmp_path / "work")
    assert shown is kept, detail
    if not kept:
        assert "ADDED = 1, which the measured RTL lacks, is not its default 0" in detail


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


@pytest.mark.parametrize("depth, kept", [(2, True), (3, False)])
def test_the_check_pairs_stage_registers_with_the_delay_line_that_replaces_them(
        tmp_path, depth, kept):
    """Before: the components copied by hand through two stages (x_q3, x_q4, ...); after: a
    delay line, inlined by the check and its registers paired bit by bit with the old ones. A
    line a stage too long is refused."""
    hand_copied = ("reg signed [IN_WIDTH-1:0] x_q3, y_q3, z_q3, x_q4_r, y_q4_r, z_q4_r;\n"
                   "always @(posedge clk) if (ce) begin\n"
                   "    {x_q3, y_q3, z_q3} <= {x_q2, y_q2, z_q2};\n"
                   "    {x_q4_r, y_q4_r, z_q4_r} <= {x_q3, y_q3, z_q3};\n"
                   "end\n"
                   "assign {x_q4, y_q4, z_q4} = {x_q4_r, y_q4_r, z_q4_r};\n")
    line = (SATURATED_DELAY + "\n    .clk(clk),\n    .ce(ce),\n    .in_data({z_q2, y_q2, x_q2}),"
            "\n    .out_data({z_q4, y_q4, x_q4})\n);\n")
    old = _edited(tmp_path, "old", line, hand_copied, module="fixed_norm3")
    new = _edited(tmp_path, "new", SATURATED_DELAY, SATURATED_DELAY.replace(
        ".DEPTH(2)", f".DEPTH({depth})"), module="fixed_norm3")
    shown, detail = carry.prove("fixed_norm3", NORM3, old, new, tmp_path / "work")
    assert shown is kept, detail


SATURATED_LOW_BIT = """        saturate_q31 = {rounded[31:1],
                        rounded[0] | (rounded[HALVES_WIDTH-1] && rounded[30:0] == 31'd0)};"""


@pytest.mark.parametrize("low_bit, kept", [
    (SATURATED_LOW_BIT, True),
    (SATURATED_LOW_BIT.replace("rounded[HALVES_WIDTH-1] && ", ""), False),  # and from above
])
def test_the_check_proves_a_test_moved_from_a_select_into_one_bit(tmp_path, low_bit, kept):
    """Before: -2^31 exactly sent the whole word to -ONE through the select; after: only its
    bit 0 sees the zero test (-ONE and -2^31 differ there alone). Structural pairing swept
    backwards would pair the two selects and assume their data equal; the check pairs muxes
    forwards only, so the edit is proven, and the same edit taking positive words too is
    refused."""
    before = ("    else if (rounded[HALVES_WIDTH-1]\n"
              "             && (!(&rounded[HALVES_WIDTH-2:31]) || rounded[30:0] == 31'd0))\n"
              "        saturate_q31 = -ONE;\n    else\n        saturate_q31 = rounded[31:0];")
    after = ("    else if (rounded[HALVES_WIDTH-1] && !(&rounded[HALVES_WIDTH-2:31]))\n"
             "        saturate_q31 = -ONE;\n    else\n" + SATURATED_LOW_BIT)
    old = _edited(tmp_path, "old", after, before, module="fixed_norm3")
    new = _edited(tmp_path, "new", SATURATED_LOW_BIT, low_bit, module="fixed_norm3")
    shown, detail = carry.prove("fixed_norm3", NORM3, old, new, tmp_path / "work")
    assert shown is kept, detail


def test_carrying_the_sweep_keeps_the_rows_another_run_writes_meanwhile(tmp_path, monkeypatch):
    """Each carried cost row goes back into the table on its own, under the table's lock, so a
    sweep or advice run writing the same file while the proofs run keeps its rows (a carry that
    wrote the whole table it had read lost five accuracy rows that way)."""
    table_file = tmp_path / "sweep_table.json"
    name = sweep.CONFIGS[0].name
    table_file.write_text(json.dumps({"cost": {name: {"key": "measured"}}, "accuracy": {}}))
    monkeypatch.setattr(sweep, "TABLE_FILE", table_file)

    def carried_while_another_run_writes(row, block, judge):
        sweep.store(("accuracy", "meanwhile"), {"key": "another run's"})
        row["key"] = "carried"
        return "carried"

    monkeypatch.setattr(carry, "carry_row", carried_while_another_run_writes)
    monkeypatch.setattr(carry, "rtl_at", lambda _: contextlib.nullcontext())
    monkeypatch.setattr(scenes, "shipped", lambda: [])
    stats_carry.carry_sweep(SimpleNamespace(old=tmp_path))
    table = json.loads(table_file.read_text())
    assert table["cost"][name] == {"key": "carried"}
    assert table["accuracy"]["meanwhile"] == {"key": "another run's"}
