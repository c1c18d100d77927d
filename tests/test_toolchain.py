"""The design closure that keys the synthesis cache: a block's figures depend on its own modules
and headers, so an edit elsewhere in the RTL keeps its committed row."""

import shutil

from sampler_uvm.dut import synth, toolchain


def test_design_sources_are_the_modules_inside_and_their_headers():
    names = {p.name for p in toolchain.design_sources("axis_owen_scrambler")}
    assert {"axis_owen_scrambler.v", "axis_pipeline_shell.v",
            "nested_uniform_scramble.v", "constant_multiply.v", "sampler_latency.vh",
            "sampler_faults.vh"} <= names, names
    assert "ggx_vndf.v" not in names and "sobol.v" not in names, names
    top = {p.name for p in toolchain.design_sources("axis_vndf_sampler")}
    every_module = {p.name for p in toolchain.rtl_sources()} - {"axis_ggx_vndf.v",
                                                                 "axis_owen_scrambler.v",
                                                                 "axis_sobol.v",
                                                                 "axis_skid_buffer.v"}
    assert every_module <= top, every_module - top


def test_an_edit_outside_a_block_keeps_its_key_and_one_inside_changes_it(tmp_path, monkeypatch):
    """The key is the design as synthesis reads it: an edit to another module, a comment or a
    fault build's macro keeps it; a declaration in a header the block includes changes it."""
    rtl = tmp_path / "rtl"
    shutil.copytree(toolchain.RTL_DIR, rtl)
    monkeypatch.setattr(toolchain, "RTL_DIR", rtl)
    block = next(b for b in synth._blocks() if b.name == "ggx_vndf_paper")
    before = block.cache_key()
    with (rtl / "sobol.v").open("a") as f:
        f.write("module an_edit_outside_ggx_vndf; endmodule\n")
    assert block.cache_key() == before
    with (rtl / "sampler_latency.vh").open("a") as f:
        f.write("// a comment in a header ggx_vndf includes\n")
    for name in ("sampler_faults.vh", "ggx_vndf.v"):  # a fault renamed where it is defined and used
        path = rtl / name
        path.write_text(path.read_text().replace("FAULT_U_READ_AS_SIGNED", "FAULT_RENAMED"))
    assert block.cache_key() == before
    with (rtl / "sampler_latency.vh").open("a") as f:
        f.write("localparam integer AN_EDIT = 1;\n")
    assert block.cache_key() != before
