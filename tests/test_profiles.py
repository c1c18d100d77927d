"""DUT profiles: the loader's checks, the references' conventions, this project's blocks through
the profile bench (no findings, and the findings a planted fault must give), and the paper's
RTL (../shared/third_party) with the specific defects the framework reports on it, so a change
in that RTL that fixes or adds one shows up here."""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np
import pytest

from sampler_uvm.dut import profile, roms
from sampler_uvm.env import profile_run
from sampler_uvm.flow import catalogue, formal, toolchain
from sampler_uvm.reports import profile_report
from sampler_uvm.stats import references

BUILD_ROOT = Path(os.environ.get("SAMPLER_BUILD_ROOT", "build")) / "profiles"
PAPER = pytest.mark.skipif(
    not (profile.third_party_root() / "fpga-ggx-sampler").is_dir(),
    reason=f"no {profile.third_party_root()}/fpga-ggx-sampler beside the clone: the paper's "
           f"RTL is not on this machine")
OURS = {path.stem: path for path in profile.profiles("ours")}
PAPER_FILES = {path.stem: path for path in profile.profiles("paper")}
SHIM = Path(__file__).with_name("data") / "profiles" / "held_beat_shim.toml"
UNKNOWN_SHIM = SHIM.with_name("unknown_shim.toml")


def _findings(verdict, defect_class: str) -> list:
    return [f for f in verdict.findings if f.defect_class == defect_class]


def test_our_profiles_load():
    for path in OURS.values():
        loaded = profile.load(path)
        assert loaded.sources.files and not loaded.sources.third_party, path
        assert loaded.check.reference in references.REFERENCES, path


@PAPER
def test_paper_profiles_load_with_their_patch_and_roms():
    loaded = {name: profile.load(path) for name, path in PAPER_FILES.items()}
    assert set(loaded) == {"axis_sobol", "axis_owen_scrambler", "axis_ggx_vndf",
                           "fixed_inv_sqrt_newton", "fixed_norm3", "ggx_trig_lut",
                           "paper_pipeline"}
    vndf = loaded["axis_ggx_vndf"]
    assert [p.path.name for p in vndf.sources.patches if "simulation" in p.flows] == [
        "axis_ggx_vndf-stray-identifier.patch"]
    assert [p.path.name for p in vndf.sources.patches if p.flows == ("synthesis",)] == [
        "ggx_trig_lut-plusargs-message.patch", "fixed_inv_sqrt_newton-plusargs-message.patch"]
    assert {r.name: r.use for r in vndf.sources.roms} == {"ggx_trig_rom.mem": "file",
                                                          "inv_sqrt_rom.mem": "table"}
    # the chained core reads the VNDF core's probes under its instance name
    assert [p.valid for p in loaded["paper_pipeline"].probes][0] == "vndf.u_norm_wi.out_valid"


@pytest.mark.parametrize("text, problem", [
    ("name = 1", "name: expected str"),
    ('name = "x"\ndescription = "d"\n[sources]\nrepository = "dut/rtl"\nfiles = ["nowhere.v"]',
     "sources.files:"),
    ('name = "x"\ndescription = "d"', "sources: missing"),
    ("name = [", "not TOML"),
])
def test_a_bad_profile_names_the_file_and_key(tmp_path: Path, text: str, problem: str):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(profile.ProfileError, match=re.escape(problem)) as raised:
        profile.load(path)
    assert str(path) in str(raised.value)


def test_an_unknown_number_format_is_named(tmp_path: Path):
    text = OURS["axis_owen_scrambler"].read_text().replace('format = "u32" }', 'format = "q9"}', 1)
    path = tmp_path / "unknown_format.toml"
    path.write_text(text.replace('repository = "dut/rtl"', f'repository = '
                                 f'"{profile.REPOSITORY / "dut" / "rtl"}"'))
    with pytest.raises(profile.ProfileError, match=r"input\.fields\[0\]\.format: unknown number "
                                                   r"format 'q9'"):
        profile.load(path)


@pytest.mark.parametrize("arguments, message", [
    (["--seed", "-1", str(OURS["axis_owen_scrambler"])], "--seed must be >= 0, got -1"),
    (["no/such/profile.toml"], "no such profile file"),
    (["--scale", "0", str(OURS["axis_owen_scrambler"])], "--scale must be in (0, 100]"),
])
def test_bad_arguments_exit_2_naming_the_problem(arguments, message, capsys):
    with pytest.raises(SystemExit) as raised:
        profile_run.main(arguments)
    assert raised.value.code == 2
    assert message in capsys.readouterr().err.splitlines()[-1]


