"""Request sequences. Each builds its requests in numpy (sequences.stimulus) and sends them in
RequestBursts; each sequence draws from a random stream of its own, seeded from the run's seed
and its name (EnvConfig.rng), so its requests do not depend on the traffic's timing. A sequence
returns when the driver has handed its last request to the DUT (item_done comes at the
handshake of a burst's last beat)."""

from __future__ import annotations

import numpy as np
from pyuvm import ConfigDB, uvm_sequence

from sampler_uvm.dut import fixed_point, model
from sampler_uvm.dut.inverses import sample_indices_for
from sampler_uvm.dut.ports import PortLevel
from sampler_uvm.sequences import corpus, stimulus
from sampler_uvm.sequences.items import bursts_from_arrays

_U32 = np.uint64


def stream_name(name: str, first_tag: int) -> str:
    """The random stream (EnvConfig.rng) of the sequence of that name and first tag."""
    return f"sequence {name} from tag {first_tag}"


class RequestSequence(uvm_sequence):
    """Base: sends the requests that make_requests() returns."""

    def __init__(self, name: str, count: int, level: PortLevel, first_tag: int = 0):
        super().__init__(name)
        self.count = count
        self.level = level
        self.first_tag = first_tag
        self.sent = 0

    def rng(self) -> np.random.Generator:
        config = ConfigDB().get(None, "", "env_config")
        return config.rng(stream_name(self.get_name(), self.first_tag))

    def make_requests(self, rng: np.random.Generator) -> dict[str, np.ndarray]:
        return stimulus.random_requests(self.level, rng, self.count)

    def tlast(self, rng: np.random.Generator, n: int) -> np.ndarray:
        return np.zeros(n, dtype=bool)

    async def send(self, arrays: dict[str, np.ndarray], last: np.ndarray) -> None:
        for burst in bursts_from_arrays(arrays, self.level, self.first_tag + self.sent, last):
            await self.start_item(burst)
            await self.finish_item(burst)
            self.sent += burst.requests

    async def body(self):
        rng = self.rng()
        arrays = self.make_requests(rng)
        await self.send(arrays, self.tlast(rng, len(arrays["alpha"])))


class RandomSequence(RequestSequence):
    """Random requests with their corner values first (stimulus.sampler_requests /
    ggx_requests): log-uniform alpha with its extremes, normal, grazing and below-horizon
    views, uniform azimuth, about 2% invalid."""


class CornerSequence(RequestSequence):
    """Directed corners only: every u corner against every alpha corner and special view."""

    def make_requests(self, rng):
        views = stimulus.view_vectors(rng, 6)
        u = stimulus.U_CORNERS
        grid = np.array(np.meshgrid(np.arange(len(u)), np.arange(len(stimulus.ALPHA_CORNERS)),
                                    np.arange(len(views)), indexing="ij")).reshape(3, -1)
        arrays = {"u0": u[grid[0]], "u1": u[::-1][grid[0]],
                  "alpha": stimulus.ALPHA_CORNERS[grid[1]], "wi": views[grid[2]]}
        n = len(arrays["alpha"])
        if not self.level.u_given:
            target = sample_indices_for(u0=arrays["u0"], pixel_id=np.zeros(n, dtype=_U32))
            arrays.update(sample_index=target, pixel_id=np.zeros(n, dtype=_U32))
        self.count = n
        return arrays


class SidebandVaryingSequence(RequestSequence):
    """alpha and wi change on every beat (no two neighbours equal), so a shim one cycle off
    cannot hide behind equal neighbours."""

    def make_requests(self, rng):
        arrays = super().make_requests(rng)
        n = len(arrays["alpha"])
        arrays["alpha"] = stimulus.random_alpha_q31(rng, n)
        arrays["wi"] = stimulus.view_vectors(rng, n + 6)[6:]
        same = np.nonzero(arrays["alpha"][1:] == arrays["alpha"][:-1])[0] + 1
        arrays["alpha"][same] += 1
        return arrays


class BurstSequence(RequestSequence):
    """Random requests in bursts of 1..64 beats, tlast on each burst's last beat."""

    def tlast(self, rng, n):
        last = np.zeros(n, dtype=bool)
        position = 0
        while position < n:
            position += int(rng.integers(1, 65))
            last[min(position, n) - 1] = True
        return last


class PacketSequence(RequestSequence):
    """Random requests as one tlast-delimited packet: tlast on the last beat only."""

    def tlast(self, rng, n):
        last = np.zeros(n, dtype=bool)
        last[-1:] = True
        return last


