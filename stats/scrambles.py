"""Owen scrambles of the 2-D Sobol net compared: the paper's hash against a better hash and
true nested uniform scrambling.

- laine_karras: Burley's hash of Laine and Karras' permutation (JCGT 9(4), 2020), the paper's
  and the RTL's (model.nested_uniform_scramble);
- vegdahl: the hash of Vegdahl's "Building a Better LK Hash" (2021), which pbrt-v4 ships as its
  FastOwenScrambler (the same constants and steps: one function, both names);
- nested_uniform: the reference, Owen's nested uniform scrambling with an independent random
  bit at every node of the binary tree (numpy's PCG64): for 2^m points a table of the 2^d node
  bits at each depth d < m, and below depth m, where every point is alone in its subtree,
  independent random digits per point.

Each scramble(x_u32, rng) draws what it needs from rng (a seed, or the node bits) and returns
the scrambled u32 values, so one rng stream gives one randomisation of a whole point set.

Measures (compare() runs them all): the RMSE of smooth integrands against N over many
randomisations and its slope (Owen 1997: N^-1.5), the (0,m,2)-net property, the correlation
between the sequences of neighbouring pixels, the spread of the squared L2-star discrepancy
across randomisations.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from sampler_uvm.dut import model
from sampler_uvm.stats import discrepancy, nets

VEGDAHL_CONSTANTS = (0x3D20ADEA, 0x05526C56, 0x53A22864)
Scramble = Callable[[np.ndarray, np.random.Generator], np.ndarray]


def vegdahl_hash(x, seed) -> np.ndarray:
    """Vegdahl 2021 on bit-reversed values: x ^= x c0; x += seed; x *= (seed >> 16) | 1;
    x ^= x c1; x ^= x c2 (c0, c1, c2 even, the multiplier odd: a bijection that flips each bit
    by the bits below it only, as Laine-Karras)."""
    x = np.asarray(x, dtype=np.uint64).astype(np.uint32)
    seed = np.uint32(seed)
    x ^= x * np.uint32(VEGDAHL_CONSTANTS[0])
    x += seed
    x *= (seed >> np.uint32(16)) | np.uint32(1)
    x ^= x * np.uint32(VEGDAHL_CONSTANTS[1])
    x ^= x * np.uint32(VEGDAHL_CONSTANTS[2])
    return x


# the hashed scrambles by their seed: the hash on the bit-reversed value, reversed back
HASHES: dict[str, Callable[[np.ndarray, np.uint32], np.ndarray]] = {
    "laine_karras": model.nested_uniform_scramble,
    "vegdahl": lambda x, seed: model.rev32(vegdahl_hash(model.rev32(x), seed)),
}


def nested_uniform(x_u32, rng: np.random.Generator) -> np.ndarray:
    """True nested uniform scrambling of the values x (a whole point set at once): digit d
    (from the top) flips by the random bit of its node, the prefix of the d digits above it;
    from the depth at which every value is alone in its subtree, independent random digits."""
    x = np.asarray(x_u32, dtype=np.uint64).astype(np.uint32)
    n = len(x)
    out = x.copy()
    for d in range(32):
        prefix = (x >> np.uint32(32 - d)).astype(np.int64) if d else np.zeros(n, np.int64)
        if (1 << d) <= 4 * n:  # a table of every node's bit at this depth
            flips = rng.integers(0, 2, 1 << d, dtype=np.uint32)[prefix]
        else:
            nodes, node_of = np.unique(prefix, return_inverse=True)
            if len(nodes) == n:
                out ^= rng.integers(0, 1 << (32 - d), n, dtype=np.uint64).astype(np.uint32)
                break
            flips = rng.integers(0, 2, len(nodes), dtype=np.uint32)[node_of]
        out ^= flips << np.uint32(31 - d)
    return out


def _by_hash(name: str) -> Scramble:
    return lambda x, rng: HASHES[name](x, np.uint32(rng.integers(0, 1 << 32)))


SCRAMBLES: dict[str, Scramble] = {"laine_karras": _by_hash("laine_karras"),
                                  "vegdahl": _by_hash("vegdahl"), "nested_uniform": nested_uniform}


def scrambled_net(scramble: Scramble, n: int, rng: np.random.Generator
                  ) -> tuple[np.ndarray, np.ndarray]:
    """The first n points of the 2-D Sobol sequence (natural order), each dimension scrambled
    by its own draw from rng."""
    index = np.arange(n, dtype=np.uint64)
    return scramble(model.sobol(index, 0), rng), scramble(model.sobol(index, 1), rng)


def _to_unit(x_u32) -> np.ndarray:
    return (np.asarray(x_u32, dtype=np.float64) + 0.5) / 2.0**32


# smooth integrands over [0, 1]^2 with their exact integrals
INTEGRANDS: dict[str, tuple[Callable[[np.ndarray, np.ndarray], np.ndarray], float]] = {
    "exp(x + y)": (lambda x, y: np.exp(x + y), (math.e - 1.0) ** 2),
    # sum over k of 1 / ((k + 1)^2 k!)
    "exp(x y)": (lambda x, y: np.exp(x * y), 1.3179021514544038),
}


@dataclass
class RmseCurve:
    scramble: str
    integrand: str
    counts: list[int]
    rmse: list[float]
    rmse_se: list[float]  # standard error of each RMSE from the spread of squared errors
    slope: float  # least-squares slope of log RMSE against log N over the fitted counts


def rmse_curve(scramble: str, integrand: str, log2_max: int, randomisations: int, seed: int,
               log2_fit_from: int = 6, scramble_function: Scramble | None = None) -> RmseCurve:
    """The RMSE of the integrand's estimate over randomisations at N = 4 .. 2^log2_max, by the
    scramble named (or scramble_function, under that name)."""
    function, exact = INTEGRANDS[integrand]
    scramble_points = scramble_function or SCRAMBLES[scramble]
    counts = [1 << k for k in range(2, log2_max + 1)]
    squared = np.empty((randomisations, len(counts)))
    for r in range(randomisations):
        rng = np.random.default_rng([seed, r])
        x, y = scrambled_net(scramble_points, counts[-1], rng)
        values = function(_to_unit(x), _to_unit(y))
        sums = np.cumsum(values)
        squared[r] = (sums[np.array(counts) - 1] / np.array(counts) - exact) ** 2
    mse = squared.mean(axis=0)
    rmse = np.sqrt(mse)
    # delta method: se(sqrt(mse)) = se(mse) / (2 sqrt(mse))
    rmse_se = squared.std(axis=0, ddof=1) / np.sqrt(randomisations) / (2 * rmse)
    fit = np.array(counts) >= 1 << log2_fit_from
    slope = float(np.polyfit(np.log(np.array(counts)[fit]), np.log(rmse[fit]), 1)[0])
    return RmseCurve(scramble, integrand, counts, rmse.tolist(), rmse_se.tolist(), slope)


def net_violation_count(scramble: str, m_max: int, seed: int) -> int:
    x, y = scrambled_net(SCRAMBLES[scramble], 1 << m_max, np.random.default_rng(seed))
    return len(nets.net_violations(x, y, m_max))


def pixel_u0(scramble: str, n: int, pixel: int, hashed_seeds: bool, seed: int) -> np.ndarray:
    """u0 of a pixel's first n samples by Burley's chain (model.scrambled_sobol) with the given
    scramble for both the index shuffle and the point: a hash takes the pixel's fmix32 seeds
    (the RTL's, hashed_seeds) or seeds made from the pixel number itself (pixel for the
    shuffle, pixel + 2^31 for u0: where a weak hash shows); nested_uniform draws the pixel's
    trees from its own stream."""
    index = np.arange(n, dtype=np.uint64)
    if scramble == "nested_uniform":
        rng = np.random.default_rng([seed, pixel])
        return nested_uniform(model.sobol(nested_uniform(index, rng), 0), rng)
    if hashed_seeds:
        shuffle_seed, u0_seed, _ = (s[0] for s in model.pixel_seeds(np.array([pixel], np.uint64)))
    else:
        shuffle_seed, u0_seed = np.uint32(pixel), np.uint32((pixel + (1 << 31)) % (1 << 32))
    hash_function = HASHES[scramble]
    return hash_function(model.sobol(hash_function(index, shuffle_seed), 0), u0_seed)


def neighbour_correlation(scramble: str, pixels: int, n: int, seed: int,
                          hashed_seeds: bool) -> dict[str, float]:
    """The Pearson correlation of u0 between pixel p and p + 1 over their first n samples, for
    `pixels` neighbouring pairs from pixel 1 + 2 seed pixels: its mean, and the mean of its
    square against independence's 1 / n."""
    first = 1 + seed * 2 * pixels
    values = np.array([np.corrcoef(pixel_u0(scramble, n, p, hashed_seeds, seed),
                                   pixel_u0(scramble, n, p + 1, hashed_seeds, seed))[0, 1]
                       for p in range(first, first + pixels)])
    return {"mean": float(values.mean()), "mean_square": float(np.mean(values**2)),
            "independent_mean_square": 1.0 / n}


