"""GGX microfacet sampling methods behind one interface, for comparing where each fails.

A Method maps float64 arrays (u0 (N,), u1 (N,), alpha (N,), wi (N, 3)) to (m (N, 3), pdf (N,)):
the microfacet normal and the density the method claims for it, per solid angle of m. The
mappings (ALGORITHMS.md section 3):

- walter2007: NDF sampling (Walter et al., EGSR 2007), density D(m) cos theta_m;
- heitz2018: VNDF by a warped disk (Heitz, JCGT 7(4), 2018);
- dupuy_benyoub2023: VNDF by spherical caps (Dupuy & Benyoub, HPG 2023), the RTL's method;
- eto_tokuyoshi2023: bounded VNDF (Eto & Tokuyoshi, SIGGRAPH Asia 2023).

Each comes compiled in float32 and float64 (stats/vndf_methods.cpp, g++ on first use: float32 is
real float32 arithmetic) and as the numpy float64 golden (stats/golden.py); the RTL's bit-exact
model is the caps mapping in Q1.31 at a SamplerConfig. reference_sample evaluates a mapping at
50 significant digits with mpmath, the yardstick every method's angle error is measured by.

    methods = all_methods()            # name -> Method
    m, pdf = methods["heitz2018_f32"].sample(u0, u1, alpha, wi)
"""

from __future__ import annotations

import ctypes
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import mpmath
import numpy as np

from sampler_uvm.dut import fixed_point, model
from sampler_uvm.flow import compiled_model, toolchain
from sampler_uvm.stats import golden

KERNELS = Path(__file__).with_name("vndf_methods.cpp")
REFERENCE_DIGITS = 50

Sampler = Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
                   tuple[np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class Method:
    name: str
    mapping: str  # the (u0, u1) -> m map it computes: a key of REFERENCE_PDFS
    arithmetic: str  # "float32", "float64", or the fixed-point configuration's name
    sample: Sampler
    claims_pdf: bool = True  # False: its pdf is NaN (the hardware returns directions only)


# each mapping's density, in float64: what a claimed pdf is compared with
REFERENCE_PDFS: dict[str, Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]] = {
    "walter2007": lambda m, alpha, wi: golden.ndf_pdf(m, alpha),
    "heitz2018": golden.vndf_pdf,
    "dupuy_benyoub2023": golden.vndf_pdf,
    "eto_tokuyoshi2023": golden.vndf_bounded_pdf,
}

GOLDEN_SAMPLERS: dict[str, Callable[..., np.ndarray]] = {
    "walter2007": lambda u0, u1, alpha, wi: golden.ndf_walter(u0, u1, alpha),
    "heitz2018": golden.vndf_heitz,
    "dupuy_benyoub2023": golden.vndf_caps,
    "eto_tokuyoshi2023": golden.vndf_bounded,
}


def _inputs(u0, u1, alpha, wi) -> tuple[np.ndarray, ...]:
    u0 = np.ascontiguousarray(u0, dtype=np.float64)
    u1 = np.ascontiguousarray(u1, dtype=np.float64)
    alpha = np.ascontiguousarray(np.broadcast_to(np.asarray(alpha, dtype=np.float64), u0.shape))
    wi = np.ascontiguousarray(wi, dtype=np.float64).reshape(-1, 3)
    if not len(u0) == len(u1) == len(alpha) == len(wi):
        raise ValueError(f"inputs of different lengths: u0 {len(u0)}, u1 {len(u1)}, alpha "
                         f"{len(alpha)}, wi {len(wi)}")
    return u0, u1, alpha, wi


@cache
def _kernels() -> ctypes.CDLL:
    library = toolchain.compiled_library(KERNELS, Path("build") / "kernels")
    library.vndf_method_name.restype = ctypes.c_char_p
    library.vndf_method_name.argtypes = [ctypes.c_int]
    library.vndf_sample.restype = ctypes.c_int
    library.vndf_sample.argtypes = [ctypes.c_int, ctypes.c_int, ctypes.c_uint64,
                                    *[ctypes.c_void_p] * 6]
    return library


def compiled_mappings() -> list[str]:
    """The mappings of vndf_methods.cpp, in its order (the index each is called by)."""
    library = _kernels()
    return [library.vndf_method_name(k).decode() for k in range(library.vndf_method_count())]


def _compiled(index: int, single: bool) -> Sampler:
    def sample(u0, u1, alpha, wi):
        u0, u1, alpha, wi = _inputs(u0, u1, alpha, wi)
        m = np.empty_like(wi)
        pdf = np.empty_like(u0)
        status = _kernels().vndf_sample(index, int(single), len(u0), u0.ctypes.data,
                                        u1.ctypes.data, alpha.ctypes.data, wi.ctypes.data,
                                        m.ctypes.data, pdf.ctypes.data)
        if status:
            raise RuntimeError(f"vndf_sample: no method {index} in {KERNELS.name}")
        return m, pdf
    return sample


