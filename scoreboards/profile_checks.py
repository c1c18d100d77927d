"""The checks of a profiled design's runs (env/profile_run.py), each returning Findings: one per
distinct defect, with its class, what was measured against what bound, the first failing
request, the stage and signal it localises to, and the command that reproduces it.

- build: a ROM shipped as a file that differs from the contents the profile describes.
- arithmetic: requests against the reference (bit-exact, or the float64 golden within the
  profile's bound), failures counted per u bin (the paper's u > 0.51); then bisection: each
  probed stage judged on what its own upstream stages hold (right, misaligned by k requests,
  computing about another axis, or wrong, with the split of the requests that separates its
  failures).
- latency: every response's cycles after its request, against the profile's declared figure.
- alignment: back-to-back requests with one side input varying; the offset (in requests) at
  which the responses follow it best.
- gaps and backpressure: the responses in order, none lost or invented, each held while the
  sink stalls (AXI4-Stream's rule).
- reset: after a reset with requests in flight, exactly the later requests answered.
- distribution: the (0,m,2)-net test of a Sobol stream; the VNDF chi-square of a long run at one
  view and roughness; the pulled-back discrepancy of pixels' scrambled Sobol samples against
  the same points through the reference.
"""

from __future__ import annotations

from bisect import bisect_right
from dataclasses import asdict, dataclass
from enum import StrEnum
from typing import Any

import numpy as np

from sampler_uvm.dut import roms
from sampler_uvm.dut.handshake_model import (
    Handshake,
    HandshakeModel,
    HandshakeTracker,
    SkidBufferModel,
)
from sampler_uvm.dut.profile import Bound, DutProfile, Probe
from sampler_uvm.stats import chi2_vndf, nets, references, sample_discrepancy
from sampler_uvm.stats.references import Case, Expected


class DefectClass(StrEnum):
    """What kind of defect a finding is (findings.json writes the value)."""

    BUILD = "build"
    ARITHMETIC = "arithmetic"
    DISTRIBUTION = "distribution"
    ALIGNMENT = "alignment"
    BACKPRESSURE = "backpressure"
    PROTOCOL = "protocol"
    RESET = "reset"


class StageVerdict(StrEnum):
    """What bisection says of one probed stage, judged on what its upstream stages hold."""

    RIGHT = "right"
    MISALIGNED = "misaligned"  # right for another request's inputs
    ANOTHER_AXIS = "another axis"  # right about another normal axis
    WRONG = "wrong"

U_BINS = ((0.0, 0.5), (0.5, 0.51), (0.51, 1.0))  # the paper's integrated core fails for u > 0.51
SIGNIFICANCE = 0.01
ALIGNMENT_FOLLOWS = 0.05  # an offset must pass this fraction more requests than offset 0


@dataclass
class Finding:
    block: str
    defect_class: DefectClass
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
    formats = {role: fmt for role in roles if (fmt := profile.format_of(role)) is not None}
    full = {role: (np.repeat(values, len(index), axis=0) if len(values) == 1 and len(index) > 1
                   else values) for role, values in roles.items()}
    return Case(full, formats, profile.check.parameters, profile.normal_axis, index,
                profile.parameters)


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
    names = [f for f in profile.output.port.names if f in expected.outputs]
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
    u: dict[str, np.ndarray] = {role: profile.format_of(role).to_real(roles[role])  # type: ignore[union-attr]
                                for role in ("u0", "u1") if role in roles}
    return u or expected.derived


def _probe_values(probe: Probe, values: list[list[int | None]]) -> np.ndarray:
    """A probe's samples as reals at the stage's own scale (NaN where a bit was unknown)."""
    raw = np.array([[np.nan if v is None else v for v in row] for row in values],
                   dtype=np.float64).reshape(len(values), len(probe.signals))
    if probe.format.signed:
        raw = np.where(raw >= 2.0 ** (probe.format.bits - 1), raw - 2.0 ** probe.format.bits,
                       raw)
    return raw / 2.0 ** probe.format.frac / probe.scale