def l2_spread(scramble: str, n: int, randomisations: int, seed: int) -> dict[str, float]:
    """The squared L2-star discrepancy T^2 of n scrambled points over randomisations: mean,
    standard deviation, and their ratio."""
    values = []
    for r in range(randomisations):
        x, y = scrambled_net(SCRAMBLES[scramble], n, np.random.default_rng([seed, r]))
        values.append(discrepancy.l2_star(np.stack([_to_unit(x), _to_unit(y)], -1)) ** 2)
    t2 = np.array(values)
    return {"mean": float(t2.mean()), "std": float(t2.std(ddof=1)),
            "ratio": float(t2.std(ddof=1) / t2.mean())}


def worse_from(curve: RmseCurve, reference: RmseCurve, sigmas: float = 3.0) -> int | None:
    """The smallest N from which curve's RMSE stays above the reference's by more than sigmas
    combined standard errors at every larger N; None if it never does."""
    above = [c > r + sigmas * np.hypot(cs, rs) for c, r, cs, rs in
             zip(curve.rmse, reference.rmse, curve.rmse_se, reference.rmse_se, strict=True)]
    for k in range(len(above)):
        if all(above[k:]):
            return curve.counts[k]
    return None


@dataclass(frozen=True)
class Sizes:
    log2_max: int  # the RMSE curves to N = 2^log2_max
    randomisations: int
    net_m: int  # the (0,m,2)-net check up to 2^net_m points
    pixels: int  # neighbouring pairs for the correlation
    correlation_samples: int
    l2_points: int


