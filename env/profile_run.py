"""Runs of a profiled design: build it, draw a stimulus, simulate it on the profile bench, and
hand the record to the checks.

    python -m sampler_uvm.env.profile_run profiles/paper/axis_sobol.toml --seed 1

A design is judged in runs of its own kind (RUN_KINDS): isolated requests for latency and
arithmetic (nothing else in flight, so no alignment error can reach them), a back-to-back
stream for stage bisection, back-to-back requests with one side input varying for alignment,
random valid gaps, random backpressure, a reset with requests in flight, and a long run at one
view and roughness for the VNDF chi-square. Each run folder holds run.json, stimulus.npz and
capture.json, and the command that repeats it; --request runs one request alone, --shrink
looks for a minimal failing one.
"""

from __future__ import annotations

import dataclasses
import json
import shlex
import sys
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path

import numpy as np
from cocotb_tools.check_results import get_results

from sampler_uvm.dut import fixed_point
from sampler_uvm.dut.profile import DutProfile
from sampler_uvm.env.profile_bench import RUN_VARIABLE
from sampler_uvm.flow import toolchain
from sampler_uvm.stats import references

TEST_MODULE = "sampler_uvm.env.profile_bench"


class RunKind(StrEnum):
    """The kinds of run a design is judged in, in the order judge() makes them."""

    LATENCY = "latency"
    ISOLATED = "isolated"
    STREAM = "stream"
    ALIGNMENT = "alignment"
    GAPS = "gaps"
    BACKPRESSURE = "backpressure"
    RESET = "reset"
    DISTRIBUTION = "distribution"
    DISCREPANCY = "discrepancy"
    FORMAL = "formal"  # the AXI-Stream source rules checked from reset by SymbiYosys
    REQUEST = "request"  # one isolated request (--request, shrinking): not one of judge()'s
    REPLAY = "replay"  # a proof's counterexample, cycle by cycle: not one of judge()'s either


RUN_KINDS = tuple(kind for kind in RunKind if kind not in (RunKind.REQUEST, RunKind.REPLAY))


@dataclass(frozen=True)
class RunSpec:
    """One simulation of a profile: its stimulus and how the bench paces it."""

    kind: RunKind
    requests: int  # requests driven, or responses taken from a free-running source
    seed: int
    gap: float = 0.0  # chance of no request in a cycle
    spacing: int = 0  # > 0: exactly this many idle cycles after each request (isolated)
    stall: float = 0.0  # chance the sink refuses a cycle
    hold: tuple[str, ...] = ()  # roles held at request 0's value (fields or side inputs)
    probes: bool = False
    corners: bool = True  # the reference's corner requests first (False: a statistical run)
    reset_at: int = -1  # a reset in the middle of traffic from this cycle (-1: none)
    drain: int = 400  # the run ends after this many cycles with nothing taken or answered
    pixels: int = 0  # > 0: that many pixels' scrambled Sobol samples, pixel after pixel
    # a directed run: (rst, tvalid, tready) of each cycle (a proof's counterexample)
    schedule: tuple[tuple[bool, bool, bool], ...] = ()
    handshake: bool = False  # record every cycle's handshake (the cycle model's check)

    @property
    def name(self) -> str:
        held = "-hold-" + "+".join(self.hold) if self.hold else ""
        return f"{self.kind}{held}-seed{self.seed}"


@dataclass
class Capture:
    """A finished run: its stimulus (roles, raw), the bench's record and the response fields."""

    spec: RunSpec
    run_dir: Path
    roles: dict[str, np.ndarray]
    record: dict
    responses: dict[str, np.ndarray]  # output field -> raw codes, in response order
    command: str


