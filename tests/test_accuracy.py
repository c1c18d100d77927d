"""Accuracy of the fixed-point model against float64, each measurement checked against the bound
derived in stats/accuracy.py (the RTL equals the model bit for bit, see test_rtl.py)."""

from __future__ import annotations

import dataclasses
import os

import numpy as np
import pytest

from sampler_uvm.dut import fixed_point, model, roms
from sampler_uvm.sequences import stimulus
from sampler_uvm.stats import accuracy, bias, golden

PAPER_INV_SQRT_ERROR = 1.5e-5  # the paper's reported worst absolute error (0.25 x^-0.5 output)


def _inv_sqrt_relative_error(x: np.ndarray, config: model.SamplerConfig) -> np.ndarray:
    mant, exponent = model.inv_sqrt(x, config)
    value = mant / 2.0**30 * np.exp2(exponent)
    return np.abs(value * np.sqrt(fixed_point.from_q31(x)) - 1.0)


def _inv_sqrt_sample(rng: np.random.Generator) -> np.ndarray:
    powers = np.int64(1) << np.arange(31)
    structured = np.concatenate([powers, powers - 1, powers + 1, (powers * 3) >> 1])
    random = rng.integers(1, 1 << 31, 1 << 21, dtype=np.int64) >> rng.integers(0, 31, 1 << 21)
    x = np.concatenate([structured, random])
    return x[(x > 0) & (x < 1 << 31)]


@pytest.mark.parametrize("nr_iters", [1, 2, 3])
def test_inv_sqrt_within_bound_sampled(nr_iters, sampler_seed, figures):
    config = model.SamplerConfig(nr_iters=nr_iters)
    x = _inv_sqrt_sample(np.random.default_rng(sampler_seed))
    worst = float(_inv_sqrt_relative_error(x, config).max())
    bound = accuracy.inv_sqrt_relative_bound(config)
    figures.append(f"inv_sqrt NR_ITERS={nr_iters}: max relative error {worst:.3e} over {len(x)} "
                   f"inputs, bound {bound:.3e} (paper: {PAPER_INV_SQRT_ERROR:.1e})")
    assert worst <= bound, f"relative error {worst:.3e} > bound {bound:.3e}, seed {sampler_seed}"
    if nr_iters == 3:
        assert bound < PAPER_INV_SQRT_ERROR


@pytest.mark.parametrize("config", [model.PAPER_CONFIG, model.HIGH_PRECISION_CONFIG,
                                    model.SamplerConfig(nr_iters=1),
                                    model.SamplerConfig(mul_wide=22, mul_narrow=18),
                                    model.SamplerConfig(mul_wide=29, mul_narrow=18)],
                         ids=lambda config: config.name)
def test_newton_residual_stays_in_its_range(config, sampler_seed):
    """The RTL holds e = 1 - x y^2 as a signed MUL_NARROW-bit value below 2^-5: the derived
    bound says it fits, and the first step's residual (the largest) measured on the sample
    stays inside it."""
    bound = accuracy.newton_residual_bound(config)
    assert bound < 2.0**-model.NEWTON_RESIDUAL_SCALE, (
        f"|e| may reach {bound:.5f} >= 2^-{model.NEWTON_RESIDUAL_SCALE} for {config.name}")
    x = _inv_sqrt_sample(np.random.default_rng(sampler_seed))
    mant, exponent = model.inv_sqrt(x, config)
    x_norm = x << (2 * exponent)
    seed = roms.INV_SQRT_SEED_TABLE[x_norm >> (31 - roms.INV_SQRT_SEED_BITS)] / 2.0**30
    residual = np.abs(1.0 - x_norm / 2.0**31 * seed**2)
    assert residual.max() <= bound, f"seed residual {residual.max():.5f} > bound {bound:.5f}"


