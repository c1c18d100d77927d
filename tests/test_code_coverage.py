"""Code coverage (flow/code_coverage.py): Verilator's points merged over runs as
verilator_coverage merges them (hits summed per point), figures per RTL module whatever its
parameterisation, and a real coverage build's run writing them."""

from __future__ import annotations

import pytest

from sampler_uvm.flow import code_coverage, toolchain


def _point(module: str, kind: str, line: int, detail: str, hits: int, folder: str = "/rtl") -> str:
    fields = {"f": f"{folder}/{module.split('__')[0]}.v", "l": str(line), "t": kind,
              "page": f"v_{kind}/{module}", "o": detail, "h": f"top.{module}"}
    return "C '" + "".join(f"\x01{k}\x02{v}" for k, v in fields.items()) + f"' {hits}\n"


def _dat(path, *points: str):
    path.write_text("# SystemC::Coverage-3\n" + "".join(points))
    return path


def test_runs_merge_by_summing_each_points_hits(tmp_path):
    first = _dat(tmp_path / "a.dat", _point("m__W2", "line", 10, "block", 0),
                 _point("m__W2", "line", 11, "block", 3), _point("m__W4", "line", 10, "block", 0),
                 _point("m__W2", "toggle", 5, "x:0->1", 0))
    second = _dat(tmp_path / "b.dat", _point("m__W2", "line", 10, "block", 2),
                  _point("m__W2", "line", 11, "block", 1), _point("m__W4", "line", 10, "block", 0),
                  _point("m__W2", "toggle", 5, "x:0->1", 0))
    merged = code_coverage.merged_hits([first, second])
    assert sorted(hits for *_, hits in merged.values()) == [0, 0, 2, 4]
    (module,) = code_coverage.by_module([first, second]).values()  # m__W2 and m__W4 are m
    assert module.points == {"line": 3, "toggle": 1}
    assert module.hit == {"line": 2, "toggle": 0}
    assert module.uncovered_lines == ["m.v:10"]  # m__W4's line 10, never hit in either run
    alone = code_coverage.by_module([first])["m"]
    assert alone.hit["line"] == 1 and alone.uncovered_lines == ["m.v:10"]


def test_a_point_is_one_point_whichever_build_folder_named_its_file(tmp_path):
    """A build names its sources relative to its own folder (toolchain.SOURCES_FILE): builds at
    different depths name the same file differently, and their points still merge."""
    near = _dat(tmp_path / "a.dat", _point("m", "line", 10, "block", 0, "../../rtl"))
    deep = _dat(tmp_path / "b.dat", _point("m", "line", 10, "block", 2, "../../../../rtl"))
    assert list(code_coverage.merged_hits([near, deep]).values()) == [("line", "m", "m.v:10", 2)]


def test_missing_or_empty_coverage_is_exit_2(tmp_path, capsys):
    assert code_coverage.main([str(tmp_path / "none.dat")]) == 2
    assert "no such file" in capsys.readouterr().err
    assert code_coverage.main([str(_dat(tmp_path / "empty.dat"))]) == 2
    assert "no line or toggle point" in capsys.readouterr().err


def test_icarus_has_no_code_coverage(tmp_path):
    if not toolchain.icarus_available():
        pytest.skip(toolchain.ICARUS_INSTALL_HINT)
    spec = toolchain.BuildSpec("axis_ggx_vndf", "icarus", code_coverage=True)
    with pytest.raises(ValueError, match="functional coverage only"):
        toolchain.build(spec, tmp_path)


@pytest.mark.rtl
def test_a_coverage_build_run_writes_its_points(sampler_seed):
    """The Owen scrambler's bench on a coverage build (a small block: a build of seconds)."""
    from sampler_uvm.tests.test_rtl import BUILD_ROOT, _run_bench

    spec = toolchain.BuildSpec("axis_owen_scrambler", code_coverage=True)
    repro = f"python -m pytest tests/test_code_coverage.py --sampler-seed {sampler_seed}"
    tests, failed, log_file = _run_bench("axis_owen_scrambler", spec, BUILD_ROOT / "coverage",
                                         sampler_seed, 500, repro)
    assert (tests, failed) == (1, 0), f"the bench failed; log {log_file}"
    modules = code_coverage.by_module([log_file.parent / code_coverage.DAT_FILE])
    assert {"axis_owen_scrambler", "axis_pipeline_shell", "nested_uniform_scramble"} \
        <= set(modules), set(modules)
    for name, module in modules.items():
        assert 0 < module.hit["toggle"] <= module.points["toggle"], name
    assert modules["axis_pipeline_shell"].hit["line"] > 0