def stimulus(profile: DutProfile, spec: RunSpec) -> dict[str, np.ndarray]:
    """The roles of every request of a run: drawn by the reference, then the roles the run
    holds, and the side inputs sampled once per run, at request 0's value."""
    reference = references.REFERENCES[profile.check.reference]
    rng = np.random.default_rng([spec.seed, len(spec.kind)])
    roles = references.draw(reference, {**profile.check.parameters, "corners": spec.corners},
                            profile.normal_axis, rng, spec.requests)
    if spec.pixels:
        roles = references.per_pixel(roles, rng.integers(0, 1 << 32, spec.pixels),
                                     spec.requests // spec.pixels)
    constant = {profile.role_of(side.name) for side in profile.side_inputs
                if side.sampled == "constant"}
    for role in set(spec.hold) | constant:
        if role in roles:
            roles[role] = np.repeat(roles[role][:1], len(roles[role]), axis=0)
    return roles


def _columns(profile: DutProfile, roles: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Field and side-input columns from roles, under the design's names (a vector role spreads
    over its name_x/_y/_z fields)."""
    columns: dict[str, np.ndarray] = {}
    names = set(profile.input.port.names) | {s.name for s in profile.side_inputs}
    for role, values in roles.items():
        name = profile.name_of(role)
        if name in names:
            columns[name] = values
        elif values.ndim == 2:
            columns.update({f"{name}_{axis}": values[:, k] for k, axis in enumerate("xyz")
                            if f"{name}_{axis}" in names})
    for side in profile.side_inputs:
        if side.name not in columns:
            columns[side.name] = np.zeros((1, len(side.pins)) if len(side.pins) > 1 else 1,
                                          dtype=np.int64)
    return columns


def shown_path(path: Path) -> str:
    """A path as a command line names it: relative to the working folder when inside it."""
    try:
        return str(path.relative_to(Path.cwd()))
    except ValueError:
        return str(path)


def repro_command(profile: DutProfile, spec: RunSpec, simulator: str) -> str:
    return shlex.join(["python", "-m", "sampler_uvm.env.profile_run", shown_path(profile.path),
                       "--simulator", simulator, "--seed", str(spec.seed), "--only", spec.kind])


def simulate(profile: DutProfile, spec: RunSpec, simulator: str, build_root: Path,
             waves: bool = False, plusargs: tuple[str, ...] = (),
             roles: dict[str, np.ndarray] | None = None) -> Capture:
    """Build (once per build key) and run one RunSpec (its stimulus drawn, or the roles given);
    the record comes back as a Capture."""
    build_root = build_root.resolve()  # the simulator runs in the run folder
    runner, build_dir = toolchain.build_profile(profile, simulator, build_root / "builds",
                                                waves)
    run_dir = toolchain.run_folder(build_dir, build_root / "runs" / profile.name / simulator
                                   / spec.name)
    roles = stimulus(profile, spec) if roles is None else roles
    columns = _columns(profile, roles)
    np.savez(run_dir / "stimulus.npz", **columns)  # type: ignore[arg-type]
    run = {"profile": str(profile.path), "stimulus": str(run_dir / "stimulus.npz"),
           "capture": str(run_dir / "capture.json"), "seed": spec.seed, "gap": spec.gap,
           "spacing": spec.spacing, "stall": spec.stall, "probes": spec.probes,
           "reset_at": spec.reset_at, "drain": spec.drain,
           "schedule": [list(row) for row in spec.schedule], "handshake": spec.handshake,
           "responses": spec.requests if profile.input.kind == "none" else 0,
           "max_cycles": 40 * spec.requests * max(1, spec.spacing) + 20_000}
    (run_dir / "run.json").write_text(json.dumps(run, indent=1))
    command = repro_command(profile, spec, simulator)
    (run_dir / "command.txt").write_text(command + "\n")
    results = runner.test(test_module=TEST_MODULE, test_filter=r"\bprofile_run$",
                          hdl_toplevel=profile.sources.top, build_dir=build_dir,
                          test_dir=run_dir, extra_env={RUN_VARIABLE: str(run_dir / "run.json")},
                          waves=waves, log_file=run_dir / "sim.log", plusargs=list(plusargs))
    tests, failed = get_results(results)
    if tests != 1 or failed:
        raise RuntimeError(f"{profile.name}: the bench itself failed in {run_dir} (sim.log)\n"
                           f"reproduce: {command}")
    record = json.loads((run_dir / "capture.json").read_text())
    words = {bus: [int(v, 16) if v is not None else 0 for v in values]
             for bus, values in record["responses"].items()}
    responses = profile.output.port.unpack(words) if record["response_cycles"] else {
        name: np.zeros(0, np.int64) for name in profile.output.port.names}
    return Capture(spec, run_dir, roles, record, responses, command)


LATENCY_PROBE_SPACING = 1000  # idle cycles around each latency request: longer than any LATENCY
DISTRIBUTION_SAMPLES = 1 << 14
# the pulled-back discrepancy run: pixels of 256 samples (T^2 spreads by a few percent over
# pixels there, so a few dozen see a shift of a few percent)
DISCREPANCY_PIXELS, DISCREPANCY_SAMPLES = 32, 256
DEFAULT_OUT = Path("build/profiles")


@dataclass
class Verdict:
    """What the runs of one profile on one simulator found."""

    profile: DutProfile
    simulator: str
    seed: int
    findings: list
    figures: dict
    runs: list[dict]

    def to_json(self) -> dict:
        return {"profile": self.profile.name, "file": shown_path(self.profile.path),
                "simulator": self.simulator, "seed": self.seed,
                "verdict": "PASS" if not self.findings else "FAIL",
                "patches": [{"file": p.path.name, "reason": p.reason, "flows": list(p.flows)}
                            for p in self.profile.sources.patches],
                "figures": self.figures, "runs": self.runs,
                "findings": [f.to_json() for f in self.findings]}


def judge(profile: DutProfile, simulator: str, seed: int, build_root: Path, scale: float = 1.0,
          only: tuple[RunKind, ...] = RUN_KINDS, progress=print,
          plusargs: tuple[str, ...] = (), shrinking: bool = False) -> Verdict:
    """Every run kind of `only` on one simulator, each checked (scoreboards/profile_checks)."""
    from sampler_uvm.scoreboards import profile_checks as checks

    def size(n: int) -> int:
        return max(16, int(n * scale))

    findings: list = []
    figures: dict = {}
    runs: list[dict] = []
    reference = references.REFERENCES[profile.check.reference]

    def run(spec: RunSpec) -> Capture:
        # a run drains for twice the latency: a response may wait that long behind stalls
        spec = dataclasses.replace(spec, drain=max(spec.drain, 2 * (latency or 0) + 100))
        progress(f"{profile.name} [{simulator}] {spec.name}: {spec.requests} requests")
        capture = simulate(profile, spec, simulator, build_root, plusargs=plusargs)
        runs.append({"run": spec.name, "cycles": capture.record["cycles"],
                     "requests": len(capture.record["request_cycles"]),
                     "responses": len(capture.record["response_cycles"]),
                     "folder": str(capture.run_dir), "command": capture.command})
        findings.extend(checks.check_unknown(profile, capture, capture.command))
        return capture

    findings += checks.check_roms(profile, repro_command(
        profile, RunSpec(RunKind.ISOLATED, 0, seed), simulator))
    free_running = profile.input.kind == "none"
    latency = profile.latency
    if not free_running and (RunKind.LATENCY in only or latency is None):
        capture = run(RunSpec(RunKind.LATENCY, 8, seed, spacing=LATENCY_PROBE_SPACING))
        found, latency = checks.check_latency(profile, capture, capture.command)
        findings += found
    spacing = (latency or 0) + 4
    isolated_pass = 1.0
    if RunKind.ISOLATED in only:
        capture = run(RunSpec(RunKind.ISOLATED, size(4096 if free_running else 1000), seed,
                              spacing=0 if free_running else spacing, probes=True))
        if free_running:
            found, latency = checks.check_latency(profile, capture, capture.command)
            findings += found
        found = checks.check_arithmetic(profile, capture, capture.command, latency)
        findings += found
        arithmetic = [f for f in found if f.defect_class is checks.DefectClass.ARITHMETIC]
        if shrinking and arithmetic and not free_running and not plusargs:
            arithmetic[0].minimal_request = shrink(profile, arithmetic[0], simulator,
                                                   build_root, seed, latency or 0, progress)
        if arithmetic:
            measured = arithmetic[0].measured
            isolated_pass = 1.0 - measured["failing count"] / measured["responses"]
        figures["isolated within bound"] = isolated_pass
        figures.update(checks.error_figures(profile, capture))
        figures.update(checks.golden_figures(profile, capture))
        figures["u boundary coverage"] = u_boundary_coverage(profile, simulator, capture)
    figures["latency"] = latency
    if RunKind.STREAM in only and not free_running and profile.side_inputs:
        # back to back: a stage whose delay line is off by a cycle takes another request's value
        capture = run(RunSpec(RunKind.STREAM, size(2000), seed, probes=True))
        findings += checks.check_arithmetic(profile, capture, capture.command, latency)
    if RunKind.ALIGNMENT in only:
        for side in profile.side_inputs:
            role = profile.role_of(side.name)
            if side.sampled == "with_beat" and role in reference.roles:
                others = tuple(profile.role_of(s.name) for s in profile.side_inputs
                               if s is not side)
                capture = run(RunSpec(RunKind.ALIGNMENT, size(600), seed, hold=others))
                findings += checks.check_alignment(profile, capture, role,
                                                   min(latency or 0, 64), capture.command)
    for kind, gap, stall in ((RunKind.GAPS, 0.5, 0.0), (RunKind.BACKPRESSURE, 0.0, 0.5)):
        if kind in only and (kind is RunKind.GAPS and not free_running
                             or kind is RunKind.BACKPRESSURE and profile.output.has_ready):
            capture = run(RunSpec(kind, size(1000), seed, gap=gap, stall=stall,
                                  hold=profile.side_roles))
            findings += checks.check_sequence(profile, capture, isolated_pass, capture.command)
    if RunKind.RESET in only:
        # back-to-back requests, reset while the pipeline is full and (where the design holds
        # its beats: a design that drops them has its finding already) the sink stalls
        holds = profile.output.has_ready and not any(
            f.defect_class in (checks.DefectClass.BACKPRESSURE, checks.DefectClass.PROTOCOL)
            for f in findings)
        requests = size(600)
        capture = run(RunSpec(RunKind.RESET, requests, seed, stall=0.25 if holds else 0.0,
                              hold=profile.side_roles,
                              reset_at=requests // 2))  # half the requests taken, more to come
        findings += checks.check_reset(profile, capture, isolated_pass, capture.command)
    if RunKind.DISTRIBUTION in only and reference.vector_output:
        # one view and roughness, however the design takes them
        capture = run(RunSpec(RunKind.DISTRIBUTION, size(DISTRIBUTION_SAMPLES), seed,
                              hold=("view", "alpha"), corners=False))
        found, figures["chi-square"] = checks.check_distribution(profile, capture,
                                                                 capture.command)
        findings += found
    if RunKind.DISCREPANCY in only and reference.vector_output:
        pixels = max(4, int(DISCREPANCY_PIXELS * scale))
        # a free-running source's blocks start at the next multiple of the pixel's samples
        extra = DISCREPANCY_SAMPLES if free_running else 0
        capture = run(RunSpec(RunKind.DISCREPANCY, pixels * DISCREPANCY_SAMPLES + extra, seed,
                              hold=("view", "alpha"), corners=False, pixels=pixels))
        found, figures["pulled-back discrepancy"] = checks.check_discrepancy(
            profile, capture, capture.command, DISCREPANCY_SAMPLES,
            np.random.default_rng([seed, 2]))
        findings += found
    if RunKind.FORMAL in only and simulator == profile.sources.simulators[0]:
        # no simulator in it: once per profile, with its first simulator's verdict
        found, figures["formal"] = formal_protocol(profile, build_root, progress)
        findings += found
    return Verdict(profile, simulator, seed, distinct(findings), figures, runs)


def replay(profile: DutProfile, schedule: tuple[tuple[bool, bool, bool], ...], simulator: str,
           build_root: Path, command: str, seed: int = 1) -> tuple[list, Capture]:
    """A proof's counterexample (its inputs' rst, tvalid, tready per cycle) replayed on the
    design through the profile bench, and judged by the environment's checks: the design's
    handshake cycle model, every response held while the sink stalls, no X or Z taken, and the
    responses after each reset answering the requests taken after it, in order."""
    from sampler_uvm.scoreboards import profile_checks as checks

    offered = sum(valid for _, valid, _ in schedule)
    spec = RunSpec(RunKind.REPLAY, max(1, offered), seed, schedule=schedule, handshake=True)
    capture = simulate(profile, spec, simulator, build_root)
    how = f"a proof's counterexample of {len(schedule)} cycles"
    findings = [*checks.check_handshake_model(profile, capture, command),
                *checks.check_unknown(profile, capture, command),
                *checks.check_held(profile, capture, command, how),
                *checks.check_order(profile, capture, command, how)]
    return findings, capture


def replay_design(mutant):
    """A curated mutant's `replay` profile and the proof whose counterexample replays on it;
    ValueError where the profile stands for the proof's formal top (its replay_top) at other
    parameters than the proof's: the replay would not be of the proven block."""
    from sampler_uvm.dut.profile import PROFILE_DIR, load
    from sampler_uvm.flow import formal

    design = load(PROFILE_DIR / mutant.replay)
    proof = formal.replay_proof(mutant, design.sources.top)
    if design.sources.top == proof.replay_top:
        differing = {name: (value, design.parameters.get(name))
                     for name, value in proof.parameters.items()
                     if design.parameters.get(name) != value}
        if differing:
            raise ValueError(f"{mutant.replay}: parameters (proof {proof.name}, profile) "
                             f"{differing}: the replay is not the proven block")
    return design, proof


