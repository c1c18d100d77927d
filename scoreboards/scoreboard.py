"""Checkers of the environment: in-order bit-exact scoreboard, accuracy against float64, latency
and II. Each subscribes to the monitors' analysis ports (requests, responses, handshake samples,
resets) and keeps its own log of the requests it needs.

Expected responses come from the bit-exact model, evaluated in numpy over all requests waiting
at the moment a response needs them (a batch of about LATENCY requests), and each response is
compared as it arrives.
"""

from __future__ import annotations

from collections import deque
from pathlib import Path

import numpy as np
from pyuvm import ConfigDB, uvm_component, uvm_subscriber

from sampler_uvm.stats import accuracy
from sampler_uvm.vocabulary.messages import Beat, BeatLog, HandshakeSample, ResetEvent
from sampler_uvm.vocabulary.run_config import EnvConfig

AnalysisImp = uvm_subscriber.uvm_AnalysisImp  # an analysis export that calls one method
SKEW_SEARCH = 3  # request offsets tried when diagnosing a misaligned sideband
DIAGNOSIS_WINDOW = 8  # responses compared after the first mismatch before failing
LATENCY_FILE = "latency.csv"
MASK64 = (1 << 64) - 1


def expected_responses(columns: dict[str, np.ndarray], config: EnvConfig) -> list[dict[str, int]]:
    """The model's response fields for a block of requests, one dict per response."""
    table = config.port_level.expected(columns, config.rtl)
    lists = {k: v.tolist() for k, v in table.items()}
    return [{k: lists[k][i] for k in lists} for i in range(len(columns["alpha"]))]


class InOrderScoreboard(uvm_component):
    """Every response equals the model's, in order, as it arrives; nothing lost or extra."""

    def build_phase(self):
        self.config: EnvConfig = ConfigDB().get(self, "", "env_config")
        self.requests = BeatLog(self.config.port_level.request)
        self.expected: deque = deque()
        self.next_unmodelled = 0  # first request without an expected response yet
        self.answered = 0  # requests whose response has been checked (or dropped by reset)
        self.checked = 0
        self.mismatches: list[tuple[int, dict, dict, int]] = []
        self.request_export = AnalysisImp("request_export", self, self.requests.append)
        self.response_export = AnalysisImp("response_export", self, self.write_response)
        self.reset_export = AnalysisImp("reset_export", self, self.write_reset)

    def write_reset(self, event: ResetEvent) -> None:
        """Requests in flight when reset rises get no response."""
        self.expected.clear()
        self.next_unmodelled = len(self.requests)
        self.answered = len(self.requests)

    def write_response(self, beat: Beat) -> None:
        if not self.expected:
            if self.next_unmodelled >= len(self.requests):
                self.fail_now(f"response at cycle {beat.cycle} with no request outstanding "
                              "(a beat was duplicated or invented)")
            columns = self.requests.columns(self.next_unmodelled, len(self.requests))
            self.expected.extend(expected_responses(columns, self.config))
            self.next_unmodelled = len(self.requests)
        expected = self.expected.popleft()
        actual = beat.values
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
        u0, u1 = self.config.port_level.u(request)
        lines = [f"response {index} (cycle {cycle}) differs from the model, "
                 f"{self.config.rtl.name}, seed {self.config.seed}; {len(self.mismatches)} of "
                 f"the {DIAGNOSIS_WINDOW + 1} responses from there differ",
                 f"  request: {fields}, u0={int(u0[0])} ({u0[0] / 2**32:.6f}), "
                 f"u1={int(u1[0])} ({u1[0] / 2**32:.6f})"]
        for key in expected:
            mark = "" if expected[key] == actual[key] else (
                f"   <- differs, xor {(expected[key] ^ actual[key]) & MASK64:#x}")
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
        got = expected_responses(donor, self.config)[0]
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
        answered = self._answered_request(index, actual)
        if answered is not None:
            offset = answered - index
            what = "lost" if offset > 0 else "duplicated"
            return (f"{abs(offset)} beat(s) {what} (or reordered) before response {index}: "
                    f"it is the model's response to request {answered}")
        return (f"no sideband skew of up to +-{SKEW_SEARCH} cycles explains it, and it is the "
                "model's response to no other request: a data path error")

    def _answered_request(self, index: int, actual: dict) -> int | None:
        """The other request whose model response this one is, nearest to index first: among
        the requests carrying the identity fields the response echoes (pixel_id and
        sample_index, or the tag), or every request when the port echoes none. However many
        beats a stall lost before it (a deeper pipeline loses more), the answer is found."""
        request_names = set(self.config.port_level.request.names) - {"last"}
        identity = [n for n in self.config.port_level.response.names if n in request_names]
        columns = self.requests.columns(0, len(self.requests))
        same = np.ones(len(self.requests), dtype=bool)
        for name in identity:
            same &= columns[name] == actual[name]
        candidates = sorted((j for j in np.nonzero(same)[0].tolist() if j != index),
                            key=lambda j: abs(j - index))
        return next((j for j in candidates if self._matches(index, actual, j, False)), None)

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
        self.requests = BeatLog(self.config.port_level.request)
        self.responses: list[tuple[int, int, int, int]] = []
        self.base = 0  # index of the first request of self.responses
        self.worst_ratio = 0.0
        self.checked = 0
        self.undefined = 0  # valid responses with no float64 reference (a view exactly -z)
        self.request_export = AnalysisImp("request_export", self, self.requests.append)
        self.response_export = AnalysisImp("response_export", self, self.write_response)
        self.reset_export = AnalysisImp("reset_export", self, self.write_reset)

    def write_reset(self, event: ResetEvent) -> None:
        self.check_batch()
        self.base = len(self.requests)

    def write_response(self, beat: Beat) -> None:
        r = beat.values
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
        undefined = accuracy.reference_undefined(columns["wi"])
        self.undefined += int(np.sum(undefined & (answer[:, 3] == 0)))
        valid = (answer[:, 3] == 0) & ~undefined
        u0, u1 = self.config.port_level.u(columns)
        alpha, wi, m = columns["alpha"][valid], columns["wi"][valid], answer[valid, :3]
        with np.errstate(invalid="ignore"):
            error = accuracy.ggx_angle_error(u0[valid], u1[valid], alpha, wi, m)
        bound = accuracy.ggx_angle_bound(u0[valid], u1[valid], alpha, wi, self.config.rtl)
        if np.isnan(error).any():
            i = int(np.nonzero(np.isnan(error))[0][0])
            raise AssertionError(f"accuracy: no float64 reference for u0={u0[valid][i]} "
                                 f"u1={u1[valid][i]} alpha={alpha[i]} wi={wi[i].tolist()}, a "
                                 f"view accuracy.reference_undefined does not name; reproduce: "
                                 f"{self.config.repro}")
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
                         f"error/bound {self.worst_ratio:.3f}; {self.undefined} at a view exactly "
                         "-z, where the float64 reference is undefined, not judged")


