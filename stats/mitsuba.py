"""Mitsuba 3 as a software peer: its GGX visible-normal mapping in float64, and its own sampler
(the `mitsuba` wheel, extra "software") vectorised where its LLVM back end runs.

vndf_mitsuba3 is MicrofacetDistribution::sample with sample_visible (isotropic GGX; Mitsuba
3.9's render/microfacet.h): the view stretched, the slopes of the alpha = 1 case drawn through
the concentric disk (sample_visible_11), rotated and unstretched. That maps (u0, u1) to other
half-vectors than the caps or Heitz 2018 do, so Mitsuba's float32 samples are judged against
this float64 mapping of the same u, and its claimed density against the VNDF.

The vectorised variant (llvm_ad_rgb) needs libLLVM 19 or newer; Dr.Jit is pointed at it through
DRJIT_LIBLLVM_PATH (Debian: apt-get install libllvm19). This machine's libLLVM 15 stops in code
generation ("Cannot select fmaximum") and 14 is too old, so without 19 only scalar_rgb runs, one
Python call per sample.
"""

from __future__ import annotations

import glob
import os
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

# Dr.Jit's Epsilon<float> (2^-24): Frame3f::sincos_phi takes azimuth (1, 0) when the stretched
# view's sin^2 theta is within 4 of it
_SINCOS_PHI_EPSILON = 4.0 * 2.0**-24
LLVM_VARIANT = "llvm_ad_rgb"
SCALAR_VARIANT = "scalar_rgb"
LIBLLVM_PATTERNS = ("/usr/lib/x86_64-linux-gnu/libLLVM.so.19*", "/usr/lib/llvm-19/lib/libLLVM*.so*",
                    "/usr/lib64/libLLVM.so.19*")
INSTALL_HINT = "apt-get install libllvm19 (or set DRJIT_LIBLLVM_PATH to a libLLVM 19)"


def vndf_mitsuba3(u0, u1, alpha, wi) -> np.ndarray:
    """Mitsuba 3's GGX visible normals in float64 (float inputs as in stats/golden.py)."""
    wi = np.asarray(wi, dtype=np.float64)
    n = len(wi)
    alpha = np.broadcast_to(np.asarray(alpha, dtype=np.float64), (n,))
    stretched = np.stack([alpha * wi[:, 0], alpha * wi[:, 1], wi[:, 2]], axis=-1)
    wp = stretched / np.linalg.norm(stretched, axis=-1, keepdims=True)
    sin_theta_sq = wp[:, 0] ** 2 + wp[:, 1] ** 2
    degenerate = np.abs(sin_theta_sq) <= _SINCOS_PHI_EPSILON
    inverse_sin = 1.0 / np.sqrt(np.where(degenerate, 1.0, sin_theta_sq))
    cos_phi = np.where(degenerate, 1.0, np.clip(wp[:, 0] * inverse_sin, -1.0, 1.0))
    sin_phi = np.where(degenerate, 0.0, np.clip(wp[:, 1] * inverse_sin, -1.0, 1.0))
    cos_theta = wp[:, 2]
    # sample_visible_11: the concentric disk (warp::square_to_uniform_disk_concentric)
    x = 2.0 * np.asarray(u0, dtype=np.float64) - 1.0
    y = 2.0 * np.asarray(u1, dtype=np.float64) - 1.0
    quadrant_1_or_3 = np.abs(x) < np.abs(y)
    r = np.where(quadrant_1_or_3, y, x)
    rp = np.where(quadrant_1_or_3, x, y)
    centre = (x == 0.0) & (y == 0.0)
    phi = 0.25 * np.pi * rp / np.where(centre, 1.0, r)
    phi = np.where(quadrant_1_or_3, 0.5 * np.pi - phi, phi)
    phi = np.where(centre, 0.0, phi)
    p_x, p_y = r * np.cos(phi), r * np.sin(phi)
    # choose a projection direction and re-scale (dr::lerp(a, b, t) = a (1 - t) + b t)
    blend = 0.5 * (1.0 + cos_theta)
    p_y = (1.0 - blend) * np.sqrt(np.maximum(0.0, 1.0 - p_x**2)) + blend * p_y
    p_z = np.sqrt(np.maximum(0.0, 1.0 - p_x**2 - p_y**2))
    sin_theta = np.sqrt(np.maximum(0.0, 1.0 - cos_theta**2))
    norm = 1.0 / (sin_theta * p_y + cos_theta * p_z)
    slope_x = (cos_theta * p_y - sin_theta * p_z) * norm
    slope_y = p_x * norm
    # rotate and unstretch, then the normal of the slope
    rotated_x = (cos_phi * slope_x - sin_phi * slope_y) * alpha
    rotated_y = (sin_phi * slope_x + cos_phi * slope_y) * alpha
    m = np.stack([-rotated_x, -rotated_y, np.ones(n)], axis=-1)
    return m / np.linalg.norm(m, axis=-1, keepdims=True)