def replay_mutant(mutant, out: Path) -> tuple[list, list, int]:
    """A curated mutant's proof counterexample (flow/formal.py) replayed on its `replay`
    profile's design built with the mutant, and on the design as it is, on the first of the
    profile's simulators installed: (the findings on the mutant, the findings on the design, the
    cycles replayed). The environment agrees with the proof when the first has a finding and the
    second none."""
    from sampler_uvm.dut.profile import with_root
    from sampler_uvm.flow import formal

    design, proof = replay_design(mutant)
    simulator = next((name for name in design.sources.simulators
                      if name != "icarus" or toolchain.icarus_available()), None)
    if simulator is None:
        raise RuntimeError(f"{mutant.replay}: none of its simulators "
                           f"{design.sources.simulators} is installed "
                           f"({toolchain.ICARUS_INSTALL_HINT})")
    result, rtl = formal.observable_counterexample(mutant, out, proof)
    if result.trace is None:
        raise RuntimeError(f"{mutant.name}: no counterexample at the ports within "
                           f"{proof.replay_depth} cycles of {proof.name} ({result.status} "
                           f"{result.detail}); its proof: python -m sampler_uvm.flow.formal "
                           f"--mutants {mutant.name}")
    schedule = formal.schedule_of(result.trace, proof.schedule_inputs)
    command = (f"python -m pytest tests/test_formal.py -k "
               f"'replayed and {mutant.name}'")
    mutated = with_root(design, rtl)
    found, _ = replay(mutated, schedule, simulator, out / "replay" / mutant.name, command)
    clean, _ = replay(design, schedule, simulator, out / "replay" / "design", command)
    return found, clean, len(schedule)