class InvalidSequence(RequestSequence):
    """Only bad requests, interleaved with valid ones: alpha <= 0, zero and short view vectors,
    lengths either side of 0.5, and a stretched view that rounds to zero."""

    def make_requests(self, rng):
        arrays = super().make_requests(rng)
        n = len(arrays["alpha"])
        kind = np.arange(n) % 7
        arrays["alpha"][kind == 0] = 0
        arrays["alpha"][kind == 1] = -int(rng.integers(1, 1 << 31))
        arrays["wi"][kind == 2] = 0
        arrays["wi"][kind == 3] = fixed_point.q31([0.0, 0.2, 0.1])
        arrays["wi"][kind == 4] = fixed_point.q31([0.0, 0.0, 0.5 - 2**-20])
        arrays["alpha"][kind == 5] = 1
        arrays["wi"][kind == 5] = fixed_point.q31([0.9, 0.0, 0.0])
        return arrays  # kind 6 stays valid


class UTargetedSequence(RequestSequence):
    """Top level: requests whose u0 (and/or u1) fall in a given range, found by inverting the
    model's bijective chain (index shuffle, Sobol matrix, scramble), not by search."""

    def __init__(self, name, count, level, u0_range=None, u1_range=None, first_tag=0):
        super().__init__(name, count, level, first_tag)
        self.u0_range = u0_range
        self.u1_range = u1_range

    def make_requests(self, rng):
        arrays = super().make_requests(rng)
        n = len(arrays["alpha"])
        pixel = arrays["pixel_id"]
        if self.u0_range is not None:
            target = _uniform_u32(rng, n, *self.u0_range)
            arrays["sample_index"] = sample_indices_for(u0=target, pixel_id=pixel)
        elif self.u1_range is not None:
            target = _uniform_u32(rng, n, *self.u1_range)
            arrays["sample_index"] = sample_indices_for(pixel_id=pixel, u1=target)
        return arrays



class CorpusSequence(RequestSequence):
    """Directed: every request of the corner corpus (sequences/corner_corpus.json) at this
    level (corpus_requests)."""

    def make_requests(self, rng):
        arrays = corpus_requests(self.level)
        self.count = len(arrays["alpha"])
        return arrays


def corpus_requests(level_u_given: bool | PortLevel,
                    entries: dict[str, list[dict]] | None = None) -> dict[str, np.ndarray]:
    """The corpus as request arrays. For the GGX core (u given): its own entries, and the top
    entries' (u0, u1) from the model's scrambled Sobol. For the top: its own entries, and each
    GGX entry twice, at pixel 0 with the sample index that gives its u0 and the one that gives
    its u1 (one index cannot give both), with its alpha and view."""
    u_given = level_u_given.u_given if isinstance(level_u_given, PortLevel) else level_u_given
    column = _corpus_column
    data = entries if entries is not None else corpus.load()
    ggx, top = data["ggx"], data["top"]

    index = column(top, "sample_index", _U32)
    pixel = column(top, "pixel_id", _U32)
    if u_given:
        top_u0, top_u1 = model.scrambled_sobol(index, pixel)
        return {"u0": np.concatenate([column(ggx, "u0_u32", _U32), top_u0.astype(_U32)]),
                "u1": np.concatenate([column(ggx, "u1_u32", _U32), top_u1.astype(_U32)]),
                "alpha": np.concatenate([column(ggx, "alpha_q31", np.int64),
                                         column(top, "alpha_q31", np.int64)]),
                "wi": np.concatenate([column(ggx, "wi_q31", np.int64),
                                      column(top, "wi_q31", np.int64)])}
    pixel_zero = np.zeros(len(ggx), dtype=_U32)
    by_u0 = sample_indices_for(u0=column(ggx, "u0_u32", _U32), pixel_id=pixel_zero)
    by_u1 = sample_indices_for(pixel_id=pixel_zero, u1=column(ggx, "u1_u32", _U32))
    alpha = column(ggx, "alpha_q31", np.int64)
    wi = column(ggx, "wi_q31", np.int64)
    return {"sample_index": np.concatenate([index, by_u0, by_u1]),
            "pixel_id": np.concatenate([pixel, pixel_zero, pixel_zero]),
            "alpha": np.concatenate([column(top, "alpha_q31", np.int64), alpha, alpha]),
            "wi": np.concatenate([column(top, "wi_q31", np.int64), wi, wi])}

def _corpus_column(rows: list[dict], name: str, dtype) -> np.ndarray:
    values = np.array([r[name] for r in rows], dtype=dtype)
    return values.reshape(-1, 3) if name == "wi_q31" else values.reshape(-1)


def _uniform_u32(rng, n, low: float, high: float) -> np.ndarray:
    return rng.integers(int(low * 2**32), max(int(high * 2**32), int(low * 2**32) + 1), n,
                        dtype=np.uint64)