FULL_SIZES = Sizes(log2_max=18, randomisations=64, net_m=16, pixels=512,
                   correlation_samples=1024, l2_points=1 << 12)
GATE_SIZES = Sizes(log2_max=14, randomisations=32, net_m=12, pixels=64,
                   correlation_samples=1024, l2_points=1 << 10)


def compare(sizes: Sizes, seed: int) -> dict:
    """Every measure of every scramble; "worse_from" says, per hash and integrand, from which
    N its RMSE stays above nested uniform scrambling's by 3 standard errors (None: never)."""
    curves = {(name, integrand): rmse_curve(name, integrand, sizes.log2_max,
                                            sizes.randomisations, seed)
              for name in SCRAMBLES for integrand in INTEGRANDS}
    worse = [{"scramble": name, "integrand": integrand,
              "worse_from_n": worse_from(curves[(name, integrand)],
                                         curves[("nested_uniform", integrand)])}
             for name in HASHES for integrand in INTEGRANDS]
    rows = []
    for name in SCRAMBLES:
        hashed = neighbour_correlation(name, sizes.pixels, sizes.correlation_samples, seed, True)
        raw = neighbour_correlation(name, sizes.pixels, sizes.correlation_samples, seed, False)
        spread = l2_spread(name, sizes.l2_points, sizes.randomisations, seed)
        rows.append({"scramble": name,
                     **{f"slope {integrand}": curves[(name, integrand)].slope
                        for integrand in INTEGRANDS},
                     "net violations": net_violation_count(name, sizes.net_m, seed),
                     "neighbour corr^2 (fmix32 seeds)": hashed["mean_square"],
                     "neighbour corr^2 (raw seeds)": raw["mean_square"],
                     "T^2 mean": spread["mean"], "T^2 std / mean": spread["ratio"]})
    return {"sizes": sizes.__dict__, "seed": seed, "rows": rows, "worse": worse,
            "curves": [c.__dict__ for c in curves.values()],
            "independent_corr_square": 1.0 / sizes.correlation_samples}