def formal_protocol(profile: DutProfile, build_root: Path, progress=print) -> tuple[list, str]:
    """The profile's AXI-Stream source rules checked by SymbiYosys from reset (flow/formal.py):
    a failure is a protocol finding with its counterexample trace; a design the formal front end
    cannot read, or tools not installed, is said in the figure, not taken for a verdict."""
    from sampler_uvm.flow import formal
    from sampler_uvm.scoreboards import profile_checks as checks

    command = shlex.join(["python", "-m", "sampler_uvm.env.profile_run", shown_path(profile.path),
                          "--only", RunKind.FORMAL])
    missing = formal.missing_tools()
    if missing:
        return [], f"not run: {', '.join(missing)} missing ({formal.INSTALL_HINT})"
    progress(f"{profile.name} formal: the AXI-Stream source rules, {formal.PROFILE_DEPTH} "
             f"cycles from reset")
    result = formal.profile_protocol(profile, build_root / "formal")
    figure = f"{result.status} in {result.seconds:.0f} s (bounded, {result.depth} cycles)"
    if result.status is not formal.Status.FAIL or result.trace is None:
        return [], figure + (f": {result.detail}" if result.detail else "")
    rule = formal.failed_rule(result)
    return [checks.Finding(profile.name, checks.DefectClass.PROTOCOL,
                           f"formally, within {result.depth} cycles of reset: {rule}; "
                           f"counterexample {shown_path(result.trace)}",
                           {"rule": rule, "trace": str(result.trace), "depth": result.depth},
                           command, signal=profile.output.signals["tvalid"])], figure


