"""The checks of a profiled design's runs (env/profile_run.py), each returning Findings: one per
distinct defect, with its class, what was measured against what bound, the first failing
request, the stage and signal it localises to, and the command that reproduces it.

- arithmetic: isolated requests against the reference (bit-exact, or the float64 golden within
  the profile's bound), failures counted per u bin (the paper's u > 0.51); the probes then name
  the first pipeline stage beyond its own bound on the failing requests, and whether a stage
  holds another request's value (a stage off by one request).
- latency: every response's cycles after its request, against the profile's declared figure.
- alignment: back-to-back requests with one side input varying; the offset (in requests) at
  which the responses follow it best.
- gaps and backpressure: the responses in order, none lost or invented, each held while the
  sink stalls (AXI4-Stream's rule).
- distribution: the VNDF chi-square of a long run at one view and roughness.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from sampler_uvm.dut import roms
from sampler_uvm.dut.profile import Bound, DutProfile, Probe
from sampler_uvm.stats import chi2_vndf, nets, references
from sampler_uvm.stats.references import Case, Expected

CLASSES = ("build", "arithmetic", "distribution", "alignment", "backpressure", "protocol",
           "reset")
U_BINS = ((0.0, 0.5), (0.5, 0.51), (0.51, 1.0))  # the paper's integrated core fails for u > 0.51
SIGNIFICANCE = 0.01
ALIGNMENT_FOLLOWS = 0.05  # an offset must pass this fraction more requests than offset 0


@dataclass
class Finding:
    block: str
    defect_class: str  # CLASSES
    summary: str
    measured: dict[str, Any]
    command: str
    first_request: dict[str, Any] | None = None
    minimal_request: dict[str, Any] | None = None
    stage: str | None = None
    signal: str | None = None

    def to_json(self) -> dict[str, Any]:
        return asdict(self)


def _request(roles: dict[str, np.ndarray], i: int) -> dict[str, Any]:
    """Request i: its number in the run (a free-running source's beat number) and its roles."""
    return {"request": i, **{name: np.asarray(values[min(i, len(values) - 1)]).tolist()
                             for name, values in roles.items()}}


def case_of(profile: DutProfile, roles: dict[str, np.ndarray], index: np.ndarray) -> Case:
    formats = {f: profile.input.formats[f] for f in profile.input.formats}
    formats.update({side.name: side.format for side in profile.side_inputs})
    for role, values in roles.items():
        if role not in formats and np.ndim(values) == 2:
            formats[role] = profile.input.formats[f"{role}_x"]
    full = {role: (np.repeat(values, len(index), axis=0) if len(values) == 1 and len(index) > 1
                   else values) for role, values in roles.items()}
    return Case(full, formats, profile.check.parameters, profile.normal_axis, index)


def expected_of(profile: DutProfile, roles: dict[str, np.ndarray], n: int) -> Expected:
    reference = references.REFERENCES[profile.check.reference]
    return reference.expect(case_of(profile, roles, np.arange(n)))


def _angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Angle between rows; a zero row is at pi from everything."""
    norms = np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1)
    cosine = np.einsum("ij,ij->i", a, b) / np.where(norms > 0, norms, 1.0)
    return np.where(norms > 0, np.arccos(np.clip(cosine, -1.0, 1.0)), np.pi)


def errors(profile: DutProfile, expected: Expected, responses: dict[str, np.ndarray],
           n: int) -> tuple[np.ndarray, np.ndarray]:
    """(error, limit) of the first n responses in the bound's units; fails where error > limit."""
    bound = profile.check.bound
    names = profile.output.port.names
    formats = profile.output.formats
    if bound.kind == "bit_exact":
        differ = np.zeros(n, dtype=bool)
        for name in expected.outputs:
            differ |= np.asarray(responses[name][:n]) != np.asarray(expected.outputs[name][:n])
        return differ.astype(np.float64), np.zeros(n)
    observed = np.stack([formats[f].to_real(responses[f][:n]) for f in names], axis=-1)
    wanted = np.stack([np.asarray(expected.outputs[f][:n], dtype=np.float64) for f in names],
                      axis=-1)
    if bound.kind == "angle":
        limit = bound.value * np.asarray(expected.sensitivity)[:n]
        return _angle(observed, wanted), limit
    error = np.abs(observed - wanted)
    if bound.kind == "relative":
        error = error / np.abs(wanted)
    return error.max(axis=1), np.full(n, bound.value)


def _stage_errors(probe: Probe, values: list[list[int | None]], stage: np.ndarray,
                  shift: int = 0) -> np.ndarray:
    """Absolute error of each probe sample k against the stage value of request k - shift."""
    raw = np.array([[np.nan if v is None else v for v in row] for row in values],
                   dtype=np.float64)
    if probe.format.signed:
        raw = np.where(raw >= 2.0 ** (probe.format.bits - 1), raw - 2.0 ** probe.format.bits,
                       raw)
    real = raw / 2.0 ** probe.format.frac / probe.scale
    n = min(len(real), len(stage))
    index = np.clip(np.arange(n) - shift, 0, len(stage) - 1)
    error = np.abs(real[:n] - stage[index]).max(axis=1)
    return np.where(np.isnan(error), np.inf, error)


def u_bins(u: dict[str, np.ndarray], failing: np.ndarray) -> dict[str, str]:
    """Failures per u bin of each u role: 'failed/requests' per bin."""
    out = {}
    for role, values in u.items():
        values = np.asarray(values[:len(failing)], dtype=np.float64)
        for low, high in U_BINS:
            inside = (values >= low) & (values < high)
            out[f"{role} in [{low}, {high})"] = f"{int(failing[inside].sum())}/{int(inside.sum())}"
    return out


def u_of(profile: DutProfile, roles: dict[str, np.ndarray], expected: Expected
         ) -> dict[str, np.ndarray]:
    """u0 and u1 of each request in [0, 1): given as roles, or derived by the reference."""
    u = {role: profile.input.formats[role].to_real(roles[role]) for role in ("u0", "u1")
         if role in roles}
    return u or expected.derived


def localise(profile: DutProfile, capture, expected: Expected, failing: np.ndarray,
             u: dict[str, np.ndarray]) -> tuple[Probe | None, dict[str, Any]]:
    """What each probe showed (its failures, per u bin, and the request offset its values
    follow best: a stage that holds another request's value is misaligned), and the first
    probe in pipeline order that is misaligned or beyond its bound on most failing requests."""
    shown: dict[str, Any] = {}
    first = None
    for k, probe in enumerate(profile.probes):
        stage = expected.stages[probe.stage]
        samples = capture.record["probes"][k]
        if not samples:
            shown[probe.name] = "never valid"
            first = first or probe
            continue
        offsets = {shift: float((_stage_errors(probe, samples, stage, shift)
                                 <= probe.bound.value).mean()) for shift in (-1, 0, 1, 2)}
        best = max(offsets, key=lambda s: offsets[s])
        error = _stage_errors(probe, samples, stage)
        beyond = error > probe.bound.value
        n = min(len(beyond), len(failing))
        on_failing = beyond[:n][failing[:n]]
        shown[probe.name] = {"signals": list(probe.signals),
                             "beyond bound": f"{int(beyond.sum())}/{len(beyond)}",
                             "max error": float(np.max(error[np.isfinite(error)], initial=0.0)),
                             "within bound by request offset": offsets,
                             "follows request offset": best,
                             "beyond bound per u bin": u_bins(u, beyond)}
        if first is None and (best != 0 or (len(on_failing) and on_failing.mean() > 0.5)):
            first = probe
    return first, shown


def check_arithmetic(profile: DutProfile, capture, command: str) -> list[Finding]:
    n_in = len(capture.record["request_cycles"]) if profile.input.kind != "none" else None
    n = len(capture.record["response_cycles"])
    findings = []
    if n_in is not None and n != n_in:
        findings.append(Finding(profile.name, "backpressure",
                                f"{n_in} isolated requests gave {n} responses",
                                {"requests": n_in, "responses": n}, command))
        n = min(n, n_in)
    if n == 0:
        return findings
    expected = expected_of(profile, capture.roles, n)
    error, limit = errors(profile, expected, capture.responses, n)
    failing = error > limit
    if not failing.any():
        return findings
    first = int(np.argmax(failing))
    bound = profile.check.bound
    measured = {"failing": f"{int(failing.sum())}/{n}", "bound": asdict(bound),
                "max error": float(error.max()), "first failing error": float(error[first]),
                "first failing limit": float(limit[first])}
    u = u_of(profile, capture.roles, expected)
    measured.update(u_bins(u, failing))
    if bound.kind == "bit_exact":
        measured["first failing"] = {
            name: {"expected": hex(int(expected.outputs[name][first]) & 0xFFFFFFFFFFFFFFFF),
                   "seen": hex(int(capture.responses[name][first]) & 0xFFFFFFFFFFFFFFFF)}
            for name in expected.outputs}
    probe, shown = (localise(profile, capture, expected, failing, u) if profile.probes
                    else (None, {}))
    if shown:
        measured["probes"] = shown
    what = {"bit_exact": "differ from the model",
            "angle": "are beyond the angle bound", "absolute": "are beyond the absolute bound",
            "relative": "are beyond the relative bound"}[bound.kind]
    summary = f"{int(failing.sum())} of {n} responses {what} (max {error.max():.3g})"
    if probe is not None:
        summary += f"; first wrong stage: {probe.name}"
    findings.append(Finding(profile.name, "arithmetic", summary, measured, command,
                            first_request=_request(capture.roles, first),
                            stage=probe.stage if probe else None,
                            signal=", ".join(probe.signals) if probe else None))
    if profile.check.reference == "sobol_gray" and n >= 1024:
        findings += check_net(profile, capture, command)
    return findings


def check_net(profile: DutProfile, capture, command: str) -> list[Finding]:
    """The first 2^m points of a Sobol stream after its point 0 are not an aligned block, so the
    exact (0,m,2)-net test runs on the model's point 0 and the design's next 2^m - 1."""
    n = 1 << int(np.log2(len(capture.responses["x0"]) + 1))
    x = np.concatenate([[0], capture.responses["x0"][:n - 1]])
    y = np.concatenate([[0], capture.responses["x1"][:n - 1]])
    m_max = min(10, int(np.log2(n)))
    violations = nets.net_violations(x, y, m_max)
    if not violations:
        return []
    m, a, block = violations[0]
    return [Finding(profile.name, "distribution",
                    f"not a (0,m,2)-net: {len(violations)} (m, split) pairs fail up to m = "
                    f"{m_max}, the first m = {m} with {a} bits of x0 and {m - a} of x1",
                    {"violations": len(violations), "first": {"m": m, "a": a, "block": block}},
                    command, signal="x1 (dimension 1)")]


def check_roms(profile: DutProfile, command: str) -> list[Finding]:
    """A ROM the design ships as a file and its tests describe by its contents (the profile's
    table): the entries where the two differ, and which one the build uses."""
    findings = []
    for rom in profile.sources.roms:
        if rom.source is None or rom.table is None:
            continue
        shipped = rom.source.read_text()
        differ = roms.image_differences(shipped, roms.table_image(rom.table))
        if not differ:
            continue
        first = differ[0]
        words = shipped.split()
        findings.append(Finding(
            profile.name, "build",
            f"{rom.name}: {len(differ)} of {rom.table.entries} entries of the shipped image "
            f"differ from the image the design's tests write ({rom.table.scale:g} * "
            f"{rom.table.function}); the build uses the {rom.use}",
            {"entries differing": len(differ), "first": first,
             "shipped": words[first] if first < len(words) else None,
             "described": roms.table_image(rom.table).split()[first], "used": rom.use},
            command, signal=rom.name))
    return findings


def check_latency(profile: DutProfile, capture, command: str) -> tuple[list[Finding], int | None]:
    requests = capture.record["request_cycles"]
    responses = capture.record["response_cycles"]
    if profile.input.kind == "none":
        return [], (responses[0] if responses else None)
    n = min(len(requests), len(responses))
    if n == 0:
        return [], None
    latencies = np.asarray(responses[:n]) - np.asarray(requests[:n])
    values, counts = np.unique(latencies, return_counts=True)
    measured = int(values[np.argmax(counts)])
    findings = []
    if len(values) > 1:
        findings.append(Finding(profile.name, "alignment",
                                f"latency varies: {dict(zip(values.tolist(), counts.tolist()))}",
                                {"latencies": dict(zip(values.tolist(), counts.tolist()))},
                                command))
    if profile.latency is not None and measured != profile.latency:
        findings.append(Finding(profile.name, "alignment",
                                f"latency {measured} cycles, the profile declares "
                                f"{profile.latency}", {"measured": measured,
                                                       "declared": profile.latency}, command))
    return findings, measured


def check_alignment(profile: DutProfile, capture, side: str, latency: int,
                    command: str) -> list[Finding]:
    """Back-to-back requests, only `side` varying: the request offset whose side input the
    responses follow best; a response built from another request's value is a phantom."""
    n = min(len(capture.record["response_cycles"]), len(capture.record["request_cycles"]))
    if n == 0:
        return []
    passing = {}
    for shift in range(-2, latency + 2):
        roles = dict(capture.roles)
        values = roles[side]
        index = np.clip(np.arange(len(values)) + shift, 0, len(values) - 1)
        roles[side] = values[index]
        error, limit = errors(profile, expected_of(profile, roles, n), capture.responses, n)
        passing[shift] = float((error <= limit).mean())
    best = max(passing, key=lambda s: passing[s])
    if best == 0 or passing[best] < passing[0] + ALIGNMENT_FOLLOWS:
        return []
    signal = ", ".join(next(s.pins for s in profile.side_inputs if s.name == side))
    return [Finding(profile.name, "alignment",
                    f"side input {side} is used {best} request(s) after its beat: back to "
                    f"back, {passing[best]:.0%} of responses match request k + {best}'s {side}, "
                    f"{passing[0]:.0%} request k's",
                    {"within bound by offset": {str(k): v for k, v in passing.items()},
                     "best offset": best}, command, signal=signal)]


def check_sequence(profile: DutProfile, capture, reference_pass: float,
                   command: str) -> list[Finding]:
    """Responses in order under valid gaps or backpressure: none lost, none invented, the same
    results as isolated requests, each held while the sink stalls."""
    record = capture.record
    n_out = len(record["response_cycles"])
    n_in = len(record["request_cycles"]) if profile.input.kind != "none" else n_out
    findings = []
    spec = capture.spec
    how = f"valid gaps {spec.gap:.0%}, sink stalls {spec.stall:.0%}"
    if record["held_beat_broken"]:
        broken = record["held_beat_broken"]
        findings.append(Finding(profile.name, "protocol",
                                f"a response changed or vanished while the sink stalled "
                                f"({len(broken)} times; {how}): AXI4-Stream holds tvalid and "
                                f"tdata until tready", {"cycles": broken[:10],
                                                        "count": len(broken)}, command,
                                signal=profile.output.signals.get("tvalid")))
    n = min(n_in, n_out)
    passing = 1.0
    if n:
        expected = expected_of(profile, capture.roles, n)
        error, limit = errors(profile, expected, capture.responses, n)
        passing = float((error <= limit).mean())
    if n_out != n_in or passing < reference_pass - 0.05:
        kind = "lost" if n_out < n_in else "invented" if n_out > n_in else "wrong"
        findings.append(Finding(profile.name, "backpressure",
                                f"{n_in} requests, {n_out} responses ({how}): beats {kind}; "
                                f"{passing:.0%} of the responses in order match their "
                                f"request (isolated: {reference_pass:.0%})",
                                {"requests": n_in, "responses": n_out,
                                 "in order within bound": passing,
                                 "isolated within bound": reference_pass}, command,
                                signal=profile.output.signals.get("tready")))
    return findings


def check_distribution(profile: DutProfile, capture, command: str) -> tuple[list[Finding],
                                                                              dict[str, Any]]:
    """VNDF chi-square (Mitsuba 3's test, stats/chi2_vndf.py) of a run at one view and alpha."""
    n = len(capture.record["response_cycles"])
    formats = profile.output.formats
    m = np.stack([formats[f].to_real(capture.responses[f][:n])
                  for f in profile.output.port.names], axis=-1)
    roles = capture.roles
    alpha = float(profile.input.formats.get("alpha", references.Q31).to_real(
        roles["alpha"][0]) if "alpha" in profile.input.formats else
        next(s.format for s in profile.side_inputs if s.name == "alpha").to_real(
            roles["alpha"][0]))
    view = references.to_golden(references.Q31.to_real(np.asarray(roles["view"][0])),
                                profile.normal_axis)
    m = references.to_golden(m, profile.normal_axis)
    lengths = np.linalg.norm(m, axis=1)
    usable = lengths > 0
    m = m[usable] / lengths[usable, None]
    result = chi2_vndf.chi2_test(m, alpha, view / np.linalg.norm(view))
    summary = {"samples": int(n), "zero-length": int((~usable).sum()), "alpha": alpha,
               "view": view.tolist(), "p_value": float(result.p_value),
               "zero_cell_hits": int(result.zero_cell_hits)}
    if not result.rejects(SIGNIFICANCE) and usable.all():
        return [], summary
    return [Finding(profile.name, "distribution",
                    f"VNDF chi-square rejects at alpha {alpha:.3f}: p = {result.p_value:.3g}, "
                    f"{result.zero_cell_hits} samples where the VNDF has no density, "
                    f"{int((~usable).sum())} zero vectors of {n}", summary, command)], summary


def bound_text(bound: Bound) -> str:
    return "bit-exact" if bound.kind == "bit_exact" else f"{bound.kind} {bound.value:g}"