class LatencyChecker(uvm_component):
    """Responses leave as a queue with one server does: never sooner than LATENCY after their
    request nor in the cycle of the one before, and, while the sink never stalled (tready low)
    during a beat's flight, exactly at max(request + LATENCY, previous response + 1) (a backlog
    an earlier stall left in the output FIFO drains at one per cycle); II = 1 when the source
    never paused and the sink never stalled. On a lanes top a transfer is timed by its lane 0
    (every lane of it shares its handshake)."""

    def build_phase(self):
        self.config: EnvConfig = ConfigDB().get(self, "", "env_config")
        self.latency = ConfigDB().get(self, "", "bus").localparams["latency"]  # from its profile
        self.request_cycles: deque = deque()
        self.latencies: list[int] = []
        self.first_request = None
        self.last_response = None
        self.previous_response: int | None = None  # since the last reset
        self.last_stall = -1  # last cycle m_axis_tready was seen low
        self.count = 0
        self.request_export = AnalysisImp("request_export", self, self.write_request)
        self.response_export = AnalysisImp("response_export", self, self.write_response)
        self.handshake_export = AnalysisImp("handshake_export", self, self.write_handshake)
        self.reset_export = AnalysisImp("reset_export", self, self.write_reset)

    def write_reset(self, event: ResetEvent) -> None:
        self.request_cycles.clear()
        self.previous_response = None

    def write_handshake(self, sample: HandshakeSample) -> None:
        if sample.m_ready != 1:
            self.last_stall = sample.cycle

    def write_request(self, beat: Beat) -> None:
        if beat.lane:  # a transfer's timing is its lane 0's
            return
        self.request_cycles.append(beat.cycle)
        if self.first_request is None:
            self.first_request = beat.cycle

    def write_response(self, beat: Beat) -> None:
        if beat.lane:
            return
        if not self.request_cycles:
            raise AssertionError(
                f"latency: response {self.count} came at cycle {beat.cycle} with no request "
                f"outstanding (a stale or invented response); reproduce: {self.config.repro}")
        accepted = self.request_cycles.popleft()
        latency = beat.cycle - accepted
        self.latencies.append(latency)
        self.count += 1
        before = self.previous_response
        earliest = accepted + self.latency if before is None else max(accepted + self.latency,
                                                                      before + 1)
        self.previous_response = self.last_response = beat.cycle
        stalled = self.last_stall >= accepted
        if beat.cycle < earliest or (not stalled and beat.cycle != earliest):
            raise AssertionError(
                f"latency: response {self.count - 1} came {latency} cycles after its request "
                f"(accepted at cycle {accepted}, left at cycle {beat.cycle}); expected "
                f"{'no sooner than' if stalled else 'exactly'} cycle {earliest} (LATENCY "
                f"{self.latency}, the previous response at cycle {before}) "
                f"as the sink {'stalled' if stalled else 'never stalled'} meanwhile; "
                f"reproduce: {self.config.repro}")

    def check_phase(self):
        if not self.count:
            return
        gap_free = self.config.source.kind == "none" and self.last_stall < self.first_request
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