@pytest.mark.parametrize("normal_axis", ["x", "y", "z"])
def test_axis_conventions_turn_the_normal_to_z_and_back(normal_axis: str):
    design = np.eye(3)[["xyz".index(normal_axis)]]
    assert np.array_equal(references.to_golden(design, normal_axis), [[0.0, 0.0, 1.0]])
    vectors = np.random.default_rng(1).normal(size=(5, 3))
    back = references.to_design(references.to_golden(vectors, normal_axis), normal_axis)
    assert np.array_equal(back, vectors)
    # a cyclic turn keeps the frame right-handed
    x, y = references.to_golden(np.eye(3)[:2], normal_axis)
    assert np.allclose(np.cross(x, y), references.to_golden(np.eye(3)[2:], normal_axis)[0])


def test_a_described_rom_is_the_formula_truncated():
    table = profile.RomTable("inv_sqrt", 256, 0.5, 0.25, 1e-6, 0.9999999, profile.FORMATS["q1.31"])
    words = [int(w, 16) for w in roms.table_image(table).split()]
    assert len(words) == 256
    assert words[255] == int(0.25 / np.sqrt(255.5 / 256) * 2**31)
    assert words[0] == int(0.9999999 * 2**31)  # saturated: 0.25 / sqrt(1/512) > 1
    changed = roms.table_image(table).split()
    changed[200] = "00000000"
    assert roms.image_differences(roms.table_image(table), "\n".join(changed)) == [200]


def _with_fault_sites(design: profile.DutProfile) -> profile.DutProfile:
    """The design as the fault build has it (flow/catalogue.toml), none chosen unless a
    plusarg says: one build for the clean run and the planted fault."""
    return profile.with_root(design, catalogue.fault_rtl(design.sources.root, BUILD_ROOT))


@pytest.mark.rtl
def test_our_scrambler_has_no_findings_through_its_profile():
    verdict = profile_run.judge(_with_fault_sites(profile.load(OURS["axis_owen_scrambler"])),
                                "verilator", 1, BUILD_ROOT, scale=0.25,
                                only=tuple(k for k in profile_run.RUN_KINDS
                                           if k is not profile_run.RunKind.FORMAL))
    assert not verdict.findings, [f.summary for f in verdict.findings]
    assert verdict.figures["latency"] == 15  # its LATENCY localparam (measurements/synthesis.json)
    assert verdict.figures["isolated within bound"] == 1.0
    if not formal.missing_tools():  # the AXI-Stream source rules hold 40 cycles from reset
        found, figure = profile_run.formal_protocol(profile.load(OURS["axis_owen_scrambler"]),
                                                    BUILD_ROOT)
        assert not found and figure.startswith("PASS"), figure


@pytest.mark.rtl
@pytest.mark.parametrize("fault, run, defect_class, words", [
    # the shell takes a beat with every credit spent: one waiting in its FIFO is overwritten
    ("ready_without_credit", "backpressure", "backpressure", "beats lost"),
    # the FIFO survives a reset: a response from before it leaves after it
    ("fifo_kept_through_reset", "reset", "reset", "beats stale"),
])
def test_a_planted_shell_fault_is_found_through_the_profile(fault: str, run: str,
                                                            defect_class: str, words: str):
    """The sequence and reset checks fire: this project's scrambler built with its fault
    sites, one of the shell's chosen; one at a time its results stay right."""
    faulty = _with_fault_sites(profile.load(OURS["axis_owen_scrambler"]))
    verdict = profile_run.judge(faulty, "verilator", 1, BUILD_ROOT, scale=0.25,
                                only=("latency", "isolated", run),
                                plusargs=tuple(catalogue.plusargs(fault)))
    found = _findings(verdict, defect_class)
    assert found and words in found[0].summary, [f.summary for f in verdict.findings]
    assert not _findings(verdict, "arithmetic")