def u_boundary_coverage(profile: DutProfile, simulator: str, capture: Capture
                        ) -> dict[str, dict[str, str]]:
    """Each u role's hits of the environment's u bins in a run, counted into the coverage
    database (coverage/profile_coverage.py) with the hits whose response failed its check; the
    boundary bins as 'hits (failed)', '0' for a bin never hit."""
    from sampler_uvm.coverage import profile_coverage
    from sampler_uvm.scoreboards import profile_checks as checks

    n = len(capture.record["response_cycles"])
    if profile.input.kind != "none":
        n = min(n, len(capture.record["request_cycles"]))
    if n == 0:
        return {}
    expected = checks.expected_of(profile, capture.roles, n)
    error, limit = checks.errors(profile, expected, capture.responses, n)
    u: dict[str, np.ndarray] = {role: np.asarray(capture.roles[role][:n], dtype=np.int64)
                                for role in ("u0", "u1") if role in capture.roles}
    u = u or {role: (values[:n] * 2.0**32).astype(np.int64)
              for role, values in expected.derived.items()}
    return {role: profile_coverage.record(profile.name, simulator, role, values, error > limit)
            for role, values in u.items()}


def distinct(findings: list) -> list:
    """One finding per defect: a stage's defect seen in two runs is kept from the first."""
    seen, out = set(), []
    for finding in findings:
        measured = finding.measured
        key = (finding.defect_class, finding.stage, measured.get("offset"),
               measured.get("follows normal axis")) if finding.stage else id(finding)
        if key not in seen:
            seen.add(key)
            out.append(finding)
    return out


