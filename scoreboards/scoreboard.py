"""Checkers of the environment: in-order bit-exact scoreboard, accuracy against float64, latency
and alignment. Each subscribes to the request and response monitors.

Expected responses come from the bit-exact model, evaluated in numpy over all requests waiting
at the moment a response needs them (a batch of about LATENCY requests), and each response is
compared as it arrives.
"""

from __future__ import annotations

from collections import deque
from pathlib import Path

import cocotb
import numpy as np
from pyuvm import ConfigDB, uvm_component, uvm_subscriber

from sampler_uvm.dut import model
from sampler_uvm.env.axis import AxisBeat
from sampler_uvm.env.config import EnvConfig
from sampler_uvm.scoreboards import accuracy

_MASK32 = (1 << 32) - 1
SKEW_SEARCH = 3  # request offsets tried when diagnosing a misaligned sideband
DIAGNOSIS_WINDOW = 8  # responses compared after the first mismatch before failing
LATENCY_FILE = "latency.csv"


def _signed32(value: int) -> int:
    return value - (1 << 32) if value >> 31 else value


def decode_request(beat: AxisBeat, level: str) -> dict[str, int]:
    """Request fields of an s_axis beat."""
    fields = {"alpha": _signed32(beat.user & _MASK32),
              "wi_x": _signed32(beat.user >> 32 & _MASK32),
              "wi_y": _signed32(beat.user >> 64 & _MASK32),
              "wi_z": _signed32(beat.user >> 96 & _MASK32), "last": beat.last}
    if level == "top":
        fields.update(sample_index=beat.data & _MASK32, pixel_id=beat.data >> 32)
    else:
        fields.update(u0=beat.data & _MASK32, u1=beat.data >> 32, tag=beat.user >> 128)
    return fields


def decode_response(beat: AxisBeat, level: str) -> dict[str, int]:
    """Response fields of an m_axis beat."""
    fields = {"m_x": _signed32(beat.data & _MASK32), "m_y": _signed32(beat.data >> 32 & _MASK32),
              "m_z": _signed32(beat.data >> 64 & _MASK32), "pad": beat.data >> 96,
              "last": beat.last}
    if level == "top":
        fields.update(sample_index=beat.user & _MASK32, pixel_id=beat.user >> 32 & _MASK32,
                      error=beat.user >> 64)
    else:
        fields.update(tag=beat.user & ((1 << 64) - 1), error=beat.user >> 64)
    return fields