@pytest.mark.rtl
def test_a_response_changed_while_stalled_is_found_through_the_profile():
    """The held-beat check fires: a test-only shim flips a stalled response's lowest bit."""
    shim = profile.load(SHIM)
    verdict = profile_run.judge(shim, "verilator", 1, BUILD_ROOT, scale=0.25,
                                only=("latency", "isolated", "backpressure"))
    held = _findings(verdict, "protocol")
    assert held and held[0].signal == "m_axis_tvalid", [f.summary for f in verdict.findings]
    assert held[0].measured["count"] > 50


@pytest.mark.rtl
@pytest.mark.skipif(not toolchain.icarus_available(), reason=toolchain.ICARUS_INSTALL_HINT)
def test_a_response_taken_with_unknown_bits_is_found_on_icarus():
    """The unknown-bits check fires: the shim's stalled response turns X, and Icarus, a
    four-state simulator, shows it when the sink takes it."""
    verdict = profile_run.judge(profile.load(UNKNOWN_SHIM), "icarus", 1, BUILD_ROOT,
                                scale=0.25, only=("latency", "isolated", "backpressure"))
    unknown = [f for f in _findings(verdict, "protocol") if "X or Z bits" in f.summary]
    assert unknown and unknown[0].measured["count"] > 10, [f.summary for f in verdict.findings]


@PAPER
@pytest.mark.rtl
def test_paper_sobol_dimension_one_table_is_wrong():
    verdict = profile_run.judge(profile.load(PAPER_FILES["axis_sobol"]), "verilator", 1,
                                BUILD_ROOT, scale=0.25)
    arithmetic = _findings(verdict, "arithmetic")[0]
    # points 1, 2, 3 agree with Joe-Kuo in Gray order; point 4 needs v_2 = 0xA0000000
    assert arithmetic.first_request == {"request": 3}
    assert arithmetic.measured["first failing"]["x1"] == {"expected": "0x60000000",
                                                          "seen": "0x0"}
    assert arithmetic.measured["first failing"]["x0"]["expected"] == "0x60000000"
    net = _findings(verdict, "distribution")[0]
    assert net.measured["first"] == {"m": 3, "a": 0, "block": 0}
    assert not _findings(verdict, "backpressure")  # it holds a point while the sink stalls


@PAPER
@pytest.mark.rtl
def test_paper_scrambler_is_exact_but_drops_beats_under_backpressure():
    verdict = profile_run.judge(profile.load(PAPER_FILES["axis_owen_scrambler"]), "verilator",
                                1, BUILD_ROOT, scale=0.25)
    assert not _findings(verdict, "arithmetic")  # Laine-Karras with its product seeds, exactly
    assert verdict.figures["latency"] == 10
    assert _findings(verdict, "protocol")[0].signal == "m00_axis_tvalid"
    if not formal.missing_tools():  # and formally: a stalled beat changes (the hold rule)
        proven = [f for f in _findings(verdict, "protocol") if "formally" in f.summary]
        assert proven and "payload == past_payload" in proven[0].measured["rule"]
        assert Path(proven[0].measured["trace"]).is_file()
    lost = _findings(verdict, "backpressure")[0]
    assert lost.measured["responses"] < lost.measured["requests"] == 250


@PAPER
@pytest.mark.rtl
def test_paper_inverse_square_root_misses_its_stated_error_and_ships_a_stale_rom():
    verdict = profile_run.judge(profile.load(PAPER_FILES["fixed_inv_sqrt_newton"]),
                                "verilator", 1, BUILD_ROOT, scale=0.5)
    rom = _findings(verdict, "build")[0]
    assert rom.measured["entries differing"] == 256 and rom.signal == "inv_sqrt_rom.mem"
    arithmetic = _findings(verdict, "arithmetic")[0]
    assert arithmetic.measured["bound"]["value"] == 1.5e-5
    assert 1.5e-5 < arithmetic.measured["max error"] < 1e-3


@PAPER
@pytest.mark.rtl
def test_paper_vndf_core_localised_stage_by_stage():
    verdict = profile_run.judge(profile.load(PAPER_FILES["axis_ggx_vndf"]), "verilator", 1,
                                BUILD_ROOT, scale=0.25, only=("latency", "isolated", "stream"))
    stages = {(f.stage, f.measured.get("offset"), f.measured.get("follows normal axis")): f
              for f in verdict.findings if f.stage}
    assert ("azimuth", 1, None) in stages  # u0 reaches the sin/cos table a cycle late
    cap = stages[("cap_height", 1, "z")]  # u1 too; and the cap is built about z, not y
    # 1 + ws_z overflows Q1.31 for a positive z: most of those requests fail, none of the rest
    assert cap.measured["fails when"] == "stretched_view.z > 0"
    assert cap.measured["beyond there"] > 0.85 and cap.measured["beyond elsewhere"] < 0.02
    alpha = [f for (stage, offset, _), f in stages.items()
             if stage == "unstretched_half_vector" and offset is not None and offset < -10]
    assert alpha and alpha[0].signal == "hell_x, hell_y, hell_z"  # alpha read live, no delay


