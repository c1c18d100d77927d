"""What a profiled design's outputs answer to: a reference per kind of block, named by the
profile's [check] reference. Each reference draws the stimulus of its roles (raw codes in the
formats the profile gives them), computes the expected response (raw codes where the check is
bit-exact, real values from the float64 golden otherwise) and, for the VNDF, the golden value of
every pipeline stage a probe can be compared with.

Roles are the profile's field and side-input names: "u0", "u1", "view", "alpha", "x", "seed",
"pixel_id", "sample_id", "u", "v". A vector role ("view", "v") is one side input of three pins
or three fields named role_x, role_y, role_z. Vectors cross between the design's axes and the
golden's (z the normal) by the profile's normal_axis: a cyclic permutation, so handedness holds.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sampler_uvm.dut import fixed_point, model
from sampler_uvm.dut.profile import FORMATS, NumberFormat
from sampler_uvm.stats import golden

Q31 = FORMATS["q1.31"]
VIEW_THETA_MAX_DEGREES = 85.0  # views drawn from the normal to here, uniform in solid angle
VECTOR_ROLES = ("view", "v")
VNDF_OUTPUTS = ("m_x", "m_y", "m_z")  # the output fields a VNDF reference answers
# golden (x, y, z) = design (a[0], a[1], a[2]) for each normal axis
_TO_GOLDEN = {"z": (0, 1, 2), "y": (2, 0, 1), "x": (1, 2, 0)}


def to_golden(vectors: np.ndarray, normal_axis: str) -> np.ndarray:
    return np.asarray(vectors)[..., list(_TO_GOLDEN[normal_axis])]


def to_design(vectors: np.ndarray, normal_axis: str) -> np.ndarray:
    return np.asarray(vectors)[..., list(np.argsort(_TO_GOLDEN[normal_axis]))]


@dataclass
class Case:
    """The requests of a run as the reference reads them."""

    roles: dict[str, np.ndarray]  # raw codes; a vector role (n, 3) in the design's axes
    formats: dict[str, NumberFormat]
    parameters: dict[str, Any]
    normal_axis: str
    index: np.ndarray  # each response's request number (a free-running source: its beat number)
    design_parameters: dict[str, int] = field(default_factory=dict)  # the profile's [parameters]

    def config(self) -> model.SamplerConfig:
        """The model's configuration of the design's parameters (LUT_BITS -> lut_bits, ...)."""
        given: dict[str, Any] = {k.lower(): v for k, v in self.design_parameters.items()
                                 if k.lower() in model.SamplerConfig.__dataclass_fields__}
        return model.SamplerConfig(**given)  # (VISIBLE_GUARD 1 is visible_guard True)

    def real(self, role: str) -> np.ndarray:
        return self.formats[role].to_real(self.roles[role])

    def raw(self, role: str) -> np.ndarray:
        return np.asarray(self.roles[role], dtype=np.int64)


@dataclass
class Expected:
    outputs: dict[str, np.ndarray]  # output field -> raw code (bit-exact) or real value
    sensitivity: np.ndarray | None = None  # per response: the bound's multiplier (angle bounds)
    stages: dict[str, np.ndarray] = field(default_factory=dict)  # stage -> (n, k) real
    derived: dict[str, np.ndarray] = field(default_factory=dict)  # inputs made inside (u0, u1)


@dataclass(frozen=True)
class Stage:
    """A pipeline stage as a function of the requests' roles and of the values the design's
    own upstream stages hold (their probes): evaluated on what the stage was given, it tells a
    stage that computes wrongly from one fed wrongly (bisection). Vectors in the design's axes;
    normal_axis is the axis the function takes as the normal."""

    name: str
    roles: tuple[str, ...]
    upstream: tuple[str, ...]
    local: Callable[[dict[str, np.ndarray], dict[str, np.ndarray], str], np.ndarray]


@dataclass(frozen=True)
class Reference:
    name: str
    roles: tuple[str, ...]
    draw: Callable[[dict[str, Any], np.random.Generator, int], dict[str, np.ndarray]]
    expect: Callable[[Case], Expected]
    vector_output: bool = False  # the three output fields are one direction (angle bounds)
    stages: tuple[Stage, ...] = ()  # the pipeline in order; "output" is the last


# u values at the edges a fixed-point cap mapping meets: 0, either side of 1/2 and of 0.51 (the
# paper's integrated core fails above it), the last codes below 1
U_CORNERS = (0, 1, (1 << 31) - (1 << 22), (1 << 31) - 1, 1 << 31, int(0.505 * 2**32),
             int(0.51 * 2**32), int(0.515 * 2**32), (1 << 32) - (1 << 12), (1 << 32) - 1)


def _u32(rng: np.random.Generator, n: int) -> np.ndarray:
    return rng.integers(0, 1 << 32, size=n, dtype=np.int64)


def _u_with_corners(rng: np.random.Generator, n: int, slow: bool) -> np.ndarray:
    """Uniform u32 but for the first len(U_CORNERS)^2 requests, where u0 (slow False) and u1
    (slow True) walk the cross of the corners: u1 stays on each corner while u0 visits all."""
    u = _u32(rng, n)
    corners = np.asarray(U_CORNERS, dtype=np.int64)
    k = min(n, len(corners) ** 2)
    u[:k] = (np.repeat(corners, len(corners)) if slow else np.resize(corners, k))[:k]
    return u


def _views(rng: np.random.Generator, n: int) -> np.ndarray:
    """Unit views in the golden's axes, uniform in solid angle up to VIEW_THETA_MAX_DEGREES."""
    cos_theta = rng.uniform(np.cos(np.radians(VIEW_THETA_MAX_DEGREES)), 1.0, n)
    return fixed_point.direction(np.arccos(cos_theta), rng.uniform(0.0, 2 * np.pi, n))