def _beyond(observed: np.ndarray, wanted: np.ndarray, bound: Bound) -> np.ndarray:
    error = np.abs(observed - wanted)
    if bound.kind == "relative":
        error = error / np.abs(wanted)
    error = np.where(np.isnan(error), np.inf, error).max(axis=1)
    return error > bound.value


def _shifted(roles: dict[str, np.ndarray], names: tuple[str, ...], shift: int
             ) -> dict[str, np.ndarray]:
    """roles with the named ones taken from request k - shift for request k."""
    out = dict(roles)
    for name in names:
        index = np.clip(np.arange(len(roles[name])) - shift, 0, len(roles[name]) - 1)
        out[name] = roles[name][index]
    return out


def bisect(profile: DutProfile, capture, expected: Expected, n: int,
           u: dict[str, np.ndarray], expected_latency: int | None) -> list[dict[str, Any]]:
    """Each stage judged on what it was given: its function of the requests' roles and of the
    values its upstream probes hold, against what its own probe holds. A stage within its
    bound there is right; one that matches only with its roles taken from another request is
    misaligned; one that matches nowhere is wrong (and is tried with each axis as the normal).
    The design's output is the last stage, judged against its local bound."""
    reference = references.REFERENCES[profile.check.reference]
    stages = {stage.name: stage for stage in reference.stages}
    case = case_of(profile, capture.roles, np.arange(n))
    roles = {name: case.real(name)[:n] for name in case.roles}
    roles.update({name: values[:n] for name, values in expected.derived.items()})
    seen: dict[str, np.ndarray] = {}
    judged = []
    formats = profile.output.formats
    output = np.stack([formats[f].to_real(capture.responses[f][:n])
                       for f in references.VNDF_OUTPUTS], axis=-1)
    observed_stages: list[tuple[Probe | None, str, Bound, str, np.ndarray]] = [
        (probe, probe.stage, probe.bound, ", ".join(probe.signals),
         _probe_values(probe, capture.record["probes"][k])[:n])
        for k, probe in enumerate(profile.probes) if capture.record["probes"][k]]
    if profile.check.local_bound is not None:
        observed_stages.append((None, "output", profile.check.local_bound,
                                ", ".join(references.VNDF_OUTPUTS), output))
    for probe, name, bound, signals, observed in observed_stages:
        stage = stages.get(name)
        if stage is None or any(up not in seen for up in stage.upstream) or len(observed) < n:
            seen[name] = observed
            continue
        upstream = {up: seen[up] for up in stage.upstream}
        # a side input read late takes a later request's value, as far as the pipeline is deep
        shifts = tuple(range(-(expected_latency or 0) - 2, 3)) if stage.roles else (0,)
        within = {(axis, shift): float(1.0 - _beyond(observed, stage.local(
            _shifted(roles, stage.roles, shift), upstream, axis), bound).mean())
            for axis in "xyz" for shift in shifts}
        declared = (profile.normal_axis, 0)
        best = max(within, key=lambda key: (round(within[key], 3), key[0] == declared[0],
                                             key[1] == 0))
        axis, shift = best if within[best] > within[declared] + ALIGNMENT_FOLLOWS else declared
        beyond = _beyond(observed, stage.local(_shifted(roles, stage.roles, shift), upstream,
                                               axis), bound)
        verdict: dict[str, Any] = {
            "stage": name, "signals": signals, "probe": probe.name if probe else "output",
            "beyond its bound": f"{int(beyond.sum())}/{n}",
            "within bound by request offset": {str(d): within[(profile.normal_axis, d)]
                                               for d in shifts},
            "beyond bound per u bin": u_bins(u, beyond)}
        if shift != 0:
            verdict.update(offset=shift, roles=list(stage.roles))
        if axis != profile.normal_axis:
            verdict["follows normal axis"] = axis
        if beyond.mean() <= 0.001 and (axis, shift) == declared:
            verdict["verdict"] = StageVerdict.RIGHT
        elif beyond.mean() <= 0.05:
            verdict["verdict"] = StageVerdict.MISALIGNED if shift else StageVerdict.ANOTHER_AXIS
        else:
            verdict["verdict"] = StageVerdict.WRONG
            condition = _condition(beyond, upstream, u)
            if condition:
                verdict["fails when"], verdict["beyond there"], verdict["beyond elsewhere"] = (
                    condition)
        judged.append(verdict)
        seen[name] = observed
    return judged