@PAPER
@pytest.mark.rtl
def test_paper_integrated_core_fails_above_u0_one_half_in_its_last_stage():
    """Its last stage fails for u0 above one half; its outputs pulled back to the square are
    no net."""
    verdict = profile_run.judge(profile.load(PAPER_FILES["paper_pipeline"]), "verilator", 1,
                                BUILD_ROOT, scale=0.5, only=("isolated", "discrepancy"))
    # its pixel's samples pulled back are no net: zero vectors and points off the square
    pulled_back = [f for f in _findings(verdict, "distribution") if "pulled-back" in f.summary]
    assert pulled_back and pulled_back[0].measured["excess over reference"] > 100
    assert pulled_back[0].measured["zero-length"] > 0
    output = [f for f in verdict.findings if f.stage == "output"][0]
    assert "failures split at u0 = 0.5" in output.summary
    low, high = (output.measured["beyond bound per u bin"][f"u0 in {b}"]
                 for b in ("[0.0, 0.5)", "[0.51, 1.0)"))
    rate = [int(a) / int(b) for a, b in (low.split("/"), high.split("/"))]
    assert rate[1] > 0.95 and rate[0] < 0.7


@PAPER
@pytest.mark.rtl
def test_one_request_repeats_alone(capsys):
    """--request runs one isolated request: the smallest x the shrinker finds fails the stated
    1.5e-5, x = 0.5 meets it, an unknown role is exit 2."""
    design = str(PAPER_FILES["fixed_inv_sqrt_newton"])
    out = ["--out", str(BUILD_ROOT)]
    assert profile_run.main([design, "--request", "x=141173464", *out]) == 1
    assert '"verdict": "FAIL"' in capsys.readouterr().out
    assert profile_run.main([design, "--request", f"x={1 << 30}", *out]) == 0
    assert profile_run.main([design, "--request", "y=3", *out]) == 2
    assert "has no role y" in capsys.readouterr().err


def test_the_report_renders_verdicts_first_and_marks_stale_synthesis(tmp_path: Path):
    """The report renders what findings.json holds: the verdict first, one side-by-side row per
    profile, a synthesis row only while it is the profile's current build."""
    design = profile.load(OURS["axis_owen_scrambler"])
    finding = {"defect_class": "reset", "summary": "beats stale", "measured": {}, "command": "c",
               "first_request": None, "minimal_request": None, "stage": None, "signal": None}
    verdict = {"profile": design.name, "file": str(design.path), "simulator": "verilator",
               "seed": 1, "verdict": "FAIL", "patches": [], "runs": [],
               "figures": {"latency": 15, "isolated within bound": 1.0},
               "findings": [finding]}
    row = {"key": "0000000000", "xc7": {"DSP48E1": 0, "LUT": 809}, "ecp5": {"MULT18X18D": 0},
           "fmax_mhz": 173.2}
    page = profile_report.render([verdict], {design.name: row})
    assert page.index("Profiled designs: FAIL") < page.index("Side by side")
    assert "beats stale" in page and "stale (nox -s synth -- --profiles" in page
    current = {**row, "key": toolchain.profile_build_key(design, "synthesis", False)}
    assert "<td>809</td>" in profile_report.render([verdict], {design.name: current})


def _model_capture(design: profile.DutProfile, spec: profile_run.RunSpec, roles=None):
    """A capture whose responses are the reference's own answers to the run's stimulus (or to
    other roles): what a design bit-exact to it would give, without a simulator."""
    from types import SimpleNamespace

    from sampler_uvm.scoreboards import profile_checks

    stimulus = profile_run.stimulus(design, spec)
    n = spec.requests
    answers = profile_checks.expected_of(design, stimulus if roles is None else roles, n)
    return SimpleNamespace(record={"response_cycles": list(range(n)),
                                   "request_cycles": list(range(n))},
                           roles=stimulus, responses=answers.outputs)


