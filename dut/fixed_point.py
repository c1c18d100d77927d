"""The DUT's number formats and the conversions every layer uses.

``_q31`` is signed Q1.31 (int / 2^31; 1.0 saturates to 0x7FFFFFFF), ``_u32`` unsigned Q0.32
(int / 2^32, in [0, 1)). Directions are given by their polar angle theta from +z and azimuth phi.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

Q31_ONE = (1 << 31) - 1  # 1.0 saturated to the largest Q1.31 value
U32_MAX = (1 << 32) - 1


def q31(x: npt.ArrayLike) -> np.ndarray:
    """Float to Q1.31 with rounding and saturation at +-(1 - 2^-31)."""
    return np.clip(np.rint(np.asarray(x, dtype=np.float64) * 2.0**31), -Q31_ONE, Q31_ONE).astype(
        np.int64
    )


def from_q31(x: npt.ArrayLike) -> np.ndarray:
    """Signed Q1.31 integers to float64."""
    return np.asarray(x, dtype=np.float64) / 2.0**31


def from_u32(x: npt.ArrayLike) -> np.ndarray:
    """Unsigned Q0.32 integers to float64 in [0, 1)."""
    return np.asarray(x, dtype=np.float64) / 2.0**32


def direction(theta: npt.ArrayLike, phi: npt.ArrayLike = 0.0,
              length: npt.ArrayLike = 1.0) -> np.ndarray:
    """Float64 vectors (..., 3) of the given length at polar angle theta and azimuth phi
    (radians, broadcast against each other)."""
    polar, azimuth, size = np.broadcast_arrays(np.asarray(theta, dtype=np.float64),
                                               np.asarray(phi, dtype=np.float64),
                                               np.asarray(length, dtype=np.float64))
    sin_polar = np.sin(polar)
    unit = np.stack([sin_polar * np.cos(azimuth), sin_polar * np.sin(azimuth), np.cos(polar)],
                    axis=-1)
    vectors: np.ndarray[Any, Any] = size[..., None] * unit
    return vectors


def view_q31(theta_degrees: npt.ArrayLike, phi_degrees: npt.ArrayLike = 0.0) -> np.ndarray:
    """Unit view vectors in Q1.31 at a polar angle and azimuth in degrees."""
    return q31(direction(np.radians(theta_degrees), np.radians(phi_degrees)))