def check_arithmetic(profile: DutProfile, capture, command: str,
                     latency: int | None = None) -> list[Finding]:
    n_in = len(capture.record["request_cycles"]) if profile.input.kind != "none" else None
    n = len(capture.record["response_cycles"])
    findings = []
    if n_in is not None and n != n_in:
        findings.append(Finding(profile.name, DefectClass.BACKPRESSURE,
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
    measured = {"failing": f"{int(failing.sum())}/{n}", "failing count": int(failing.sum()),
                "responses": n, "bound": asdict(bound),
                "max error": float(error.max()), "first failing error": float(error[first]),
                "first failing limit": float(limit[first])}
    u = u_of(profile, capture.roles, expected)
    measured.update(u_bins(u, failing))
    if bound.kind == "bit_exact":
        measured["first failing"] = {
            name: {"expected": hex(int(expected.outputs[name][first]) & 0xFFFFFFFFFFFFFFFF),
                   "seen": hex(int(capture.responses[name][first]) & 0xFFFFFFFFFFFFFFFF)}
            for name in expected.outputs}
    what = {"bit_exact": "differ from the model",
            "angle": "are beyond the angle bound", "absolute": "are beyond the absolute bound",
            "relative": "are beyond the relative bound"}[bound.kind]
    summary = f"{int(failing.sum())} of {n} responses {what} (max {error.max():.3g})"
    judged = bisect(profile, capture, expected, n, u, latency) if profile.probes else []
    if judged:
        measured["stages"] = judged
    wrong = [v for v in judged if v["verdict"] != StageVerdict.RIGHT]
    if wrong:
        summary += f"; first wrong stage: {wrong[0]['stage']} ({wrong[0]['verdict']})"
    findings.append(Finding(profile.name, DefectClass.ARITHMETIC, summary, measured, command,
                            first_request=_request(capture.roles, first),
                            stage=wrong[0]["stage"] if wrong else None,
                            signal=wrong[0]["signals"] if wrong else None))
    findings += [stage_finding(profile, verdict, command) for verdict in wrong]
    if profile.check.reference == "sobol_gray" and n >= 1024:
        findings += check_net(profile, capture, command)
    return findings


def _condition(beyond: np.ndarray, upstream: dict[str, np.ndarray],
               u: dict[str, np.ndarray]) -> tuple[str, float, float] | None:
    """The simplest split of the requests that separates a stage's failures: the sign of one
    component of an upstream value, a length quartile or a u role against 0.5, with the share
    beyond the bound inside the split and outside; None when no split is stark."""
    splits = {}
    for stage, values in upstream.items():
        for k in range(values.shape[1]):
            component = f"{stage}[{k}]" if values.shape[1] != 3 else f"{stage}.{'xyz'[k]}"
            splits[f"{component} > 0"] = values[:, k] > 0
        if values.shape[1] == 3:
            length = np.linalg.norm(values, axis=1)
            for q in np.quantile(length[np.isfinite(length)], (0.25, 0.5, 0.75)):
                splits[f"|{stage}| < {q:.3g}"] = length < q
    splits.update({f"{role} >= 0.5": np.asarray(values[:len(beyond)]) >= 0.5
                   for role, values in u.items()})
    best, gap = None, 0.5
    for text, inside in splits.items():
        if inside.all() or not inside.any():
            continue
        rate_in, rate_out = float(beyond[inside].mean()), float(beyond[~inside].mean())
        if abs(rate_in - rate_out) > gap:
            gap = abs(rate_in - rate_out)
            best = (text, rate_in, rate_out) if rate_in > rate_out else (f"not {text}",
                                                                         rate_out, rate_in)
    return best


def stage_finding(profile: DutProfile, verdict: dict[str, Any], command: str) -> Finding:
    """A stage that bisection found misaligned, on another axis or wrong, as a defect."""
    stage, signals = verdict["stage"], verdict["signals"]
    parts = []
    if "offset" in verdict:
        offset = verdict["offset"]
        roles = ", ".join(verdict["roles"])
        parts.append(f"it takes request k {'-' if offset > 0 else '+'} {abs(offset)}'s "
                     f"{roles} for request k: " + (
                         f"the {roles} reach it {offset} cycle(s) after its valid (a delay "
                         f"line {offset} too long)" if offset > 0 else
                         f"it reads {roles} {-offset} cycle(s) after the request's beat, when "
                         f"the input has moved on (no delay line, or one {-offset} too short)"))
    if "follows normal axis" in verdict:
        parts.append(f"it computes with {verdict['follows normal axis']} as the normal (the "
                     f"profile's normal is {profile.normal_axis})")
    if verdict["verdict"] == StageVerdict.WRONG:
        parts.append(f"beyond its bound on {verdict['beyond its bound']} requests given its "
                     f"own inputs" + (f", when {verdict['fails when']} "
                                      f"({verdict['beyond there']:.0%} beyond its bound there, "
                                      f"{verdict['beyond elsewhere']:.0%} elsewhere)"
                                      if "fails when" in verdict else ""))
    kind = DefectClass.ALIGNMENT if "offset" in verdict else DefectClass.ARITHMETIC
    return Finding(profile.name, kind, f"stage {stage} ({signals}): " + "; ".join(parts)
                   + _u_boundary(verdict["beyond bound per u bin"]), verdict, command,
                   stage=stage, signal=signals)


def _u_boundary(per_bin: dict[str, str]) -> str:
    """', all of them with u0 >= 0.5' and the like, when failures split at a u boundary."""
    for role in ("u0", "u1"):
        rates = []
        for low, high in U_BINS:
            failed, total = per_bin.get(f"{role} in [{low}, {high})", "0/0").split("/")
            rates.append(int(failed) / int(total) if int(total) else 0.0)
        if rates[2] - rates[0] > 0.5:
            return (f"; failures split at {role} = 0.5: {rates[0]:.0%} below, "
                    f"{rates[1]:.0%} in [0.5, 0.51), {rates[2]:.0%} above 0.51")
    return ""


def error_figures(profile: DutProfile, capture) -> dict[str, float]:
    """The run's error in the bound's units (radians for an angle bound): median, p99, max."""
    n = len(capture.record["response_cycles"])
    if profile.input.kind != "none":
        n = min(n, len(capture.record["request_cycles"]))
    if n == 0 or profile.check.bound.kind == "bit_exact":
        return {}
    error, _ = errors(profile, expected_of(profile, capture.roles, n), capture.responses, n)
    return {"error median": float(np.median(error)),
            "error p99": float(np.quantile(error, 0.99)), "error max": float(error.max())}


Z_99 = 2.5758293035489  # two-sided 99% normal quantile


def golden_figures(profile: DutProfile, capture) -> dict[str, float]:
    """A VNDF design's responses against the float64 golden, whatever its check answers to:
    the angle error (median, max, radians) and the bias, the largest mean signed error of a
    component of the unit output with its 99% half-width (stats/bias.py's measure)."""
    n = len(capture.record["response_cycles"])
    if profile.input.kind != "none":
        n = min(n, len(capture.record["request_cycles"]))
    if n < 2 or not references.REFERENCES[profile.check.reference].vector_output:
        return {}
    case = case_of(profile, capture.roles, np.arange(n))
    expected = references.REFERENCES[profile.check.reference].expect(case)
    golden = references.golden_directions(case, expected)
    m = np.stack([profile.output.formats[f].to_real(capture.responses[f][:n])
                  for f in references.VNDF_OUTPUTS], axis=-1)
    angle = _angle(m, golden)
    lengths = np.linalg.norm(m, axis=1)
    unit = m[lengths > 0] / lengths[lengths > 0, None] - golden[lengths > 0]
    mean = unit.mean(axis=0)
    half_width = Z_99 * unit.std(axis=0, ddof=1) / np.sqrt(len(unit))
    worst = int(np.argmax(np.abs(mean)))
    return {"angle vs golden median": float(np.median(angle)),
            "angle vs golden max": float(angle.max()), "bias": float(mean[worst]),
            "bias 99% half-width": float(half_width[worst])}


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
    return [Finding(profile.name, DefectClass.DISTRIBUTION,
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
            profile.name, DefectClass.BUILD,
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
        spread = dict(zip(values.tolist(), counts.tolist(), strict=True))
        findings.append(Finding(profile.name, DefectClass.ALIGNMENT, f"latency varies: {spread}",
                                {"latencies": spread}, command))
    if profile.latency is not None and measured != profile.latency:
        findings.append(Finding(profile.name, DefectClass.ALIGNMENT,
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
    signal = ", ".join(next(s.pins for s in profile.side_inputs
                            if s.name == profile.name_of(side)))
    return [Finding(profile.name, DefectClass.ALIGNMENT,
                    f"side input {side} is used {best} request(s) after its beat: back to "
                    f"back, {passing[best]:.0%} of responses match request k + {best}'s {side}, "
                    f"{passing[0]:.0%} request k's",
                    {"within bound by offset": {str(k): v for k, v in passing.items()},
                     "best offset": best}, command, signal=signal)]


def check_held(profile: DutProfile, capture, command: str, how: str) -> list[Finding]:
    """Every response held while the sink stalled (the bench records each one that was not)."""
    broken = capture.record["held_beat_broken"]
    if not broken:
        return []
    return [Finding(profile.name, DefectClass.PROTOCOL,
                    f"a response changed or vanished while the sink stalled ({len(broken)} "
                    f"times; {how}): AXI4-Stream holds tvalid and tdata until tready",
                    {"cycles": broken[:10], "count": len(broken)}, command,
                    signal=profile.output.signals.get("tvalid"))]


def check_sequence(profile: DutProfile, capture, reference_pass: float,
                   command: str) -> list[Finding]:
    """Responses in order under valid gaps or backpressure: none lost, none invented, the same
    results as isolated requests, each held while the sink stalls."""
    record = capture.record
    n_out = len(record["response_cycles"])
    n_in = len(record["request_cycles"]) if profile.input.kind != "none" else n_out
    spec = capture.spec
    how = f"valid gaps {spec.gap:.0%}, sink stalls {spec.stall:.0%}"
    findings = check_held(profile, capture, command, how)
    n = min(n_in, n_out)
    passing = 1.0
    if n:
        expected = expected_of(profile, capture.roles, n)
        error, limit = errors(profile, expected, capture.responses, n)
        passing = float((error <= limit).mean())
    if n_out != n_in or passing < reference_pass - 0.05:
        kind = "lost" if n_out < n_in else "invented" if n_out > n_in else "wrong"
        findings.append(Finding(profile.name, DefectClass.BACKPRESSURE,
                                f"{n_in} requests, {n_out} responses ({how}): beats {kind}; "
                                f"{passing:.0%} of the responses in order match their "
                                f"request (isolated: {reference_pass:.0%})",
                                {"requests": n_in, "responses": n_out,
                                 "in order within bound": passing,
                                 "isolated within bound": reference_pass}, command,
                                signal=profile.output.signals.get("tready")))
    return findings


def check_handshake_model(profile: DutProfile, capture, command: str) -> list[Finding]:
    """Every recorded cycle's s_axis_tready and m_axis_tvalid against the environment's cycle
    model of the design's handshake (dut/handshake_model.py: the pipeline shell's, sized by the
    localparams latency and fifo_depth the design declares, or the skid buffer's): the first
    cycle they differ is the finding."""
    params = capture.record.get("localparams") or {}
    if profile.handshake is Handshake.SKID_BUFFER:
        model: HandshakeModel | SkidBufferModel = SkidBufferModel()
    elif profile.handshake is Handshake.SHELL:
        model = HandshakeModel(params["latency"], params["fifo_depth"])
    else:
        return []
    tracker = HandshakeTracker(model)
    for cycle, (rst, s_valid, s_ready, m_valid, m_ready) in enumerate(
            capture.record["handshake"]):
        error = tracker.step(cycle, bool(rst), s_valid, m_ready, s_ready, m_valid)
        if error:
            return [Finding(profile.name, DefectClass.BACKPRESSURE,
                            f"handshake against the {profile.handshake.replace('_', ' ')}'s "
                            f"cycle model: {error}",
                            {"cycle": cycle, "cycles checked": tracker.checked}, command,
                            signal=", ".join((profile.input.signals.get("tready", ""),
                                              profile.output.signals["tvalid"])))]
    return []


def check_unknown(profile: DutProfile, capture, command: str) -> list[Finding]:
    """A response taken with X or Z bits on its buses (four-state simulators show them)."""
    unknown = capture.record["unknown_responses"]
    if not unknown:
        return []
    return [Finding(profile.name, DefectClass.PROTOCOL,
                    f"{unknown} of {len(capture.record['response_cycles'])} responses taken "
                    f"with X or Z bits ({capture.spec.kind} run)", {"count": unknown}, command,
                    signal=profile.output.signals.get("tdata"))]


def check_reset(profile: DutProfile, capture, reference_pass: float,
                command: str) -> list[Finding]:
    """A reset while requests are in flight: after it, the responses answer exactly the requests
    taken after it (none stale from before, none invented), in order and within the bound; a
    free-running source starts its sequence again."""
    record = capture.record
    start, end = record["reset_window"]
    after = [i for i, cycle in zip(record["request_indices"], record["request_cycles"],
                                   strict=True) if cycle >= end]
    responses = [k for k, cycle in enumerate(record["response_cycles"]) if cycle >= end]
    free_running = profile.input.kind == "none"
    findings = []
    how = f"reset at cycle {start} for {end - start} cycles"
    if not free_running and len(responses) != len(after):
        kind = "stale" if len(responses) > len(after) else "lost"
        findings.append(Finding(profile.name, DefectClass.RESET,
                                f"{len(responses)} responses after the reset to {len(after)} "
                                f"requests taken after it ({how}): beats {kind}",
                                {"requests after": len(after), "responses after": len(responses),
                                 "reset window": [start, end]}, command,
                                signal=", ".join(profile.reset.pins)))
    n = len(responses) if free_running else min(len(responses), len(after))
    if n == 0:
        return findings
    roles = {role: values[after[:n]] if not free_running and len(values) > 1 else values
             for role, values in capture.roles.items()}
    observed = {name: values[responses[:n]] for name, values in capture.responses.items()}
    error, limit = errors(profile, expected_of(profile, roles, n), observed, n)
    passing = float((error <= limit).mean())
    if passing < reference_pass - 0.05:
        what = ("do not start the sequence again" if free_running else
                "do not answer the requests taken after it")
        findings.append(Finding(profile.name, DefectClass.RESET,
                                f"the responses after the reset {what} ({how}): "
                                f"{passing:.0%} within bound (isolated: {reference_pass:.0%})",
                                {"within bound": passing, "isolated within bound":
                                 reference_pass, "reset window": [start, end]}, command,
                                signal=", ".join(profile.reset.pins)))
    return findings


def check_order(profile: DutProfile, capture, command: str, how: str) -> list[Finding]:
    """Between resets (a directed run's, from its handshake record), the responses answer the
    requests taken since the last reset in order and within the bound: none stale from before
    it, none invented, none out of order or wrong. Requests still inside when the run ends are
    not counted against it."""
    record = capture.record
    resets = {cycle for cycle, row in enumerate(record["handshake"]) if row[0]}
    starts = sorted(cycle for cycle in resets if cycle - 1 not in resets)
    epoch_requests: dict[int, list[int]] = {}
    epoch_responses: dict[int, list[int]] = {}
    for index, cycle in zip(record["request_indices"], record["request_cycles"], strict=True):
        epoch_requests.setdefault(bisect_right(starts, cycle), []).append(index)
    for position, cycle in enumerate(record["response_cycles"]):
        epoch_responses.setdefault(bisect_right(starts, cycle), []).append(position)
    requests: list[int] = []
    responses: list[int] = []
    for epoch, answered in sorted(epoch_responses.items()):
        asked = epoch_requests.get(epoch, [])
        if len(answered) > len(asked):
            cycle = record["response_cycles"][answered[len(asked)]]
            since = f"the reset at cycle {starts[epoch - 1]}" if epoch else "the start"
            return [Finding(profile.name, DefectClass.RESET if epoch else DefectClass.PROTOCOL,
                            f"{len(answered)} responses to {len(asked)} requests taken since "
                            f"{since} ({how}): the response at cycle {cycle} answers no request",
                            {"cycle": cycle, "requests": len(asked),
                             "responses": len(answered)}, command,
                            signal=profile.output.signals.get("tvalid"))]
        requests += asked[:len(answered)]
        responses += answered
    if not responses:
        return []
    n = len(responses)
    order = np.asarray(requests)
    roles = {role: values[order] if len(values) > 1 else values
             for role, values in capture.roles.items()}
    observed = {name: values[np.asarray(responses)] for name, values in capture.responses.items()}
    error, limit = errors(profile, expected_of(profile, roles, n), observed, n)
    wrong = np.flatnonzero(error > limit)
    if not len(wrong):
        return []
    first = int(wrong[0])
    cycle = record["response_cycles"][responses[first]]
    return [Finding(profile.name, DefectClass.BACKPRESSURE,
                    f"{len(wrong)} of {n} responses do not answer their request in order "
                    f"({how}): the first at cycle {cycle}, request {requests[first]}, error "
                    f"{float(error[first]):.3g} against {float(limit[first]):.3g}",
                    {"cycle": cycle, "request": requests[first], "wrong": len(wrong),
                     "responses": n}, command, signal=profile.output.signals.get("tdata"))]


def _held_view_and_alpha(profile: DutProfile, roles: dict[str, np.ndarray]
                         ) -> tuple[np.ndarray, float]:
    """The unit view (golden axes) and the roughness of a run that holds them."""
    alpha = float((profile.format_of("alpha") or references.Q31).to_real(roles["alpha"][0]))
    view = references.to_golden(references.Q31.to_real(np.asarray(roles["view"][0])),
                                profile.normal_axis)
    return view / np.linalg.norm(view), alpha


def _directions(profile: DutProfile, outputs: dict[str, np.ndarray], n: int, raw: bool
                ) -> np.ndarray:
    """(n, 3) output vectors in the golden's axes, from raw codes or real values."""
    formats = profile.output.formats
    m = np.stack([formats[f].to_real(outputs[f][:n]) if raw
                  else np.asarray(outputs[f][:n], dtype=np.float64)
                  for f in references.VNDF_OUTPUTS], axis=-1)
    return references.to_golden(m, profile.normal_axis)


def check_distribution(profile: DutProfile, capture, command: str) -> tuple[list[Finding],
                                                                              dict[str, Any]]:
    """VNDF chi-square (Mitsuba 3's test, stats/chi2_vndf.py) of a run at one view and alpha."""
    n = len(capture.record["response_cycles"])
    view, alpha = _held_view_and_alpha(profile, capture.roles)
    m = _directions(profile, capture.responses, n, raw=True)
    lengths = np.linalg.norm(m, axis=1)
    usable = lengths > 0
    m = m[usable] / lengths[usable, None]
    result = chi2_vndf.chi2_test(m, alpha, view)
    # detectability N*: the fewest usable samples, doubling from 2^6, at which the test rejects
    n_star = next((size for size in (1 << k for k in range(6, 31)) if size <= len(m)
                   and chi2_vndf.chi2_test(m[:size], alpha, view).rejects(SIGNIFICANCE)), None)
    # impossible samples, exactly rather than by cell: behind the view's terminator or below
    # the horizon, where the VNDF has no density at all (stats/support.py measures our own)
    summary = {"samples": int(n), "zero-length": int((~usable).sum()), "alpha": alpha,
               "view": view.tolist(), "p_value": float(result.p_value),
               "zero_cell_hits": int(result.zero_cell_hits), "n_star": n_star,
               "usable": int(len(m)), "behind_view": int((m @ view < 0).sum()),
               "below_horizon": int((m[:, 2] < 0).sum())}
    if not result.rejects(SIGNIFICANCE) and usable.all():
        return [], summary
    return [Finding(profile.name, DefectClass.DISTRIBUTION,
                    f"VNDF chi-square rejects at alpha {alpha:.3f}: p = {result.p_value:.3g}, "
                    f"{result.zero_cell_hits} samples in cells where the VNDF has no density "
                    f"({summary['behind_view']} behind the view, {summary['below_horizon']} "
                    f"below the horizon), {int((~usable).sum())} zero vectors of {n}", summary,
                    command)], summary


def _pulled_back(m: np.ndarray, alpha: float, view: np.ndarray) -> tuple[np.ndarray, int]:
    """Output vectors pulled back to the unit square; a zero vector (no sample) at the origin,
    where it raises the discrepancy as a missing point would. Also how many there were."""
    lengths = np.linalg.norm(m, axis=1)
    usable = lengths > 0
    unit = np.where(usable[:, None], m / np.where(usable, lengths, 1.0)[:, None], [0, 0, 1])
    points = sample_discrepancy.pull_back(unit, alpha, np.tile(view, (len(m), 1)))
    points[~usable] = 0.0
    return points, int((~usable).sum())


def check_discrepancy(profile: DutProfile, capture, command: str, samples: int,
                      rng: np.random.Generator) -> tuple[list[Finding], dict[str, Any]]:
    """The pulled-back discrepancy test (stats/sample_discrepancy.py) of a run of pixels'
    scrambled Sobol samples at one view and roughness: each pixel's T^2 of the design's outputs
    pulled back, paired with the T^2 of the same requests' reference outputs (the model, or the
    float64 golden) pulled back; a one-sided paired t-test says whether the design's points sit
    further from a net than the reference's. The excess over independent ideal scrambles
    (scipy's) is measured beside it. A free-running source's first outputs up to a multiple of
    `samples` are dropped, so its blocks are aligned in the index."""
    from scipy import stats

    n = len(capture.record["response_cycles"])
    first = (-int(profile.check.parameters.get("first_index", 0)) % samples
             if profile.input.kind == "none" else 0)
    pixels = (n - first) // samples
    if pixels < 2:
        return [Finding(profile.name, DefectClass.DISTRIBUTION,
                        f"the discrepancy run answered {n} of {first + 2 * samples} samples: "
                        f"too few for two pixels", {"responses": n}, command)], {}
    view, alpha = _held_view_and_alpha(profile, capture.roles)
    expected = expected_of(profile, capture.roles, n)
    rows = slice(first, first + pixels * samples)
    design, missing = _pulled_back(_directions(profile, capture.responses, n, raw=True)[rows],
                                   alpha, view)
    wanted, _ = _pulled_back(_directions(profile, expected.outputs, n,
                                         raw=profile.check.bound.kind == "bit_exact")[rows],
                             alpha, view)
    design_t2 = sample_discrepancy.t_squared(design, samples)
    wanted_t2 = sample_discrepancy.t_squared(wanted, samples)
    ideal = sample_discrepancy.discrepancy_test(
        design_t2, sample_discrepancy.reference_t_squared(samples, pixels, rng))
    p_value = 1.0 if np.array_equal(design_t2, wanted_t2) else float(
        stats.ttest_rel(design_t2, wanted_t2, alternative="greater").pvalue)
    summary = {"pixels": pixels, "samples per pixel": samples, "zero-length": missing,
               "T^2 mean": float(design_t2.mean()), "reference T^2 mean": float(wanted_t2.mean()),
               "excess over reference": float(design_t2.mean() / wanted_t2.mean() - 1.0),
               "p_value": p_value, "excess over ideal": ideal.excess,
               "p_value ideal": ideal.p_value}
    if p_value >= SIGNIFICANCE:
        return [], summary
    return [Finding(profile.name, DefectClass.DISTRIBUTION,
                    f"pulled-back discrepancy: the outputs' mean T^2 is "
                    f"{design_t2.mean() / wanted_t2.mean():.4g} times the reference's on the same "
                    f"requests (p = {p_value:.3g}, {pixels} pixels of {samples} samples, "
                    f"{missing} zero vectors), {ideal.excess + 1:.4g} times ideal scrambles",
                    summary, command)], summary