class RequestTable:
    """Accepted requests, decoded once and shared by the checkers (ConfigDB "request_table");
    handed out as numpy columns, which is what the model is evaluated on."""

    COLUMNS = ("sample_index", "pixel_id", "u0", "u1", "alpha", "wi_x", "wi_y", "wi_z", "last",
               "tag", "cycle")

    def __init__(self, level: str):
        self.level = level
        self.rows: list[tuple] = []

    def append(self, beat: AxisBeat) -> None:
        fields = decode_request(beat, self.level)
        self.rows.append(tuple(fields.get(c, 0) for c in self.COLUMNS[:-1]) + (beat.cycle,))

    def __len__(self) -> int:
        return len(self.rows)

    def columns(self, start: int, stop: int) -> dict[str, np.ndarray]:
        block = np.array(self.rows[start:stop], dtype=np.int64).reshape(-1, len(self.COLUMNS))
        out = {c: block[:, i] for i, c in enumerate(self.COLUMNS)}
        out["wi"] = block[:, 5:8]
        return out

    def u(self, columns: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        """(u0, u1) as u32 of these requests: given at block level, from the model at top."""
        if self.level == "top":
            return model.scrambled_sobol(columns["sample_index"], columns["pixel_id"])
        return columns["u0"].astype(np.uint64), columns["u1"].astype(np.uint64)


def expected_responses(columns: dict[str, np.ndarray], level: str,
                       config: model.SamplerConfig) -> list[dict[str, int]]:
    """The model's response fields for a block of requests."""
    if level == "top":
        m, error = model.sample(columns["sample_index"], columns["pixel_id"], columns["alpha"],
                                columns["wi"], config)
        ids = {"sample_index": columns["sample_index"], "pixel_id": columns["pixel_id"]}
    else:
        m = model.ggx_vndf(columns["u0"], columns["u1"], columns["alpha"], columns["wi"], config)
        error = model.ggx_vndf_error(columns["alpha"], columns["wi"])
        ids = {"tag": columns["tag"]}
    table = {"m_x": m[:, 0], "m_y": m[:, 1], "m_z": m[:, 2], "pad": np.zeros(len(m), np.int64),
             "last": columns["last"], "error": error.astype(np.int64), **ids}
    lists = {k: np.asarray(v).tolist() for k, v in table.items()}
    return [{k: lists[k][i] for k in lists} for i in range(len(m))]


class AnalysisForward(uvm_subscriber):
    """Hands an analysis write to one method of its parent."""

    def __init__(self, name, parent, method):
        super().__init__(name, parent)
        self.method = method

    def write(self, beat):
        self.method(beat)


class InOrderScoreboard(uvm_component):
    """Every response equals the model's, in order, as it arrives; nothing lost or extra."""

    def build_phase(self):
        self.config: EnvConfig = ConfigDB().get(self, "", "env_config")
        self.requests: RequestTable = ConfigDB().get(self, "", "request_table")
        self.expected: deque = deque()
        self.next_unmodelled = 0  # first request without an expected response yet
        self.answered = 0  # requests whose response has been checked (or dropped by reset)
        self.checked = 0
        self.mismatches: list[tuple[int, dict, dict, int]] = []
        self.response_export = AnalysisForward("response_export", self, self.write_response)

    def on_reset(self, cycle: int) -> None:
        """Requests in flight when reset rises get no response."""
        self.expected.clear()
        self.next_unmodelled = len(self.requests)
        self.answered = len(self.requests)

    def write_response(self, beat: AxisBeat) -> None:
        if not self.expected:
            if self.next_unmodelled >= len(self.requests):
                self.fail_now(f"response at cycle {beat.cycle} with no request outstanding "
                              "(a beat was duplicated or invented)")
            columns = self.requests.columns(self.next_unmodelled, len(self.requests))
            self.expected.extend(expected_responses(columns, self.config.level, self.config.rtl))
            self.next_unmodelled = len(self.requests)
        expected = self.expected.popleft()
        actual = decode_response(beat, self.config.level)
        index = self.answered
        self.answered += 1
        if actual != expected:
            self.mismatches.append((index, expected, actual, beat.cycle))
        elif not self.mismatches:
            self.checked += 1
        # after the first mismatch, a few more responses let the diagnosis see a pattern
        if self.mismatches and index - self.mismatches[0][0] >= DIAGNOSIS_WINDOW:
            self.fail_now(self.mismatch_report())

    def fail_now(self, message: str) -> None:
        raise AssertionError(f"{message}\nreproduce: {self.config.repro}")

    def mismatch_report(self) -> str:
        index, expected, actual, cycle = self.mismatches[0]
        request = self.requests.columns(index, index + 1)
        fields = {k: int(v[0]) for k, v in request.items() if k != "wi"}
        u0, u1 = self.requests.u(request)
        lines = [f"response {index} (cycle {cycle}) differs from the model, "
                 f"{self.config.rtl.name}, seed {self.config.seed}; {len(self.mismatches)} of "
                 f"the {DIAGNOSIS_WINDOW + 1} responses from there differ",
                 f"  request: {fields}, u0={int(u0[0])} ({u0[0] / 2**32:.6f}), "
                 f"u1={int(u1[0])} ({u1[0] / 2**32:.6f})"]
        for key in expected:
            mark = "" if expected[key] == actual[key] else (
                f"   <- differs, xor {(expected[key] ^ actual[key]) & 0xFFFFFFFFFFFFFFFF:#x}")
            lines.append(f"  {key:13s} expected {expected[key]:>12} actual {actual[key]:>12}{mark}")
        m_actual = np.array([[actual["m_x"], actual["m_y"], actual["m_z"]]])
        with np.errstate(all="ignore"):
            angle = accuracy.ggx_angle_error(u0, u1, request["alpha"], request["wi"], m_actual)
        lines.append(f"  angular error of the response against float64 caps: {angle[0]:.3e} rad")
        lines.append("  diagnosis: " + self.diagnose())
        return "\n".join(lines)

    def _matches(self, index: int, actual: dict, other: int, swap_sideband: bool) -> bool:
        """Whether response index equals the model of request index with the sideband of
        request other (swap_sideband) or of request other as a whole."""
        donor = self.requests.columns(other, other + 1)
        if swap_sideband:
            own = self.requests.columns(index, index + 1)
            donor = {**own, "alpha": donor["alpha"], "wi": donor["wi"]}
        got = expected_responses(donor, self.config.level, self.config.rtl)[0]
        return all(got[k] == actual[k] for k in ("m_x", "m_y", "m_z", "error"))

    def diagnose(self) -> str:
        """A sideband shim offset if one offset explains every mismatch it can be tested on;
        else lost or duplicated beats if the first mismatch is a neighbour's response."""
        offsets = [k for j in range(1, SKEW_SEARCH + 1) for k in (-j, j)]
        for offset in offsets:
            testable = [(i, a) for i, _, a, _ in self.mismatches
                        if 0 <= i + offset < len(self.requests)]
            if testable and all(self._matches(i, a, i + offset, True) for i, a in testable):
                return (f"sideband shim off by {offset} cycles: each of the {len(testable)} "
                        f"mismatches equals the model with alpha/wi of request j{offset:+d} and "
                        "the sample of request j")
        index, _, actual, _ = self.mismatches[0]
        for offset in offsets:
            if 0 <= index + offset < len(self.requests) and self._matches(
                    index, actual, index + offset, False):
                what = "lost" if offset > 0 else "duplicated"
                return (f"{abs(offset)} beat(s) {what} (or reordered) before response {index}: "
                        f"it is the model's response to request {index + offset}")
        return "no misalignment of up to +-3 requests explains it: a data path error"

    def check_phase(self):
        if self.mismatches:
            self.fail_now(self.mismatch_report())
        missing = len(self.requests) - self.answered
        if missing:
            raise AssertionError(f"{missing} of {len(self.requests)} requests never got a "
                                 f"response (lost); reproduce: {self.config.repro}")


class AccuracyChecker(uvm_component):
    """Every valid response within the configuration's derived angular bound of float64 caps."""

    BATCH = 4096

    def build_phase(self):
        self.config: EnvConfig = ConfigDB().get(self, "", "env_config")
        self.requests: RequestTable = ConfigDB().get(self, "", "request_table")
        self.responses: list[tuple[int, int, int, int]] = []
        self.base = 0  # index of the first request of self.responses
        self.worst_ratio = 0.0
        self.checked = 0
        self.response_export = AnalysisForward("response_export", self, self.write_response)

    def on_reset(self, cycle: int) -> None:
        self.check_batch()
        self.base = len(self.requests)

    def write_response(self, beat: AxisBeat) -> None:
        r = decode_response(beat, self.config.level)
        self.responses.append((r["m_x"], r["m_y"], r["m_z"], r["error"]))
        if len(self.responses) >= self.BATCH:
            self.check_batch()

    def check_batch(self) -> None:
        if not self.responses:
            return
        columns = self.requests.columns(self.base, self.base + len(self.responses))
        self.base += len(self.responses)
        answer = np.array(self.responses, dtype=np.int64)
        self.responses = []
        valid = answer[:, 3] == 0
        u0, u1 = self.requests.u(columns)
        alpha, wi, m = columns["alpha"][valid], columns["wi"][valid], answer[valid, :3]
        error = accuracy.ggx_angle_error(u0[valid], u1[valid], alpha, wi, m)
        bound = accuracy.ggx_angle_bound(u0[valid], u1[valid], alpha, wi, self.config.rtl)
        self.checked += int(valid.sum())
        if len(error):
            self.worst_ratio = max(self.worst_ratio, float(np.max(error / bound)))
        over = np.nonzero(error > bound)[0]
        if len(over):
            i = over[0]
            raise AssertionError(
                f"accuracy: {len(over)} responses beyond their bound, first u0={u0[valid][i]} "
                f"u1={u1[valid][i]} alpha={alpha[i]} wi={wi[i].tolist()}: angle {error[i]:.3e} "
                f"rad > bound {bound[i]:.3e}; reproduce: {self.config.repro}")

    def check_phase(self):
        self.check_batch()
        self.logger.info(f"accuracy: {self.checked} responses within their bound, worst "
                         f"error/bound {self.worst_ratio:.3f}")


class LatencyChecker(uvm_component):
    """Constant LATENCY while the sink never stalled during a beat's flight; never less than
    LATENCY otherwise; II = 1 when the source never paused and the sink never stalled."""

    def build_phase(self):
        self.config: EnvConfig = ConfigDB().get(self, "", "env_config")
        self.latency = int(cocotb.top.LATENCY.value)
        self.sink = None  # the sink driver, set by the environment: its last stall cycle
        self.request_cycles: deque = deque()
        self.latencies: list[int] = []
        self.first_request = None
        self.last_response = None
        self.count = 0
        self.request_export = AnalysisForward("request_export", self, self.write_request)
        self.response_export = AnalysisForward("response_export", self, self.write_response)

    def on_reset(self, cycle: int) -> None:
        self.request_cycles.clear()

    def write_request(self, beat: AxisBeat) -> None:
        self.request_cycles.append(beat.cycle)
        if self.first_request is None:
            self.first_request = beat.cycle

    def write_response(self, beat: AxisBeat) -> None:
        accepted = self.request_cycles.popleft()
        latency = beat.cycle - accepted
        self.latencies.append(latency)
        self.count += 1
        self.last_response = beat.cycle
        stalled = self.sink.last_stall_cycle >= accepted
        if latency < self.latency or (not stalled and latency != self.latency):
            raise AssertionError(
                f"latency: response {self.count - 1} came {latency} cycles after its request "
                f"(accepted at cycle {accepted}); LATENCY is {self.latency} and the sink "
                f"{'stalled' if stalled else 'never stalled'} meanwhile; "
                f"reproduce: {self.config.repro}")

    def check_phase(self):
        if not self.count:
            return
        gap_free = self.config.source.kind == "none" and self.sink.profile.kind == "always"
        span = self.last_response - self.first_request + 1
        if gap_free and span != self.count + self.latency:
            raise AssertionError(f"II: {self.count} responses took {span} cycles from the first "
                                 f"request, expected {self.count + self.latency} for II = 1; "
                                 f"reproduce: {self.config.repro}")
        # the run folder is the simulator's working directory: the report reads this file
        Path(LATENCY_FILE).write_text("latency_cycles\n" + "".join(f"{v}\n"
                                                                   for v in self.latencies))
        self.logger.info(f"latency: {self.count} responses, min {min(self.latencies)} max "
                         f"{max(self.latencies)} cycles (LATENCY {self.latency})"
                         + (f"; II = 1 over {span} cycles" if gap_free else ""))
