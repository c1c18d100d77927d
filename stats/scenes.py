"""Scenes: what a renderer asks of the sampler, and how much datapath error its image can hide.

A scene is a TOML file in the top-level scenes/ folder:

    name, description
    pixels = 2073600            # the frame's
    spp = 4  or  [1024, 4096]   # samples per pixel; a range is judged at its largest
    error_budget = 0.1          # datapath error allowed, a fraction of the estimator's own error
    precision = 0.1             # relative 99% interval wanted on that ratio (sets test pixels)
    [roughness] kind = "log_uniform", low, high          # or [requests] kind = "histogram",
    [view] kind = "uniform_solid_angle", low_deg, high_deg  #    file = "recorded.json"
    [integrand] f0, sun_direction, sun_sharpness, sun_power

Each test pixel is one surface point: a request (alpha, view) drawn from the scene, a random
pixel id, and its first spp scrambled Sobol points (dut/model.py, as the RTL makes them). The
integrand is a GGX conductor lit by an analytic sky with a sun: the VNDF estimator of the
reflected radiance, F(wi.m) G1(wo) L(wo) for wo = reflect(wi, m) above the horizon, 0 below.

The estimator's own error is measured, not assumed: the RMSE over pixels of the float64 golden
(stats/golden.py, on the same quantised inputs and points) against a reference from the same
pixel's first REFERENCE_FACTOR x spp points. For Owen-scrambled points this error falls faster
than sigma / sqrt(spp), so a datapath error that noise hides at 4 spp shows at 4096. A
configuration passes the scene when the RMSE over pixels of its estimates against the golden's
(the datapath's error in the image) stays under error_budget x the estimator's error, with 99%
confidence (bootstrap over pixels).
"""

from __future__ import annotations

import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from sampler_uvm.dut import fixed_point, model
from sampler_uvm.dut.model import SamplerConfig
from sampler_uvm.flow import compiled_model
from sampler_uvm.stats import golden
from sampler_uvm.stats.bias import Z_99

SCENES_DIR = Path(__file__).resolve().parents[1] / "scenes"
# The reference takes 32 x spp points of the same sequence: its own error is then 32^-r of the
# estimator's for a convergence rate N^-r (Owen's on a smooth integrand r = 1.5: 0.6%; r = 0.5,
# no better than pseudo-random, bounds it by 18%)
REFERENCE_FACTOR = 32
BOOTSTRAP = 400
CHUNK = 1 << 20


@dataclass(frozen=True)
class Integrand:
    f0: float = 0.9  # Schlick's reflectance at normal incidence
    sun_direction: tuple[float, float, float] = (0.3, 0.2, 0.9327379053088815)
    sun_sharpness: float = 200.0  # the sun lobe exp(k (wo.s - 1)): larger is smaller and sharper
    sun_power: float = 10.0

    def __call__(self, wi: np.ndarray, m: np.ndarray, alpha: np.ndarray) -> np.ndarray:
        """F(wi.m) G1(wo) L(wo), 0 where wo = reflect(wi, m) is not above the horizon."""
        cos_wi_m = np.sum(wi * m, axis=-1)
        wo = 2.0 * cos_wi_m[:, None] * m - wi
        above = wo[:, 2] > 0.0
        wo_safe = np.where(above[:, None], wo, [0.0, 0.0, 1.0])
        fresnel = self.f0 + (1.0 - self.f0) * (1.0 - np.clip(cos_wi_m, 0.0, 1.0)) ** 5
        g1 = 1.0 / (1.0 + golden.smith_lambda(wo_safe, alpha))
        sun = np.asarray(self.sun_direction) / np.linalg.norm(self.sun_direction)
        radiance = (0.5 + 0.5 * wo_safe[:, 2]
                    + self.sun_power * np.exp(self.sun_sharpness * (wo_safe @ sun - 1.0)))
        return np.where(above, fresnel * g1 * radiance, 0.0)


@dataclass(frozen=True)
class Scene:
    name: str
    description: str
    pixels: int
    spp: int  # the largest of the scene's range: its most demanding
    error_budget: float
    precision: float
    requests: dict  # the [roughness] and [view] tables, or a recorded histogram
    integrand: Integrand = field(default_factory=Integrand)
    path: Path | None = None

    @property
    def test_pixels(self) -> int:
        """Pixels the scene's test needs: the ratio of two RMSEs over P pixels has a relative
        standard error of about 1 / sqrt(P) (each RMSE's is 1 / sqrt(2 P)), so a 99% interval of
        +-precision needs (z_99 / precision)^2 of them, and never more than the frame has."""
        return min(self.pixels, math.ceil((Z_99 / self.precision) ** 2))


