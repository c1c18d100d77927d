"""Random and corner stimulus for the sampler's blocks, as numpy arrays.

Every generator takes a numpy Generator, so a run's seed reproduces it exactly. Corner values
come first in each array (so a short run still hits them), random values follow.
"""

from __future__ import annotations

import numpy as np

from sampler_uvm.dut.fixed_point import Q31_ONE, U32_MAX, q31
from sampler_uvm.dut.ports import PortLevel

# u in Q0.32 at the places the fixed-point mapping can break: both ends, the signed-read
# boundary 0.5 (the paper's u > 0.51 failure), and the ends of the sin/cos table's bins.
U_CORNERS = np.array(
    [0, 1, 2, (1 << 31) - 2, (1 << 31) - 1, 1 << 31, (1 << 31) + 1,
     int(0.51 * 2**32), int(0.52 * 2**32), U32_MAX - 1, U32_MAX, 1 << 30, 3 << 30],
    dtype=np.uint64,
)
ALPHA_CORNERS = np.array([1, 2, 1 << 10, int(1e-4 * 2**31), int(0.01 * 2**31), 1 << 30,
                          int(0.99 * 2**31), Q31_ONE], dtype=np.int64)
# (alpha, wi) pairs at the input's extremes and the error predicates' exact edges: view
# components at -2^31 and 2^31 - 1, |wi| exactly 0.5 (valid) and one LSB below (error), alpha 1
# whose stretched view rounds to zero (0.375 LSB: error) beside alpha 1 at exactly half an LSB
# (rounds up: valid) and alpha 2, alpha 0, -1 and -2^31, and views exactly along -z (valid; no
# float64 reference, see stats/accuracy.py)
_MIN, _HALF = -(1 << 31), 1 << 30
BOUNDARY_PAIRS = [
    (_HALF, [_MIN, 0, 0]), (_HALF, [0, _MIN, 0]), (_HALF, [0, 0, _MIN]),
    (_HALF, [Q31_ONE, Q31_ONE, Q31_ONE]), (_HALF, [_MIN, _MIN, _MIN]),
    (Q31_ONE, [_MIN, Q31_ONE, _MIN]),
    (Q31_ONE, [0, 0, _MIN]), (1, [_MIN, _MIN, 0]),
    (_HALF, [0, 0, _HALF]), (_HALF, [0, 0, _HALF - 1]), (_HALF, [0, _HALF, 0]),
    (1, [3 << 28, 3 << 28, 0]), (2, [_HALF, 0, 0]), (1, [0, _HALF, 0]), (2, [0, _HALF, 0]),
    (0, [0, 0, Q31_ONE]), (1, [0, 0, Q31_ONE]), (-1, [0, 0, Q31_ONE]), (_MIN, [0, 0, Q31_ONE]),
    (Q31_ONE, [0, 0, Q31_ONE]),
]
BOUNDARY_FIRST = 16  # after the corner values and the first invalid requests
# (u0, u1) at alpha 0.1 and the view 15 deg from the normal at the stability maps' azimuth, where
# the paper configuration's m falls behind the view's terminator (wi . m -0.102, -0.048, -0.0013:
# h = c + ws cancels as u1 -> 1), found by stats/support.py's cell at 10^7: the visible guard's
# cases (ggx_vndf.v)
BEHIND_VIEW_ALPHA = 214748365
BEHIND_VIEW_WI = [481345291, 277904834, 2074309917]
BEHIND_VIEW_U = [(2502172615, 4294944018), (2527495243, 4294923561), (2478170305, 4294764237)]
BEHIND_VIEW_FIRST = BOUNDARY_FIRST + len(BOUNDARY_PAIRS)


def random_u32(rng: np.random.Generator, n: int) -> np.ndarray:
    return rng.integers(0, 1 << 32, n, dtype=np.uint64)


def with_corners(corners: np.ndarray, random: np.ndarray) -> np.ndarray:
    return np.concatenate([corners, random])[: max(len(random), len(corners))]


def random_alpha_q31(rng: np.random.Generator, n: int) -> np.ndarray:
    """Roughness log-uniform over [1e-4, 1), Q1.31."""
    return np.maximum(q31(np.exp(rng.uniform(np.log(1e-4), 0.0, n))), 1)