def _alpha(parameters: dict[str, Any], rng: np.random.Generator, n: int) -> np.ndarray:
    low, high = parameters.get("alpha", (0.05, 1.0))
    return Q31.from_real(rng.uniform(low, high, n))


def _draw_vndf(parameters: dict[str, Any], rng: np.random.Generator, n: int):
    """u0, u1 raw Q0.32; view Q1.31 in the golden's axes (draw turns it); alpha Q1.31."""
    if not parameters.get("corners", True):  # a statistical run: every u uniform
        return {"u0": _u32(rng, n), "u1": _u32(rng, n), "view": Q31.from_real(_views(rng, n)),
                "alpha": _alpha(parameters, rng, n)}
    return {"u0": _u_with_corners(rng, n, False), "u1": _u_with_corners(rng, n, True),
            "view": Q31.from_real(_views(rng, n)), "alpha": _alpha(parameters, rng, n)}


def _product_seeds(case: Case, pixel: np.ndarray, sample: np.ndarray) -> list[np.ndarray]:
    """Seed of each dimension d: pixel * K_pixel ^ sample * K_sample ^ d * K_dimension (u32)."""
    p = case.parameters
    base = ((np.asarray(pixel, np.uint64) * np.uint64(p["pixel"]))
            ^ (np.asarray(sample, np.uint64) * np.uint64(p["sample"]))) & np.uint64(0xFFFFFFFF)
    return [(base ^ np.uint64((d * p["dimension"]) & 0xFFFFFFFF)).astype(np.uint64)
            for d in (0, 1)]


def _expect_sobol(case: Case) -> Expected:
    points = model.sobol_gray(case.index + int(case.parameters.get("first_index", 0)))
    return Expected({"x0": points[:, 0].astype(np.int64), "x1": points[:, 1].astype(np.int64)})


def _expect_owen(case: Case) -> Expected:
    seeds = _product_seeds(case, case.raw("pixel_id"), case.raw("sample_id"))
    return Expected({name: model.nested_uniform_scramble(case.raw(name), seed).astype(np.int64)
                     for name, seed in zip(("u0", "u1"), seeds, strict=True)})