def load(path: Path | str) -> Scene:
    path = Path(path)
    data = tomllib.loads(path.read_text())
    missing = {"name", "pixels", "spp", "error_budget", "integrand"} - set(data)
    if missing:
        raise ValueError(f"{path}: missing {sorted(missing)}")
    spp = data["spp"]
    requests = data.get("requests") or {"roughness": data["roughness"], "view": data["view"]}
    if requests.get("kind") == "histogram":
        requests = {**requests, "histogram": json.loads(
            (path.parent / requests["file"]).read_text())}
    integrand = data["integrand"]
    return Scene(name=data["name"], description=data.get("description", ""),
                 pixels=int(data["pixels"]), spp=int(max(spp) if isinstance(spp, list) else spp),
                 error_budget=float(data["error_budget"]),
                 precision=float(data.get("precision", 0.1)), requests=requests,
                 integrand=Integrand(
                     f0=float(integrand.get("f0", Integrand.f0)),
                     sun_direction=tuple(integrand.get("sun_direction", Integrand.sun_direction)),
                     sun_sharpness=float(integrand.get("sun_sharpness", Integrand.sun_sharpness)),
                     sun_power=float(integrand.get("sun_power", Integrand.sun_power))),
                 path=path)


def shipped() -> list[Path]:
    return sorted(SCENES_DIR.glob("*.toml"))


def draw_requests(scene: Scene, n: int, rng: np.random.Generator
                  ) -> tuple[np.ndarray, np.ndarray]:
    """n requests (alpha, view polar angle in degrees) from the scene's distribution."""
    if scene.requests.get("kind") == "histogram":
        histogram = scene.requests["histogram"]
        edges = np.asarray(histogram["view_edges_deg"], dtype=np.float64)
        alphas = np.array([s["alpha"] for s in histogram["surfaces"]])
        counts = np.array([s["counts"] for s in histogram["surfaces"]], dtype=np.float64)
        cell = rng.choice(counts.size, size=n, p=(counts / counts.sum()).ravel())
        surface, view_bin = np.divmod(cell, counts.shape[1])
        return alphas[surface], rng.uniform(edges[view_bin], edges[view_bin + 1])
    roughness, view = scene.requests["roughness"], scene.requests["view"]
    if roughness["kind"] != "log_uniform" or view["kind"] != "uniform_solid_angle":
        raise ValueError(f"{scene.path}: roughness must be log_uniform and view "
                         f"uniform_solid_angle (or [requests] a histogram), got "
                         f"{roughness['kind']!r} / {view['kind']!r}")
    alpha = np.exp(rng.uniform(np.log(roughness["low"]), np.log(roughness["high"]), n))
    cos_theta = rng.uniform(np.cos(np.radians(view["high_deg"])),
                            np.cos(np.radians(view["low_deg"])), n)
    return alpha, np.degrees(np.arccos(cos_theta))


@dataclass
class ScenePixels:
    """The test pixels of a scene, their points and the golden's figures on them."""

    scene: Scene
    seed: int
    alpha_q31: np.ndarray  # (P,)
    wi_q31: np.ndarray  # (P, 3)
    pixel_id: np.ndarray  # (P,) uint64
    golden_estimate: np.ndarray  # (P,)
    reference: np.ndarray  # (P,)

    @property
    def estimator_errors(self) -> np.ndarray:
        return self.golden_estimate - self.reference

    @property
    def estimator_rmse(self) -> float:
        return float(np.sqrt(np.mean(self.estimator_errors ** 2)))