def one_request(profile: DutProfile, roles: dict[str, np.ndarray], simulator: str,
                build_root: Path, seed: int, latency: int) -> tuple[bool, dict]:
    """(fails, what came) of one isolated request: its response against the check's bound."""
    from sampler_uvm.scoreboards import profile_checks as checks

    capture = simulate(profile, RunSpec(RunKind.REQUEST, 1, seed, spacing=latency + 4),
                       simulator, build_root, roles=roles)
    if not capture.record["response_cycles"]:
        return True, {"response": None}
    expected = checks.expected_of(profile, roles, 1)
    error, limit = checks.errors(profile, expected, capture.responses, 1)
    seen = {name: int(capture.responses[name][0]) if profile.check.bound.kind == "bit_exact"
            else float(profile.output.formats[name].to_real(capture.responses[name][0]))
            for name in expected.outputs}
    wanted = {name: np.asarray(values[0]).tolist() for name, values in expected.outputs.items()}
    return bool(error[0] > limit[0]), {"expected": wanted, "seen": seen,
                                       "error": float(error[0]), "limit": float(limit[0])}


def request_command(profile: DutProfile, simulator: str, seed: int, request: dict) -> str:
    """The command that runs one request alone and prints its check."""
    values = [f"{role}={','.join(map(str, np.atleast_1d(value)))}"
              for role, value in request.items()]
    return shlex.join(["python", "-m", "sampler_uvm.env.profile_run", shown_path(profile.path),
                       "--simulator", simulator, "--seed", str(seed), "--request", *values])


SHRINK_BUDGET_S = 90.0  # simulations per finding stop here; the simplest failure so far is kept


def _polar(view: np.ndarray, normal_axis: str) -> tuple[int, int]:
    """A view's polar angle and azimuth about the normal (golden axes), in millidegrees."""
    x, y, z = references.to_golden(np.asarray(view, dtype=np.float64)[None], normal_axis)[0]
    return (int(round(np.degrees(np.arctan2(np.hypot(x, y), z)) * 1000)),
            int(round(np.degrees(np.arctan2(y, x) % (2 * np.pi)) * 1000)))


def _view_at(theta_mdeg: int, phi_mdeg: int, length: float, normal_axis: str) -> np.ndarray:
    """The Q1.31 view (design axes) of that length at polar angle and azimuth (millidegrees)."""
    v = fixed_point.direction(np.radians(theta_mdeg / 1000), np.radians(phi_mdeg / 1000), length)
    return references.to_design(references.Q31.from_real(v[None]), normal_axis)