def _golden(mapping: str) -> Sampler:
    def sample(u0, u1, alpha, wi):
        u0, u1, alpha, wi = _inputs(u0, u1, alpha, wi)
        with np.errstate(all="ignore"):  # where the method fails is what is being measured
            m = GOLDEN_SAMPLERS[mapping](u0, u1, alpha, wi)
            return m, REFERENCE_PDFS[mapping](m, alpha, wi)
    return sample


def rtl_inputs(u0, u1, alpha, wi) -> tuple[np.ndarray, ...]:
    """The request the RTL receives for float inputs: u truncated to Q0.32 (the top of [0, 1)
    held by 1 - 2^-32), alpha and wi rounded to Q1.31 (saturating at 1 - 2^-31)."""
    u_u32 = [np.clip(np.floor(np.asarray(u, dtype=np.float64) * 2.0**32), 0,
                     fixed_point.U32_MAX).astype(np.int64) for u in (u0, u1)]
    return u_u32[0], u_u32[1], fixed_point.q31(alpha), fixed_point.q31(wi)


def _rtl(config: model.SamplerConfig) -> Sampler:
    def sample(u0, u1, alpha, wi):
        u0, u1, alpha, wi = _inputs(u0, u1, alpha, wi)
        m_q31 = compiled_model.ggx_vndf(*rtl_inputs(u0, u1, alpha, wi), config)
        return fixed_point.from_q31(m_q31), np.full(len(u0), np.nan)
    return sample


RTL_CONFIGS = {"paper": model.PAPER_CONFIG, "high_precision": model.HIGH_PRECISION_CONFIG,
               "narrow_widths": model.NARROW_WIDTHS_CONFIG}


def all_methods() -> dict[str, Method]:
    """Every method by name: <mapping>_f32 and _f64 compiled, <mapping>_golden (numpy
    float64), rtl_<configuration> (the bit-exact model, which claims no density: a renderer
    evaluates one at the m it returns)."""
    methods = {}
    for index, mapping in enumerate(compiled_mappings()):
        for single, suffix in ((True, "f32"), (False, "f64")):
            name = f"{mapping}_{suffix}"
            methods[name] = Method(name, mapping, "float32" if single else "float64",
                                   _compiled(index, single))
        methods[f"{mapping}_golden"] = Method(f"{mapping}_golden", mapping, "float64 (numpy)",
                                              _golden(mapping))
    for config_name, config in RTL_CONFIGS.items():
        methods[f"rtl_{config_name}"] = Method(f"rtl_{config_name}", "dupuy_benyoub2023",
                                               f"Q1.31 {config_name}", _rtl(config),
                                               claims_pdf=False)
    return methods


# --- the references at REFERENCE_DIGITS significant digits --------------------------------

def _mp_normalize(v: list) -> list:
    norm = mpmath.sqrt(sum(c * c for c in v))
    return [c / norm for c in v]


def _mp_walter(u0, u1, alpha, wi) -> list:
    tan_sq = alpha * alpha * u1 / (1 - u1)
    cos_theta = 1 / mpmath.sqrt(1 + tan_sq)
    sin_theta = mpmath.sqrt(1 - cos_theta * cos_theta)
    phi = 2 * mpmath.pi * u0
    return [sin_theta * mpmath.cos(phi), sin_theta * mpmath.sin(phi), cos_theta]


def _mp_heitz(u0, u1, alpha, wi) -> list:
    vh = _mp_normalize([alpha * wi[0], alpha * wi[1], wi[2]])
    len_sq = vh[0] ** 2 + vh[1] ** 2
    t1 = ([-vh[1] / mpmath.sqrt(len_sq), vh[0] / mpmath.sqrt(len_sq), mpmath.mpf(0)]
          if len_sq > 0 else [mpmath.mpf(1), mpmath.mpf(0), mpmath.mpf(0)])
    t2 = [vh[1] * t1[2] - vh[2] * t1[1], vh[2] * t1[0] - vh[0] * t1[2],
          vh[0] * t1[1] - vh[1] * t1[0]]
    r = mpmath.sqrt(u0)
    phi = 2 * mpmath.pi * u1
    p1 = r * mpmath.cos(phi)
    blend = (1 + vh[2]) / 2
    p2 = (1 - blend) * mpmath.sqrt(1 - p1 * p1) + blend * r * mpmath.sin(phi)
    up = mpmath.sqrt(max(mpmath.mpf(0), 1 - p1 * p1 - p2 * p2))
    nh = [p1 * t1[k] + p2 * t2[k] + up * vh[k] for k in range(3)]
    return _mp_normalize([alpha * nh[0], alpha * nh[1], max(mpmath.mpf(0), nh[2])])


def _mp_caps(u0, u1, alpha, wi, lower_scale=1) -> list:
    ws = _mp_normalize([alpha * wi[0], alpha * wi[1], wi[2]])
    lower = lower_scale * ws[2]
    phi = 2 * mpmath.pi * u0
    z = (1 - u1) * (1 + lower) - lower
    s = mpmath.sqrt(min(mpmath.mpf(1), max(mpmath.mpf(0), 1 - z * z)))
    h = [s * mpmath.cos(phi) + ws[0], s * mpmath.sin(phi) + ws[1], z + ws[2]]
    return _mp_normalize([alpha * h[0], alpha * h[1], h[2]])


