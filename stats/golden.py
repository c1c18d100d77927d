"""Float64 references for GGX microfacet sampling (isotropic alpha), vectorised over samples.

Inputs are floats: u0, u1 in [0, 1) of shape (N,), alpha scalar or (N,), view vectors wi (N, 3)
of unit length. Directions come back as (N, 3) float64 unit vectors. These are the references
the fixed-point DUT is measured against (ALGORITHMS.md sections 3 and 4).
"""

from __future__ import annotations

import numpy as np


def _normalize(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _column(x, n: int) -> np.ndarray:
    return np.broadcast_to(np.asarray(x, dtype=np.float64), (n,))


def _stretch(v: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    return np.stack([alpha * v[:, 0], alpha * v[:, 1], v[:, 2]], axis=-1)


def ggx_d(m, alpha) -> np.ndarray:
    """GGX normal distribution D(m) = 1 / (pi a^2 (m_x^2/a^2 + m_y^2/a^2 + m_z^2)^2)."""
    m = np.asarray(m, dtype=np.float64)
    a2 = _column(alpha, len(m)) ** 2
    t = (m[:, 0] ** 2 + m[:, 1] ** 2) / a2 + m[:, 2] ** 2
    return np.where(m[:, 2] > 0, 1.0 / (np.pi * a2 * t * t), 0.0)


def smith_lambda(w, alpha) -> np.ndarray:
    """Smith Lambda(w) = (-1 + sqrt(1 + a^2 (w_x^2 + w_y^2) / w_z^2)) / 2."""
    w = np.asarray(w, dtype=np.float64)
    a2 = _column(alpha, len(w)) ** 2
    return 0.5 * (-1.0 + np.sqrt(1.0 + a2 * (w[:, 0] ** 2 + w[:, 1] ** 2) / w[:, 2] ** 2))


def vndf_pdf(m, alpha, wi) -> np.ndarray:
    """Density of visible normals D_wi(m) = G1(wi) max(0, wi.m) D(m) / wi_z, in the stable form
    2 max(0, wi.m) D(m) / (wi_z + |(a wi_x, a wi_y, wi_z)|), finite at wi_z = 0."""
    m = np.asarray(m, dtype=np.float64)
    wi = np.asarray(wi, dtype=np.float64)
    alpha = _column(alpha, len(m))
    cos_wi_m = np.maximum(0.0, np.sum(wi * m, axis=-1))
    denominator = wi[:, 2] + np.linalg.norm(_stretch(wi, alpha), axis=-1)
    return 2.0 * cos_wi_m * ggx_d(m, alpha) / denominator


def vndf_caps(u0, u1, alpha, wi) -> np.ndarray:
    """Visible normals by spherical caps (Dupuy & Benyoub, HPG 2023, CGF 42(8)).

    u0 drives the azimuth, u1 the cap height: z = (1 - u1)(1 + ws_z) - ws_z.
    """
    wi = np.asarray(wi, dtype=np.float64)
    n = len(wi)
    alpha = _column(alpha, n)
    ws = _normalize(_stretch(wi, alpha))
    phi = 2.0 * np.pi * np.asarray(u0, dtype=np.float64)
    z = (1.0 - np.asarray(u1, dtype=np.float64)) * (1.0 + ws[:, 2]) - ws[:, 2]
    s = np.sqrt(np.clip(1.0 - z * z, 0.0, 1.0))
    h = np.stack([s * np.cos(phi), s * np.sin(phi), z], axis=-1) + ws
    return _normalize(_stretch(h, alpha))


def vndf_heitz(u0, u1, alpha, wi) -> np.ndarray:
    """Visible normals by Heitz 2018 (JCGT 7(4)): disk sample warped onto the stretched
    hemisphere. Heitz's U1 (radius) is u0 here and U2 (angle) is u1."""
    wi = np.asarray(wi, dtype=np.float64)
    n = len(wi)
    alpha = _column(alpha, n)
    vh = _normalize(_stretch(wi, alpha))
    len_sq = vh[:, 0] ** 2 + vh[:, 1] ** 2
    # Frame around vh; at normal incidence the tangent is arbitrary and (1, 0, 0) is used.
    safe = np.sqrt(np.where(len_sq > 0, len_sq, 1.0))
    t1 = np.where(
        (len_sq > 0)[:, None],
        np.stack([-vh[:, 1] / safe, vh[:, 0] / safe, np.zeros(n)], axis=-1),
        np.array([1.0, 0.0, 0.0]),
    )
    t2 = np.cross(vh, t1)
    r = np.sqrt(np.asarray(u0, dtype=np.float64))
    phi = 2.0 * np.pi * np.asarray(u1, dtype=np.float64)
    p1 = r * np.cos(phi)
    p2 = r * np.sin(phi)
    blend = 0.5 * (1.0 + vh[:, 2])
    p2 = (1.0 - blend) * np.sqrt(1.0 - p1 * p1) + blend * p2
    up = np.sqrt(np.maximum(0.0, 1.0 - p1 * p1 - p2 * p2))
    nh = p1[:, None] * t1 + p2[:, None] * t2 + up[:, None] * vh
    return _normalize(np.stack([alpha * nh[:, 0], alpha * nh[:, 1], np.maximum(0.0, nh[:, 2])], -1))


def ndf_walter(u0, u1, alpha) -> np.ndarray:
    """NDF sampling (Walter et al. 2007): tan^2 theta = a^2 u1 / (1 - u1), phi = 2 pi u0.
    Density ndf_pdf(m) = D(m) cos theta_m."""
    u1 = np.asarray(u1, dtype=np.float64)
    alpha = _column(alpha, len(u1))
    tan_sq = alpha**2 * u1 / (1.0 - u1)
    cos_theta = 1.0 / np.sqrt(1.0 + tan_sq)
    sin_theta = np.sqrt(np.maximum(0.0, 1.0 - cos_theta**2))
    phi = 2.0 * np.pi * np.asarray(u0, dtype=np.float64)
    return np.stack([sin_theta * np.cos(phi), sin_theta * np.sin(phi), cos_theta], axis=-1)


def ndf_pdf(m, alpha) -> np.ndarray:
    """Density of ndf_walter: D(m) cos theta_m."""
    m = np.asarray(m, dtype=np.float64)
    return ggx_d(m, alpha) * np.maximum(0.0, m[:, 2])


def _bounded_k(alpha, wi) -> np.ndarray:
    a = np.clip(alpha, 0.0, 1.0)
    s = 1.0 + np.hypot(wi[:, 0], wi[:, 1])
    k = (1.0 - a * a) * s * s / (s * s + a * a * wi[:, 2] ** 2)
    return np.where(wi[:, 2] > 0, k, 1.0)


def vndf_bounded(u0, u1, alpha, wi) -> np.ndarray:
    """Bounded VNDF sampling (Eto & Tokuyoshi, SIGGRAPH Asia 2023): the caps method with z in
    (-k ws_z, 1], dropping only half-vectors whose reflection would go below the horizon."""
    wi = np.asarray(wi, dtype=np.float64)
    n = len(wi)
    alpha = _column(alpha, n)
    ws = _normalize(_stretch(wi, alpha))
    lower = _bounded_k(alpha, wi) * ws[:, 2]
    phi = 2.0 * np.pi * np.asarray(u0, dtype=np.float64)
    z = (1.0 - np.asarray(u1, dtype=np.float64)) * (1.0 + lower) - lower
    s = np.sqrt(np.clip(1.0 - z * z, 0.0, 1.0))
    h = np.stack([s * np.cos(phi), s * np.sin(phi), z], axis=-1) + ws
    return _normalize(_stretch(h, alpha))


def vndf_bounded_pdf(m, alpha, wi) -> np.ndarray:
    """Density of vndf_bounded: 2 (wi.m) D(m) / (k wi_z + |(a wi_x, a wi_y, wi_z)|) where m
    comes from the truncated cap, 0 elsewhere. In the stretched frame m maps to n, and the cap
    point behind it is c = 2 (n.ws) n - ws; the truncated cap keeps c_z >= -k ws_z."""
    m = np.asarray(m, dtype=np.float64)
    wi = np.asarray(wi, dtype=np.float64)
    alpha = _column(alpha, len(m))
    k = _bounded_k(alpha, wi)
    stretched = _stretch(wi, alpha)
    ws = _normalize(stretched)
    n = _normalize(np.stack([m[:, 0] / alpha, m[:, 1] / alpha, m[:, 2]], axis=-1))
    cos_n_ws = np.sum(n * ws, axis=-1)
    cap_z = 2.0 * cos_n_ws * n[:, 2] - ws[:, 2]
    inside = (cos_n_ws > 0) & (cap_z >= -k * ws[:, 2])
    cos_wi_m = np.maximum(0.0, np.sum(wi * m, axis=-1))
    denominator = k * wi[:, 2] + np.linalg.norm(stretched, axis=-1)
    return np.where(inside, 2.0 * cos_wi_m * ggx_d(m, alpha) / denominator, 0.0)


def angle_between(a, b) -> np.ndarray:
    """Angle in radians between direction arrays (N, 3), accurate for tiny angles."""
    a = _normalize(np.asarray(a, dtype=np.float64))
    b = _normalize(np.asarray(b, dtype=np.float64))
    return 2.0 * np.arctan2(np.linalg.norm(a - b, axis=-1), np.linalg.norm(a + b, axis=-1))