def _expect_nus(case: Case) -> Expected:
    return Expected({"x": model.nested_uniform_scramble(case.raw("x"), case.raw("seed"))
                     .astype(np.int64)})


def _expect_pass_through(case: Case) -> Expected:
    return Expected({"x": case.raw("x")})


def _expect_sincos(case: Case) -> Expected:
    phi = 2 * np.pi * case.real("u")
    return Expected({"cos": np.cos(phi), "sin": np.sin(phi)})


def _draw_inv_sqrt(parameters: dict[str, Any], rng: np.random.Generator, n: int):
    low, high = parameters["x"]
    return {"x": Q31.from_real(rng.uniform(low, high, n))}


def _expect_inv_sqrt(case: Case) -> Expected:
    return Expected({"y": float(case.parameters["scale"]) / np.sqrt(case.real("x"))})


def _draw_normalize(parameters: dict[str, Any], rng: np.random.Generator, n: int):
    low, high = parameters["length"]
    direction = rng.normal(size=(n, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    return {"v": Q31.from_real(direction * rng.uniform(low, high, (n, 1)))}


def _expect_normalize(case: Case) -> Expected:
    v = case.real("v")
    unit = v / np.linalg.norm(v, axis=1, keepdims=True)
    return Expected({f"n_{axis}": unit[:, k] for k, axis in enumerate("xyz")})


def caps_stages(u0: np.ndarray, u1: np.ndarray, alpha: np.ndarray, view: np.ndarray,
                normal_axis: str) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """Spherical caps (stats.golden.vndf_caps) stage by stage in float64: (m, |h|, stages),
    vectors in the design's axes."""
    ws = golden._normalize(golden._stretch(to_golden(view, normal_axis), alpha))
    phi = 2 * np.pi * u0
    z = (1.0 - u1) * (1.0 + ws[:, 2]) - ws[:, 2]
    s = np.sqrt(np.clip(1.0 - z * z, 0.0, 1.0))
    h = np.stack([s * np.cos(phi), s * np.sin(phi), z], axis=-1) + ws
    unstretched = golden._stretch(h, alpha)
    stages = {"stretched_view": to_design(ws, normal_axis),
              "azimuth": np.stack([np.cos(phi), np.sin(phi)], axis=-1),
              "cap_height": z[:, None], "sin2_theta": (1.0 - z * z)[:, None],
              "half_vector": to_design(h, normal_axis),
              "unstretched_half_vector": to_design(unstretched, normal_axis)}
    m = golden._normalize(unstretched)  # golden.vndf_caps' last step
    return to_design(m, normal_axis), np.linalg.norm(h, axis=1), stages


def _vndf_expected(u0, u1, alpha, view, normal_axis: str) -> Expected:
    m, h_length, stages = caps_stages(u0, u1, alpha, view, normal_axis)
    outputs = {f"m_{axis}": m[:, k] for k, axis in enumerate("xyz")}
    return Expected(outputs, sensitivity=1.0 / (alpha * np.maximum(h_length, 1e-300)),
                    stages=stages)


def _expect_caps(case: Case) -> Expected:
    return _vndf_expected(case.real("u0"), case.real("u1"), case.real("alpha"),
                          case.real("view"), case.normal_axis)


def _expect_model(case: Case) -> Expected:
    m = np.asarray(model.ggx_vndf(case.raw("u0"), case.raw("u1"), case.raw("alpha"),
                                  to_golden(case.raw("view"), case.normal_axis), case.config()))
    m = to_design(m, case.normal_axis)
    return Expected({f"m_{axis}": m[:, k].astype(np.int64) for k, axis in enumerate("xyz")})


def _draw_sampler(parameters: dict[str, Any], rng: np.random.Generator, n: int):
    roles = _draw_vndf(parameters, rng, n)
    del roles["u0"], roles["u1"]
    return {**roles, "sample_index": _u32(rng, n), "pixel_id": _u32(rng, n)}


def _expect_sampler(case: Case) -> Expected:
    m, _ = model.sample(case.raw("sample_index"), case.raw("pixel_id"), case.raw("alpha"),
                        to_golden(case.raw("view"), case.normal_axis), case.config())
    m = to_design(np.asarray(m), case.normal_axis)
    u0, u1 = model.scrambled_sobol(case.raw("sample_index").astype(np.uint64),
                                   case.raw("pixel_id").astype(np.uint64))
    return Expected({f"m_{axis}": m[:, k].astype(np.int64) for k, axis in enumerate("xyz")},
                    derived={"u0": u0 / 2.0**32, "u1": u1 / 2.0**32})


def _draw_pipeline(parameters: dict[str, Any], rng: np.random.Generator, n: int):
    roles = _draw_vndf(parameters, rng, 1)
    del roles["u0"], roles["u1"]
    return {**roles, "pixel_id": _u32(rng, 1), "sample_id": _u32(rng, 1)}


def _expect_pipeline(case: Case) -> Expected:
    points = model.sobol_gray(case.index + int(case.parameters.get("first_index", 0)))
    seeds = _product_seeds(case, case.raw("pixel_id"), case.raw("sample_id"))
    u = [model.nested_uniform_scramble(points[:, d], seeds[d]).astype(np.float64) / 2**32
         for d in (0, 1)]
    expected = _vndf_expected(u[0], u[1], case.real("alpha"), case.real("view"),
                              case.normal_axis)
    expected.derived = {"u0": u[0], "u1": u[1]}
    return expected


def _unit(v: np.ndarray) -> np.ndarray:
    length = np.linalg.norm(v, axis=1, keepdims=True)
    return v / np.where(length > 0, length, 1.0)


def _stretch_design(v: np.ndarray, alpha: np.ndarray, normal_axis: str) -> np.ndarray:
    """Scale the two tangent components by alpha (the normal's left alone), in design axes."""
    scale = np.repeat(np.asarray(alpha, dtype=np.float64)[:, None], 3, axis=1)
    scale[:, "xyz".index(normal_axis)] = 1.0
    return v * scale


def _cap_height(roles, seen, normal_axis):
    ws_normal = seen["stretched_view"][:, "xyz".index(normal_axis)]
    return ((1.0 - roles["u1"]) * (1.0 + ws_normal) - ws_normal)[:, None]


def _half_vector(roles, seen, normal_axis):
    s = np.sqrt(np.clip(seen["sin2_theta"][:, 0], 0.0, None))
    cos_phi, sin_phi = seen["azimuth"][:, 0], seen["azimuth"][:, 1]
    cap = np.stack([s * cos_phi, s * sin_phi, seen["cap_height"][:, 0]], axis=-1)
    return to_design(cap, normal_axis) + seen["stretched_view"]


CAPS_STAGES = (
    Stage("stretched_view", ("view", "alpha"), (), lambda roles, seen, axis: _unit(
        _stretch_design(roles["view"], roles["alpha"], axis))),
    Stage("azimuth", ("u0",), (), lambda roles, seen, axis: np.stack(
        [np.cos(2 * np.pi * roles["u0"]), np.sin(2 * np.pi * roles["u0"])], axis=-1)),
    Stage("cap_height", ("u1",), ("stretched_view",), _cap_height),
    Stage("sin2_theta", (), ("cap_height",), lambda roles, seen, axis: 1.0
          - seen["cap_height"] ** 2),
    Stage("half_vector", (), ("azimuth", "sin2_theta", "cap_height", "stretched_view"),
          _half_vector),
    Stage("unstretched_half_vector", ("alpha",), ("half_vector",),
          lambda roles, seen, axis: _stretch_design(seen["half_vector"], roles["alpha"], axis)),
    Stage("output", (), ("unstretched_half_vector",),
          lambda roles, seen, axis: _unit(seen["unstretched_half_vector"])),
)

REFERENCES = {r.name: r for r in (
    Reference("sobol_gray", (), lambda p, rng, n: {}, _expect_sobol),
    Reference("owen_product_seeds", ("u0", "u1", "pixel_id", "sample_id"),
              lambda p, rng, n: {name: _u32(rng, n) for name in ("u0", "u1", "pixel_id",
                                                                 "sample_id")}, _expect_owen),
    Reference("nested_uniform_scramble", ("x", "seed"),
              lambda p, rng, n: {"x": _u32(rng, n), "seed": _u32(rng, n)}, _expect_nus),
    # a block that moves its payload unchanged (a skid buffer, a delay line, the shell behind
    # a shift register): the proofs' blocks replayed through the environment
    Reference("pass_through", ("x",), lambda p, rng, n: {"x": _u32(rng, n)},
              _expect_pass_through),
    Reference("sincos_2pi", ("u",), lambda p, rng, n: {"u": _u32(rng, n)}, _expect_sincos),
    Reference("inv_sqrt", ("x",), _draw_inv_sqrt, _expect_inv_sqrt),
    Reference("normalize", ("v",), _draw_normalize, _expect_normalize),
    Reference("vndf_caps", ("u0", "u1", "view", "alpha"), _draw_vndf, _expect_caps,
              vector_output=True, stages=CAPS_STAGES),
    Reference("ggx_vndf_model", ("u0", "u1", "view", "alpha"), _draw_vndf, _expect_model,
              vector_output=True),
    Reference("sampler_model", ("sample_index", "pixel_id", "view", "alpha"), _draw_sampler,
              _expect_sampler, vector_output=True),
    Reference("paper_pipeline", ("view", "alpha", "pixel_id", "sample_id"), _draw_pipeline,
              _expect_pipeline, vector_output=True, stages=CAPS_STAGES),
)}


def golden_directions(case: Case, expected: Expected) -> np.ndarray:
    """(n, 3) the float64 golden's half-vectors (design axes) of a VNDF reference's requests,
    whatever its check is (the model's bit-exact codes or the golden itself): from the u the
    requests give, or the u the reference derived for them."""
    u = {role: case.real(role) for role in ("u0", "u1") if role in case.roles} or expected.derived
    m, _, _ = caps_stages(u["u0"], u["u1"], case.real("alpha"), case.real("view"),
                          case.normal_axis)
    return m


def per_pixel(roles: dict[str, np.ndarray], pixels: np.ndarray,
              samples: int) -> dict[str, np.ndarray]:
    """The roles of the first `samples` samples of each pixel, pixel after pixel (the pulled-back
    discrepancy run): where u is given, the model's scrambled Sobol points of those pixels;
    where the ids are, the sample index and pixel id. A design that makes its points from ids it
    holds for a run keeps its roles: its run is one pixel's points in index order."""
    sample = np.tile(np.arange(samples, dtype=np.uint64), len(pixels))
    pixel = np.repeat(np.asarray(pixels, dtype=np.uint64), samples)
    out = dict(roles)
    if "u0" in roles and "u1" in roles:
        u0, u1 = model.scrambled_sobol(sample, pixel)
        out["u0"], out["u1"] = u0.astype(np.int64), u1.astype(np.int64)
    if "sample_index" in roles and "pixel_id" in roles:
        out["sample_index"], out["pixel_id"] = sample.astype(np.int64), pixel.astype(np.int64)
    return out


def draw(reference: Reference, parameters: dict[str, Any], normal_axis: str,
         rng: np.random.Generator, n: int) -> dict[str, np.ndarray]:
    """The reference's roles for n requests, raw, vectors in the design's axes."""
    roles = reference.draw(parameters, rng, n)
    if "view" in roles:
        roles["view"] = to_design(roles["view"], normal_axis)
    return roles