@pytest.mark.slow
def test_inv_sqrt_within_bound_exhaustive(figures):
    """Every positive Q1.31 input (2^31 - 1 of them) in chunks: `nox -s exhaustive`."""
    config = model.SamplerConfig(nr_iters=int(os.environ.get("SAMPLER_NR_ITERS", "3")))
    bound = accuracy.inv_sqrt_relative_bound(config)
    chunk = 1 << 24
    worst, worst_x = 0.0, 0
    for start in range(1, 1 << 31, chunk):
        x = np.arange(start, min(start + chunk, 1 << 31), dtype=np.int64)
        error = _inv_sqrt_relative_error(x, config)
        i = int(np.argmax(error))
        if error[i] > worst:
            worst, worst_x = float(error[i]), int(x[i])
        if (start // chunk) % 16 == 0:
            print(f"inv_sqrt exhaustive: {start / 2**31:6.1%} done, worst so far {worst:.3e}",
                  flush=True)
    figures.append(f"inv_sqrt NR_ITERS={config.nr_iters} exhaustive over all 2^31 - 1 positive "
                   f"inputs: max relative error {worst:.3e} at x = {worst_x}, bound {bound:.3e}")
    assert worst <= bound, f"x = {worst_x}: relative error {worst:.3e} > bound {bound:.3e}"


@pytest.mark.parametrize("in_width", [32, 64])
def test_norm3_within_bound_including_short_vectors(in_width, sampler_seed, figures):
    """Components within the bound for |v| from one LSB to full scale; at IN_WIDTH = 32 the
    shortest random vectors are |v| ~ 2^-24 and below."""
    rng = np.random.default_rng(sampler_seed)
    n = 1 << 18
    limit = (1 << (in_width - 1)) - 1
    v = rng.integers(-limit, limit, (n, 3), dtype=np.int64, endpoint=True)
    v >>= rng.integers(0, in_width - 2, (n, 1))
    v = v[np.any(v != 0, axis=1)]
    exact = v / np.linalg.norm(v.astype(np.float64), axis=1, keepdims=True)
    out = fixed_point.from_q31(model.norm3(v, in_width=in_width))
    error = np.abs(out - exact)
    turned = golden.angle_between(out, exact)
    length = np.linalg.norm(v.astype(np.float64), axis=1) / 2.0 ** (in_width - 1)
    short = length < 2.0**-24
    bound = accuracy.norm3_component_bound(model.PAPER_CONFIG)
    direction_bound = accuracy.norm3_direction_bound(model.PAPER_CONFIG)
    figures.append(f"norm3 IN_WIDTH={in_width}: max component error {error.max():.3e} "
                   f"(vectors shorter than 2^-24 of full scale: {error[short].max():.3e}, "
                   f"{short.sum()} of them), bound {bound:.3e}; max angle to v {turned.max():.3e}"
                   f" rad, bound {direction_bound:.3e}")
    assert short.sum() > 1000
    assert error.max() <= bound
    assert turned.max() <= direction_bound


@pytest.mark.parametrize("config_name", list(model.CONFIGS))
def test_sincos_within_bound(config_name, sampler_seed, figures):
    config = model.CONFIGS[config_name]
    u = stimulus.with_corners(stimulus.U_CORNERS,
                              stimulus.random_u32(np.random.default_rng(sampler_seed), 1 << 20))
    cos_phi, sin_phi = model.sincos(u, config)
    phi = 2.0 * np.pi * fixed_point.from_u32(u)
    error = np.maximum(np.abs(fixed_point.from_q31(cos_phi) - np.cos(phi)),
                       np.abs(fixed_point.from_q31(sin_phi) - np.sin(phi)))
    bound = accuracy.sincos_bound(config)
    figures.append(f"sincos {config.name}: max error {error.max():.3e}, bound {bound:.3e}")
    assert error.max() <= bound


CANCELLATION_U1 = 1.0 - 2.0**-10  # u1 above this: h = c + ws may cancel


def _assert_within_bound(req: dict[str, np.ndarray], error: np.ndarray, bound: np.ndarray,
                         seed: int) -> None:
    over = np.nonzero(error > bound)[0]
    assert len(over) == 0, (
        f"{len(over)} samples exceed their bound, first: u0={req['u0'][over[0]]} "
        f"u1={req['u1'][over[0]]} alpha={req['alpha'][over[0]]} wi={req['wi'][over[0]].tolist()} "
        f"error {error[over[0]]:.3e} > bound {bound[over[0]]:.3e}; seed {seed}")


@pytest.mark.parametrize("config_name", list(model.CONFIGS))
def test_ggx_vndf_within_derived_bound(config_name, sampler_seed, figures):
    """Every sample's angle to float64 caps within its own bound; the cancellation region
    (u1 > 1 - 2^-10) is measured and reported on its own."""
    config = model.CONFIGS[config_name]
    rng = np.random.default_rng(sampler_seed)
    n = 1 << 19
    req = stimulus.ggx_requests(rng, n)
    # a dense slice of the cancellation region, which uniform u1 would hardly visit
    req["u1"][-n // 8:] = (1 << 32) - rng.integers(1, 1 << 22, n // 8, dtype=np.uint64)
    undefined = accuracy.reference_undefined(req["wi"])
    valid = ~model.ggx_vndf_error(req["alpha"], req["wi"], config) & ~undefined
    req = {k: v[valid] for k, v in req.items()}
    m = model.ggx_vndf(req["u0"], req["u1"], req["alpha"], req["wi"], config)
    error = accuracy.ggx_angle_error(req["u0"], req["u1"], req["alpha"], req["wi"], m)
    bound = accuracy.ggx_angle_bound(req["u0"], req["u1"], req["alpha"], req["wi"], config)
    assert not np.isnan(error).any(), "a float64 reference missing where it is defined"
    figures.append(f"ggx_vndf {config.name}: {int(undefined.sum())} requests at a view exactly "
                   "-z (no float64 reference) left out")
    cancel = fixed_point.from_u32(req["u1"]) > CANCELLATION_U1
    for name, region in (("regular (u1 <= 1 - 2^-10)", ~cancel),
                         ("cancellation (u1 > 1 - 2^-10)", cancel)):
        e, b = error[region], bound[region]
        figures.append(
            f"ggx_vndf {config.name} {name}: {region.sum()} samples, angle max {e.max():.3e} "
            f"p99.9 {np.quantile(e, 0.999):.3e} median {np.median(e):.3e} rad; per-sample bound "
            f"median {np.median(b):.3e}, max error/bound {np.max(e / b):.3f}")
    _assert_within_bound(req, error, bound, sampler_seed)


# a request near the horizon whose answer the advised datapath's guard replaces by the normal
# (test_ggx_vndf_within_derived_bound at seed 1 found it over the bound before the guard's term)
GUARD_FIND = {"u0": 3541117844, "u1": 4292063339, "alpha": 369861246,
              "wi": [-978671276, 1911039888, 42603973]}


def test_the_bound_of_a_guarded_datapath_covers_the_normal_it_answers():
    """The guard answers the normal where it cannot prove the answer visible; the bound then
    covers the reference's angle to the normal, which the datapath's own bound does not."""
    req = {k: np.array([v], dtype=np.int64 if k == "wi" else np.uint64)
           for k, v in GUARD_FIND.items() if k != "wi"}
    req["wi"] = np.array([GUARD_FIND["wi"]], dtype=np.int64)
    guarded = model.ADVISED_CONFIG
    unguarded = dataclasses.replace(guarded, visible_guard=False)
    m = model.ggx_vndf(req["u0"], req["u1"], req["alpha"], req["wi"], guarded)
    assert m.tolist() == [model.UNIT_Z_Q31.tolist()], "the guard kept this answer"
    error = accuracy.ggx_angle_error(req["u0"], req["u1"], req["alpha"], req["wi"], m)[0]
    assert error > accuracy.ggx_angle_bound(req["u0"], req["u1"], req["alpha"], req["wi"],
                                            unguarded)[0]
    assert error <= accuracy.ggx_angle_bound(req["u0"], req["u1"], req["alpha"], req["wi"],
                                             guarded)[0]


ANTIPARALLEL_FIND = {"u0": 4060131405, "u1": 2207096229, "alpha": 33294909,
                     "wi": [-37099880, -12643488, -2147125930]}  # coverage closure, seed 1


@pytest.mark.parametrize("config_name", list(model.CONFIGS))
def test_ggx_vndf_bound_where_the_stretched_view_turns_to_minus_z(config_name, sampler_seed,
                                                                   figures):
    """Views just below the horizon's antipode (wi near -z) at small alpha: 1 + ws_z -> 0 and
    the cap radius inherits its relative error. The request the coverage-driven sequence found
    (1.14 x the bound before that term was derived) and a dense neighbourhood of it."""
    config = model.CONFIGS[config_name]
    rng = np.random.default_rng(sampler_seed)
    n = 1 << 16
    theta = 180.0 - np.exp(rng.uniform(np.log(1e-3), np.log(5.0), n))  # degrees from +z
    wi = fixed_point.q31(fixed_point.direction(np.radians(theta), rng.uniform(0, 2 * np.pi, n)))
    req = {"u0": rng.integers(0, 1 << 32, n, dtype=np.uint64),
           "u1": rng.integers(0, 1 << 32, n, dtype=np.uint64),
           "alpha": fixed_point.q31(np.exp(rng.uniform(np.log(1e-3), np.log(0.3), n))),
           "wi": wi}
    for key, value in ANTIPARALLEL_FIND.items():
        req[key][0] = value
    valid = ~model.ggx_vndf_error(req["alpha"], req["wi"], config)
    req = {k: v[valid] for k, v in req.items()}
    m = model.ggx_vndf(req["u0"], req["u1"], req["alpha"], req["wi"], config)
    error = accuracy.ggx_angle_error(req["u0"], req["u1"], req["alpha"], req["wi"], m)
    bound = accuracy.ggx_angle_bound(req["u0"], req["u1"], req["alpha"], req["wi"], config)
    figures.append(
        f"ggx_vndf {config.name} near wi = -z: {len(error)} samples, angle max {error.max():.3e}"
        f" median {np.median(error):.3e} rad (the find: {error[0]:.3e}); bound median "
        f"{np.median(bound):.3e}, {np.mean(bound >= 1.0):.1%} of bounds >= 1 rad, max "
        f"error/bound {np.max(error / bound):.3f}")
    _assert_within_bound(req, error, bound, sampler_seed)


@pytest.mark.parametrize("config_name", list(model.CONFIGS))
def test_bias_within_target(config_name, sampler_seed, figures, record):
    """|mean signed error| + its 99% interval of every component over 10^7 requests within the
    configuration's target (stats/bias.py; about 15 s each)."""
    config = model.CONFIGS[config_name]
    result = bias.measure(config, 10_000_000, sampler_seed)
    figures.append(bias.table([result]))
    target = bias.TARGETS[config.name]
    record(f"bias_{config.name}", config=config.name, requests=result.count, target=target,
           rows=[{"component": name, "mean": result.mean[axis],
                  "interval_99": result.half_width[axis],
                  "reach": abs(result.mean[axis]) + result.half_width[axis]}
                 for axis, name in enumerate(bias.COMPONENTS)])
    assert result.worst <= target, (
        f"{config.name}: bias reaches {result.worst:.3e} > target {target:.0e}\n"
        f"{bias.table([result])}\nreproduce: python -m sampler_uvm.stats.bias --count 10000000 "
        f"--seed {sampler_seed} --config {config_name}")


def test_bias_measure_sees_a_truncation_left_in(monkeypatch, sampler_seed):
    """The mistake the measure exists for: every narrowed operand truncated instead of rounded
    half up. 2^20 requests already put the bias of both configurations past their targets."""
    monkeypatch.setattr(model, "round_half_up", lambda value, drop: value >> drop)
    for config in model.CONFIGS.values():
        result = bias.measure(config, 1 << 20, sampler_seed)
        assert result.worst > bias.TARGETS[config.name], (
            f"{config.name}: truncation unseen, bias reaches only {result.worst:.3e}\n"
            f"{bias.table([result])}")