def shrink(profile: DutProfile, finding, simulator: str, build_root: Path, seed: int,
           latency: int, progress=print) -> dict | None:
    """A minimal request that still fails the check, found by hypothesis shrinking the first
    failing request: each scalar role toward the lowest value the run drew, each vector role
    (a view) toward the normal, its polar angle then its azimuth toward 0 at its own length.
    Every candidate is one simulation of one isolated request. Within SHRINK_BUDGET_S, the
    simplest failure seen."""
    import time

    from hypothesis import HealthCheck, Phase, find, settings
    from hypothesis import strategies as st
    from hypothesis.errors import NoSuchExample

    first = finding.first_request
    drawn = stimulus(profile, RunSpec(RunKind.ISOLATED, 1000, seed))
    bounds = {role: (int(np.min(drawn[role])), int(first[role])) for role in drawn
              if role in first and np.ndim(drawn[role]) == 1}
    vectors = {role: np.asarray(first[role], dtype=np.float64) for role in drawn
               if role in first and np.ndim(drawn[role]) == 2}
    for role, vector in vectors.items():
        theta, phi = _polar(vector, profile.normal_axis)
        bounds[f"{role} theta mdeg"], bounds[f"{role} phi mdeg"] = (0, theta), (0, phi)
    if not bounds:
        return None
    started = time.monotonic()
    simplest: list[dict] = []
    runs = [0]

    class Spent(Exception):
        pass

    def roles_of(candidate: dict) -> dict[str, np.ndarray]:
        roles = {role: np.array([value]) for role, value in candidate.items()
                 if role in drawn}
        for role, vector in vectors.items():
            length = float(np.linalg.norm(vector)) / 2**31
            roles[role] = _view_at(candidate[f"{role} theta mdeg"],
                                   candidate[f"{role} phi mdeg"], length, profile.normal_axis)
        return roles

    def size(candidate: dict) -> float:
        """How far a candidate is from the simplest request: each role's share of its range."""
        return sum((candidate[k] - low) / max(1, high - low) for k, (low, high) in bounds.items())

    def fails(candidate: dict) -> bool:
        if time.monotonic() - started > SHRINK_BUDGET_S:
            raise Spent
        failed, _ = one_request(profile, roles_of(candidate), simulator, build_root, seed,
                                latency)
        runs[0] += 1
        if failed and (not simplest or size(candidate) < size(simplest[-1])):
            simplest.append(dict(candidate))
        return failed

    strategy = st.fixed_dictionaries({role: st.integers(low, max(low, high))
                                      for role, (low, high) in bounds.items()})
    config = settings(max_examples=25, database=None, deadline=None,
                      phases=(Phase.explicit, Phase.generate, Phase.shrink),
                      suppress_health_check=list(HealthCheck))
    try:
        find(strategy, fails, settings=config)
    except (Spent, NoSuchExample):
        pass
    progress(f"{profile.name}: shrinking took {runs[0]} simulations, "
             f"{time.monotonic() - started:.0f} s")
    if not simplest:
        return None
    request = {role: np.asarray(value).reshape(-1).tolist() if np.ndim(value) and
               np.size(value) > 1 else int(np.asarray(value).reshape(-1)[0])
               for role, value in roles_of(simplest[-1]).items()}
    angles = {key: value / 1000 for key, value in simplest[-1].items() if key not in drawn}
    return {**request, **{key.replace("mdeg", "degrees"): value for key, value in angles.items()},
            "simulations": runs[0],
            "command": request_command(profile, simulator, seed, request)}


def write_verdicts(verdicts: list[Verdict], out: Path) -> Path:
    """findings.json (every profile and simulator) under out; returns its path."""
    out.mkdir(parents=True, exist_ok=True)
    path = out / "findings.json"
    path.write_text(json.dumps([v.to_json() for v in verdicts], indent=1) + "\n")
    return path