def test_the_pulled_back_discrepancy_check_fires_on_a_quantised_azimuth():
    """The reference's own answers to pixels' Sobol samples pass (T^2 equal, p = 1); answers
    computed from u0 snapped to the centres of 64 bins (a coarse sin/cos table) are found."""
    from sampler_uvm.scoreboards import profile_checks

    design = profile.load(OURS["axis_ggx_vndf"])
    spec = profile_run.RunSpec("discrepancy", 16 * 256, 3, hold=("view", "alpha"),
                               corners=False, pixels=16)
    clean = _model_capture(design, spec)
    rng = np.random.default_rng(1)
    found, summary = profile_checks.check_discrepancy(design, clean, "cmd", 256, rng)
    assert not found and summary["p_value"] == 1.0 and summary["pixels"] == 16
    assert abs(summary["excess over ideal"]) < 0.1, summary
    snapped = dict(clean.roles, u0=(clean.roles["u0"] >> 26 << 26) + (1 << 25))
    found, summary = profile_checks.check_discrepancy(
        design, _model_capture(design, spec, snapped), "cmd", 256, rng)
    assert found and found[0].defect_class == "distribution", summary
    assert summary["excess over reference"] > 0.1 and summary["p_value"] < 0.01


def test_golden_figures_measure_angle_and_bias_whatever_the_check():
    """A bit-exact profile's responses are compared with the float64 golden too: the model's
    answers sit within the Q1.31 datapath's error of it, a vector turned by 0.01 rad does not."""
    from sampler_uvm.scoreboards import profile_checks

    design = profile.load(OURS["axis_ggx_vndf"])
    spec = profile_run.RunSpec("isolated", 2000, 5, corners=False)
    capture = _model_capture(design, spec)
    figures = profile_checks.golden_figures(design, capture)
    assert figures["angle vs golden max"] < 1e-2 and abs(figures["bias"]) < 1e-3, figures
    m = np.stack([capture.responses[f"m_{a}"] for a in "xyz"], axis=-1).astype(np.float64)
    turned = m @ np.array([[1, 0, 0], [0, np.cos(0.02), -np.sin(0.02)],
                           [0, np.sin(0.02), np.cos(0.02)]])
    capture.responses = {f"m_{a}": np.rint(turned[:, k]).astype(np.int64)
                         for k, a in enumerate("xyz")}
    assert profile_checks.golden_figures(design, capture)["angle vs golden median"] > 1e-2


def test_profile_coverage_counts_hits_and_failures_into_cocotb_coverage(tmp_path: Path):
    import xml.etree.ElementTree as ET

    from cocotb_coverage.coverage import coverage_db

    from sampler_uvm.coverage import profile_coverage

    u = np.array([0, 1 << 31, (1 << 31) + 5, int(0.515 * 2**32), (1 << 32) - 1], np.int64)
    failed = np.array([False, False, True, True, False])
    bins = profile_coverage.record("test.shim", "verilator", "u0", u, failed)
    assert bins["[0.5,0.51)"] == "2 (1 failed)" and bins["[0.51,0.52)"] == "1 (1 failed)"
    assert bins["[0.5-2^-10,0.5)"] == "0"
    point = coverage_db["profiles.test.shim.verilator.u0.boundary"]
    assert point.cover_percentage == 80.0  # four of its five bins hit
    _, xml_file = profile_coverage.export(tmp_path)
    names = {e.get("abs_name") for e in ET.parse(xml_file).iter()}
    assert "top.profiles.test.shim.verilator.u0.boundary_failed" in names


@PAPER
@pytest.mark.rtl
def test_a_vector_role_shrinks_toward_the_normal_and_its_command_fails():
    """fixed_norm3's first failing vector shrinks to one along z at the same length, which the
    design still normalises beyond its stated error; the command printed with it repeats the
    failure alone."""
    design = profile.load(PAPER_FILES["fixed_norm3"])
    verdict = profile_run.judge(design, "verilator", 1, BUILD_ROOT, scale=0.25,
                                only=("latency", "isolated"), shrinking=True)
    minimal = _findings(verdict, "arithmetic")[0].minimal_request
    assert minimal["v theta degrees"] == 0 and minimal["v"][:2] == [0, 0], minimal
    request = minimal["command"].split("--request ")[1].split()
    assert profile_run.main([str(PAPER_FILES["fixed_norm3"]), "--request", *request,
                             "--out", str(BUILD_ROOT)]) == 1