def libllvm() -> str | None:
    """The libLLVM Dr.Jit's LLVM back end can use: DRJIT_LIBLLVM_PATH if set, else a libLLVM 19
    where Debian and Fedora install it; None if there is none."""
    if os.environ.get("DRJIT_LIBLLVM_PATH"):
        return os.environ["DRJIT_LIBLLVM_PATH"]
    found = sorted(path for pattern in LIBLLVM_PATTERNS for path in glob.glob(pattern))
    return found[0] if found else None


@dataclass(frozen=True)
class MitsubaSampler:
    """Mitsuba's sampler on one set of requests: prepare() holds them as the variant's arrays
    (as a renderer holds its own), run() samples them (timed), result(run()) gives (m, pdf) as
    float64 numpy."""

    variant: str
    prepare: Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray], Callable[[], object]]
    result: Callable[[object], tuple[np.ndarray, np.ndarray]]


def sampler() -> tuple[MitsubaSampler | None, str]:
    """The fastest Mitsuba variant that runs here, or (None, why none does)."""
    library = libllvm()
    if library and not os.environ.get("DRJIT_LIBLLVM_PATH"):
        os.environ["DRJIT_LIBLLVM_PATH"] = library  # read when Dr.Jit's LLVM back end starts
    try:
        import mitsuba as mi  # noqa: PLC0415  (optional: the "software" extra)
    except ImportError:
        return None, "not installed (pip install '.[software]')"
    if library:
        try:
            mi.set_variant(LLVM_VARIANT)
            return _vectorised(mi), LLVM_VARIANT
        except (ImportError, RuntimeError, AttributeError) as failure:
            reason = f"{LLVM_VARIANT} with {library} failed ({failure})"
    else:
        reason = f"no libLLVM 19 for {LLVM_VARIANT} ({INSTALL_HINT})"
    mi.set_variant(SCALAR_VARIANT)
    return _scalar(mi), f"{SCALAR_VARIANT}; {reason}"


def _vectorised(mi) -> MitsubaSampler:
    import drjit as dr  # noqa: PLC0415  (comes with mitsuba)

    def prepare(u0, u1, alpha, wi):
        alpha_f = mi.Float(np.asarray(alpha, dtype=np.float32))
        wi_f = mi.Vector3f(*(mi.Float(np.ascontiguousarray(wi[:, k], dtype=np.float32))
                             for k in range(3)))
        u = mi.Point2f(mi.Float(np.asarray(u0, dtype=np.float32)),
                       mi.Float(np.asarray(u1, dtype=np.float32)))
        dr.eval(alpha_f, wi_f, u)

        def run():
            distribution = mi.MicrofacetDistribution(mi.MicrofacetType.GGX, alpha_f, True)
            m, pdf = distribution.sample(wi_f, u)
            dr.eval(m, pdf)
            dr.sync_thread()
            return m, pdf
        return run

    def result(sampled) -> tuple[np.ndarray, np.ndarray]:
        m, pdf = sampled
        return (np.stack([np.array(m.x), np.array(m.y), np.array(m.z)], axis=-1).astype(
            np.float64), np.array(pdf).astype(np.float64))

    return MitsubaSampler(LLVM_VARIANT, prepare, result)


def _scalar(mi) -> MitsubaSampler:
    def prepare(u0, u1, alpha, wi):
        def run():
            m = np.empty((len(u0), 3))
            pdf = np.empty(len(u0))
            for i in range(len(u0)):  # scalar_rgb: one call per sample (see the docstring)
                distribution = mi.MicrofacetDistribution(mi.MicrofacetType.GGX,
                                                         float(alpha[i]), True)
                normal, density = distribution.sample(mi.Vector3f(*wi[i]),
                                                      mi.Point2f(float(u0[i]), float(u1[i])))
                m[i] = [normal[0], normal[1], normal[2]]
                pdf[i] = density
            return m, pdf
        return run

    def result(sampled) -> tuple[np.ndarray, np.ndarray]:
        m, pdf = sampled
        return m, pdf

    return MitsubaSampler(SCALAR_VARIANT, prepare, result)