def _arguments(argv: list[str] | None):
    import argparse

    from sampler_uvm.dut.profile import ProfileError, load

    parser = argparse.ArgumentParser(prog="python -m sampler_uvm.env.profile_run",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("profiles", nargs="+", help="profile files (profiles/<origin>/*.toml)")
    parser.add_argument("--simulator", choices=(*toolchain.SIMULATORS, "all"),
                        default="verilator")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--scale", type=float, default=1.0, help="request counts times this")
    parser.add_argument("--only", nargs="+", type=RunKind, choices=RUN_KINDS,
                        default=list(RUN_KINDS))
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    parser.add_argument("--request", nargs="+", metavar="ROLE=VALUE",
                        help="run one isolated request (a vector role as x,y,z) and print its "
                             "check; roles not given take the run's first drawn request's")
    parser.add_argument("--shrink", action="store_true",
                        help="shrink each arithmetic failure to a minimal request (hypothesis)")
    args = parser.parse_args(argv)
    if args.seed < 0:
        parser.error(f"--seed must be >= 0, got {args.seed}")
    if not 0 < args.scale <= 100:
        parser.error(f"--scale must be in (0, 100], got {args.scale}")
    try:
        loaded = [load(path) for path in args.profiles]
    except ProfileError as error:
        parser.error(str(error))
    for profile in loaded:
        if profile.check.reference not in references.REFERENCES:
            parser.error(f"{profile.path}: check.reference: unknown reference "
                         f"{profile.check.reference!r}; known: {tuple(references.REFERENCES)}")
    if args.simulator in ("icarus", "all") and not toolchain.icarus_available():
        parser.error(toolchain.ICARUS_INSTALL_HINT)
    args.roles = {}
    for item in args.request or []:
        role, _, value = item.partition("=")
        try:
            args.roles[role] = np.array([[int(v, 0) for v in value.split(",")]]
                                        if "," in value else [int(value, 0)])
        except ValueError:
            parser.error(f"--request {item}: expected ROLE=INTEGER or ROLE=X,Y,Z")
    if args.roles and (len(loaded) != 1 or args.simulator == "all"):
        parser.error("--request runs one profile on one simulator")
    return args, loaded


def _run_request(args, profile: DutProfile) -> int:
    roles = {role: values[:1] for role, values in
             stimulus(profile, RunSpec(RunKind.ISOLATED, 1, args.seed)).items()}
    unknown = sorted(set(args.roles) - set(roles))
    if unknown:
        print(f"--request: {profile.name} has no role {', '.join(unknown)}; its roles: "
              f"{', '.join(roles)}", file=sys.stderr)
        return 2
    roles.update(args.roles)
    latency = profile.latency
    if latency is None:
        from sampler_uvm.scoreboards import profile_checks as checks

        capture = simulate(profile, RunSpec(RunKind.LATENCY, 8, args.seed,
                                            spacing=LATENCY_PROBE_SPACING), args.simulator,
                           args.out)
        latency = checks.check_latency(profile, capture, capture.command)[1] or 0
    failed, outcome = one_request(profile, roles, args.simulator, args.out, args.seed, latency)
    print(json.dumps({"request": {r: v.tolist()[0] for r, v in roles.items()}, **outcome,
                      "verdict": "FAIL" if failed else "PASS"}, indent=1))
    return 1 if failed else 0


def main(argv: list[str] | None = None) -> int:
    args, loaded = _arguments(argv)
    if args.roles:
        return _run_request(args, loaded[0])
    verdicts = []
    errors = []
    for profile in loaded:
        simulators = (profile.sources.simulators if args.simulator == "all"
                      else (args.simulator,))
        for simulator in simulators:
            try:
                verdict = judge(profile, simulator, args.seed, args.out, args.scale,
                                tuple(args.only), progress=lambda line: print(line, flush=True),
                                shrinking=args.shrink)
            except RuntimeError as failure:  # a build or bench that cannot run: the others go on
                errors.append(f"{profile.name} [{simulator}]: {failure}")
                print(f"{profile.name} [{simulator}]: ERROR {failure}", flush=True)
                continue
            verdicts.append(verdict)
            print(f"{profile.name} [{simulator}]: "
                  f"{'PASS' if not verdict.findings else 'FAIL'}, "
                  f"{len(verdict.findings)} finding(s)")
            for finding in verdict.findings:
                print(f"  {finding.defect_class}: {finding.summary}\n"
                      f"    reproduce: {finding.command}")
                if finding.minimal_request:
                    print(f"    minimal request: {finding.minimal_request}")
    path = write_verdicts(verdicts, args.out)
    print(f"findings: {path}")
    if any("u boundary coverage" in v.figures for v in verdicts):
        from sampler_uvm.coverage import profile_coverage

        yaml_file, xml_file = profile_coverage.export(args.out)
        print(f"coverage database: {yaml_file} and {xml_file}")
    for line in errors:
        print(f"could not run: {line}", file=sys.stderr)
    if errors:
        return 3  # beside 1 (findings): a run that was not made is no verdict
    return 0 if all(not v.findings for v in verdicts) else 1


if __name__ == "__main__":
    raise SystemExit(main())