def test_a_role_maps_to_the_design_s_own_field_names(tmp_path: Path):
    """Ours call the view wi: its fields wi_x/y/z carry the reference's view role, and a role
    mapped to a name the design lacks is named with its key."""
    design = profile.load(OURS["axis_ggx_vndf"])
    assert design.name_of("view") == "wi" and design.role_of("wi") == "view"
    assert design.format_of("view").name == "q1.31" and design.format_of("u0").name == "uq0.32"
    roles = profile_run.stimulus(design, profile_run.RunSpec("isolated", 4, 1))
    columns = profile_run._columns(design, roles)
    assert {"wi_x", "wi_y", "wi_z", "u0", "u1", "alpha"} <= set(columns)
    assert np.array_equal(columns["wi_y"], roles["view"][:, 1])
    text = OURS["axis_ggx_vndf"].read_text().replace('roles = { view = "wi" }',
                                                      'roles = { view = "omega" }')
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace('repository = "dut/rtl"',
                                f'repository = "{profile.REPOSITORY / "dut/rtl"}"'))
    with pytest.raises(profile.ProfileError, match=r"check\.roles\.view: 'omega' is no input"):
        profile.load(bad)


def test_the_distribution_check_counts_impossible_samples_exactly():
    """A run's half-vectors behind the view or below the horizon are counted one by one (a
    chi-square cell with no density can hold visible ones too): the reference's own answers have
    none; the same answers with three turned to face away from the view have three."""
    from sampler_uvm.scoreboards import profile_checks

    design = profile.load(OURS["axis_ggx_vndf"])
    spec = profile_run.RunSpec("distribution", 4096, 3, hold=("view", "alpha"), corners=False)
    clean = _model_capture(design, spec)
    _, summary = profile_checks.check_distribution(design, clean, "cmd")
    assert (summary["behind_view"], summary["below_horizon"]) == (0, 0), summary
    turned = {name: np.array(values, copy=True) for name, values in clean.responses.items()}
    for name in ("m_x", "m_y", "m_z"):
        turned[name][:3] = -turned[name][:3]
    faulty = type(clean)(record=clean.record, roles=clean.roles, responses=turned)
    _, summary = profile_checks.check_distribution(design, faulty, "cmd")
    assert summary["behind_view"] == 3, summary


def test_the_order_check_finds_a_stale_a_swapped_and_an_invented_response():
    """check_order (a replay's payload check) on hand-made records of a pass-through: requests
    0-3 before a reset at cycle 10, 4-5 after it, answered in order, passes; a response after
    the reset carrying request 3's payload (stale), two swapped, and one response more than
    the requests since the start are each found."""
    from types import SimpleNamespace

    from sampler_uvm.scoreboards import profile_checks

    design = profile.load(profile.PROFILE_DIR / "replays" / "axis_skid_buffer.toml")
    x = np.arange(100, 106, dtype=np.int64)
    handshake = [[int(cycle in (10, 11)), 1, 1, 1, 1] for cycle in range(20)]

    def capture(answered: list[int], cycles: list[int]):
        record = {"handshake": handshake, "request_indices": list(range(6)),
                  "request_cycles": [2, 3, 4, 5, 13, 14], "response_cycles": cycles}
        return SimpleNamespace(record=record, roles={"x": x},
                               responses={"x": x[np.asarray(answered)]})

    clean = capture([0, 1, 2, 3, 4, 5], [3, 4, 5, 6, 14, 15])
    assert profile_checks.check_order(design, clean, "cmd", "hand-made") == []
    stale = profile_checks.check_order(design, capture([0, 1, 2, 3, 3, 4],
                                                       [3, 4, 5, 6, 12, 14]), "cmd", "hand-made")
    assert stale and "request 4" in stale[0].summary, stale
    swapped = profile_checks.check_order(design, capture([1, 0, 2, 3], [3, 4, 5, 6]), "cmd",
                                         "hand-made")
    assert swapped and swapped[0].summary.startswith("2 of 4 responses"), swapped
    invented = profile_checks.check_order(design, capture([0, 1, 2, 3, 3], [1, 3, 4, 5, 6]),
                                          "cmd", "hand-made")
    assert invented and "5 responses to 4 requests taken since the start" in invented[0].summary