def _mp_bounded(u0, u1, alpha, wi) -> list:
    lower_scale = mpmath.mpf(1)
    if wi[2] > 0:
        a = min(mpmath.mpf(1), max(mpmath.mpf(0), alpha))
        s = 1 + mpmath.sqrt(wi[0] ** 2 + wi[1] ** 2)
        lower_scale = (1 - a * a) * s * s / (s * s + a * a * wi[2] ** 2)
    return _mp_caps(u0, u1, alpha, wi, lower_scale)


_MP_MAPPINGS = {"walter2007": _mp_walter, "heitz2018": _mp_heitz,
                "dupuy_benyoub2023": _mp_caps, "eto_tokuyoshi2023": _mp_bounded}


def reference_sample(mapping: str, u0, u1, alpha, wi) -> np.ndarray:
    """The mapping at REFERENCE_DIGITS significant digits (mpmath) from the exact float64
    inputs, rounded to float64 at the end; NaN where it has no answer (a zero-length vector to
    normalise, u1 = 1 in walter2007). One point at a time: mpmath does not vectorise, so this is
    for sampled points (thousands), not whole grids."""
    u0, u1, alpha, wi = _inputs(u0, u1, alpha, wi)
    out = np.full(wi.shape, np.nan)
    function = _MP_MAPPINGS[mapping]
    with mpmath.workdps(REFERENCE_DIGITS):
        for i in range(len(u0)):
            try:
                m = function(mpmath.mpf(u0[i]), mpmath.mpf(u1[i]), mpmath.mpf(alpha[i]),
                             [mpmath.mpf(c) for c in wi[i]])
            except ZeroDivisionError:
                continue
            out[i] = [float(c) for c in m]
    return out


def _mp_ggx_d(m: list, alpha) -> mpmath.mpf:
    if not m[2] > 0:
        return mpmath.mpf(0)
    a2 = alpha * alpha
    t = (m[0] ** 2 + m[1] ** 2) / a2 + m[2] ** 2
    return 1 / (mpmath.pi * a2 * t * t)


def _mp_visible_pdf(m: list, alpha, wi: list, k) -> mpmath.mpf:
    cos_wi_m = max(mpmath.mpf(0), sum(w * c for w, c in zip(wi, m, strict=True)))
    stretched = mpmath.sqrt((alpha * wi[0]) ** 2 + (alpha * wi[1]) ** 2 + wi[2] ** 2)
    return 2 * cos_wi_m * _mp_ggx_d(m, alpha) / (k * wi[2] + stretched)


def _mp_bounded_pdf(m: list, alpha, wi: list) -> mpmath.mpf:
    """As golden.vndf_bounded_pdf: the truncated cap keeps c_z >= -k ws_z, c the cap point
    behind the stretched normal n, c = 2 (n.ws) n - ws."""
    k = mpmath.mpf(1)
    if wi[2] > 0:
        a = min(mpmath.mpf(1), max(mpmath.mpf(0), alpha))
        s = 1 + mpmath.sqrt(wi[0] ** 2 + wi[1] ** 2)
        k = (1 - a * a) * s * s / (s * s + a * a * wi[2] ** 2)
    ws = _mp_normalize([alpha * wi[0], alpha * wi[1], wi[2]])
    n = _mp_normalize([m[0] / alpha, m[1] / alpha, m[2]])
    cos_n_ws = sum(a * b for a, b in zip(n, ws, strict=True))
    if not (cos_n_ws > 0 and 2 * cos_n_ws * n[2] - ws[2] >= -k * ws[2]):
        return mpmath.mpf(0)
    return _mp_visible_pdf(m, alpha, wi, k)


_MP_PDFS = {"walter2007": lambda m, alpha, wi: _mp_ggx_d(m, alpha) * max(mpmath.mpf(0), m[2]),
            "heitz2018": lambda m, alpha, wi: _mp_visible_pdf(m, alpha, wi, 1),
            "dupuy_benyoub2023": lambda m, alpha, wi: _mp_visible_pdf(m, alpha, wi, 1),
            "eto_tokuyoshi2023": _mp_bounded_pdf}


def reference_pdf(mapping: str, m, alpha, wi) -> np.ndarray:
    """The mapping's density at the given half-vectors (normalised first), at
    REFERENCE_DIGITS digits, rounded to float64: what a method's claimed pdf for its own m is
    measured by. NaN where m is not finite or has no length. One point at a time, as
    reference_sample."""
    m = np.asarray(m, dtype=np.float64).reshape(-1, 3)
    _, _, alpha, wi = _inputs(np.zeros(len(m)), np.zeros(len(m)), alpha, wi)
    out = np.full(len(m), np.nan)
    function = _MP_PDFS[mapping]
    with mpmath.workdps(REFERENCE_DIGITS):
        for i in range(len(m)):
            if not np.isfinite(m[i]).all() or not m[i].any() or not alpha[i] > 0:
                continue
            out[i] = float(function(_mp_normalize([mpmath.mpf(c) for c in m[i]]),
                                    mpmath.mpf(alpha[i]), [mpmath.mpf(c) for c in wi[i]]))
    return out