def view_vectors(rng: np.random.Generator, n: int) -> np.ndarray:
    """Unit view vectors, Q1.31 (N, 3): polar angle uniform in cos over the upper hemisphere,
    with the special directions first (normal, grazing, below the horizon)."""
    cos_theta = rng.uniform(0.0, 1.0, n)
    phi = rng.uniform(0.0, 2.0 * np.pi, n)
    sin_theta = np.sqrt(1.0 - cos_theta**2)
    wi = np.stack([sin_theta * np.cos(phi), sin_theta * np.sin(phi), cos_theta], axis=-1)
    special = np.array(
        [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.6, 0.0, -0.8],
         [np.sin(np.radians(89.9)), 0.0, np.cos(np.radians(89.9))],
         [0.0, np.sin(np.radians(45.0)), np.cos(np.radians(45.0))]]
    )
    wi[: min(n, len(special))] = special[: min(n, len(special))]
    return q31(wi)


def ggx_requests(rng: np.random.Generator, n: int) -> dict[str, np.ndarray]:
    """axis_ggx_vndf requests: u0, u1 (u32), alpha (Q1.31), wi (Q1.31, N x 3), some invalid."""
    u0 = with_corners(U_CORNERS, random_u32(rng, n))
    u1 = with_corners(np.roll(U_CORNERS, 3), random_u32(rng, n))
    alpha = with_corners(ALPHA_CORNERS, random_alpha_q31(rng, n))
    wi = view_vectors(rng, n)
    _add_invalid(rng, alpha, wi)
    _add_boundaries(alpha, wi)
    for row, (u0_behind, u1_behind) in zip(range(BEHIND_VIEW_FIRST, n), BEHIND_VIEW_U,
                                           strict=False):
        u0[row], u1[row] = u0_behind, u1_behind
        alpha[row], wi[row] = BEHIND_VIEW_ALPHA, BEHIND_VIEW_WI
    return {"u0": u0, "u1": u1, "alpha": alpha, "wi": wi}


def sampler_requests(rng: np.random.Generator, n: int) -> dict[str, np.ndarray]:
    """axis_vndf_sampler requests: sample_index, pixel_id (u32), alpha, wi, some invalid."""
    sample_index = with_corners(np.array([0, 1, 2, 3, U32_MAX], dtype=np.uint64),
                                random_u32(rng, n))
    pixel_id = with_corners(np.array([0, 0, 1, U32_MAX, 7], dtype=np.uint64), random_u32(rng, n))
    alpha = with_corners(ALPHA_CORNERS, random_alpha_q31(rng, n))
    wi = view_vectors(rng, n)
    _add_invalid(rng, alpha, wi)
    _add_boundaries(alpha, wi)
    return {"sample_index": sample_index, "pixel_id": pixel_id, "alpha": alpha, "wi": wi}


def _add_boundaries(alpha: np.ndarray, wi: np.ndarray) -> None:
    """The boundary pairs from BOUNDARY_FIRST on, as far as the arrays reach."""
    rows = range(BOUNDARY_FIRST, min(len(alpha), BOUNDARY_FIRST + len(BOUNDARY_PAIRS)))
    for row, (a, w) in zip(rows, BOUNDARY_PAIRS, strict=False):
        alpha[row] = a
        wi[row] = w


def _add_invalid(rng: np.random.Generator, alpha: np.ndarray, wi: np.ndarray) -> None:
    """Turn about 2% of the requests (at least the first few after the corners) into error
    cases: alpha <= 0, a zero view vector, a view vector of length 0.3, and lengths either
    side of the 0.5 limit."""
    n = len(alpha)
    picks = np.unique(np.concatenate([np.arange(8, min(n, 16)),
                                      rng.choice(n, size=n // 50, replace=False)]))
    picks = picks[picks < n]
    kinds = np.arange(len(picks)) % 6
    alpha[picks[kinds == 0]] = 0
    alpha[picks[kinds == 1]] = -(1 << 30)
    wi[picks[kinds == 2]] = 0
    wi[picks[kinds == 3]] = q31([0.0, 0.3, 0.0])
    wi[picks[kinds == 4]] = q31([0.0, 0.0, 0.5 - 2**-20])
    wi[picks[kinds == 5]] = q31([0.0, 0.5 + 2**-20, 0.0])


def random_requests(level: PortLevel, rng: np.random.Generator, n: int) -> dict[str, np.ndarray]:
    """Random requests of a port level: u0, u1 where the level takes them, else the indices."""
    return (ggx_requests if level.u_given else sampler_requests)(rng, n)