def _pixel_means(scene: Scene, alpha_q31, wi_q31, pixel_id, count: int, sample
                 ) -> np.ndarray:
    """Per pixel, the mean of the integrand over its first `count` points through `sample`
    (u0, u1, alpha_q31, wi_q31 rows -> float half-vectors)."""
    means = np.empty(len(pixel_id))
    per_chunk = max(1, CHUNK // count)
    index = np.arange(count, dtype=np.uint64)
    for start in range(0, len(pixel_id), per_chunk):
        part = slice(start, start + per_chunk)
        k = len(pixel_id[part])
        u0, u1 = model.scrambled_sobol(np.tile(index, k), np.repeat(pixel_id[part], count))
        alpha = np.repeat(alpha_q31[part], count)
        wi = np.repeat(wi_q31[part], count, axis=0)
        m = sample(u0, u1, alpha, wi)
        values = scene.integrand(fixed_point.from_q31(wi), m, fixed_point.from_q31(alpha))
        means[part] = values.reshape(k, count).mean(axis=1)
    return means


def golden_sample(u0, u1, alpha_q31, wi_q31) -> np.ndarray:
    """The float64 caps method on the inputs the hardware gets (Q0.32 points, Q1.31 requests)."""
    return golden.vndf_caps(fixed_point.from_u32(u0), fixed_point.from_u32(u1),
                            fixed_point.from_q31(alpha_q31), fixed_point.from_q31(wi_q31))


def config_sample(config: SamplerConfig, compiled: bool = False):
    """The bit-exact model of config with golden_sample's signature, its output as floats
    (compiled: the compiled model, the same bits at about 5x the speed)."""
    ggx_vndf = compiled_model.ggx_vndf if compiled else model.ggx_vndf

    def sample(u0, u1, alpha_q31, wi_q31):
        return fixed_point.from_q31(ggx_vndf(u0, u1, alpha_q31, wi_q31, config))
    return sample


def prepare(scene: Scene, seed: int, pixels: int | None = None) -> ScenePixels:
    """The scene's test pixels (scene.test_pixels unless given), the golden's estimates at spp
    and the reference at REFERENCE_FACTOR x spp."""
    rng = np.random.default_rng(seed)
    count = pixels or scene.test_pixels
    alpha, view_deg = draw_requests(scene, count, rng)
    alpha_q31 = fixed_point.q31(alpha)
    wi_q31 = fixed_point.view_q31(view_deg, rng.uniform(0.0, 360.0, count))
    pixel_id = rng.integers(0, 1 << 32, count, dtype=np.uint64)
    estimate = _pixel_means(scene, alpha_q31, wi_q31, pixel_id, scene.spp, golden_sample)
    reference = _pixel_means(scene, alpha_q31, wi_q31, pixel_id,
                             REFERENCE_FACTOR * scene.spp, golden_sample)
    return ScenePixels(scene, seed, alpha_q31, wi_q31, pixel_id, estimate, reference)


@dataclass(frozen=True)
class SceneVerdict:
    config: str
    datapath_rmse: float  # over pixels, the configuration's estimates against the golden's
    datapath_mean: float  # their mean: the part that does not average out over the image
    estimator_rmse: float
    ratio: float  # datapath_rmse / estimator_rmse
    ratio_interval: tuple[float, float]  # 99%, bootstrap over pixels
    budget: float

    @property
    def passes(self) -> bool:
        """Under budget with 99% confidence."""
        return self.ratio_interval[1] <= self.budget

    def describe(self) -> str:
        return (f"{self.config}: datapath RMSE {self.datapath_rmse:.3g} (mean "
                f"{self.datapath_mean:+.2g}) = {self.ratio:.3g} x the estimator's "
                f"{self.estimator_rmse:.3g} (99% interval {self.ratio_interval[0]:.3g} - "
                f"{self.ratio_interval[1]:.3g}; budget {self.budget:g}): "
                f"{'passes' if self.passes else 'fails'}")


def judge(prepared: ScenePixels, config: SamplerConfig) -> SceneVerdict:
    """The scene's test of one configuration, on the prepared pixels and points."""
    scene = prepared.scene
    estimate = _pixel_means(scene, prepared.alpha_q31, prepared.wi_q31,
                            prepared.pixel_id, scene.spp, config_sample(config))
    datapath = estimate - prepared.golden_estimate
    noise = prepared.estimator_errors
    rng = np.random.default_rng([prepared.seed, 99])
    picks = rng.integers(0, len(datapath), (BOOTSTRAP, len(datapath)))
    ratios = np.sqrt(np.mean(datapath[picks] ** 2, axis=1) / np.mean(noise[picks] ** 2, axis=1))
    low, high = np.quantile(ratios, [0.005, 0.995])
    datapath_rmse = float(np.sqrt(np.mean(datapath ** 2)))
    return SceneVerdict(config.name, datapath_rmse, float(np.mean(datapath)),
                        prepared.estimator_rmse, datapath_rmse / prepared.estimator_rmse,
                        (float(low), float(high)), scene.error_budget)
