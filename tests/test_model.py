"""The bit-exact model against the reference vectors, scipy, and the properties the sampler's
mathematics promises (ALGORITHMS.md sections 1 and 2)."""

from __future__ import annotations

import re
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.stats import qmc

from sampler_uvm.dut import fixed_point, model
from sampler_uvm.flow import toolchain
from sampler_uvm.sequences import stimulus
from sampler_uvm.stats import golden
from sampler_uvm.tests import golden_vectors


@pytest.fixture(scope="module")
def vectors() -> dict:
    return golden_vectors.load()


def test_sobol_natural_order_matches_reference(vectors):
    rows = vectors["sobol_natural"]
    index = np.array([r["index"] for r in rows], dtype=np.uint64)
    assert model.sobol(index, 0).tolist() == [r["dim0"] for r in rows]
    assert model.sobol(index, 1).tolist() == [r["dim1"] for r in rows]


def test_sobol_gray_matches_reference(vectors):
    assert model.sobol_gray(np.arange(8)).tolist() == vectors["sobol_gray_first8"]


def test_sobol_gray_matches_scipy():
    """scipy's unscrambled Sobol is Gray-code order, the order of the paper's recurrence."""
    n = 1 << 14
    points = qmc.Sobol(d=2, scramble=False, bits=32).random(n)
    expected = np.rint(points * 2.0**32).astype(np.uint64)
    np.testing.assert_array_equal(model.sobol_gray(np.arange(n)), expected)


def test_natural_and_gray_order_give_the_same_power_of_two_sets():
    n = 1 << 12
    natural = np.stack([model.sobol(np.arange(n), 0), model.sobol(np.arange(n), 1)], -1)
    gray = model.sobol_gray(np.arange(n))
    assert not np.array_equal(natural, gray)
    assert set(map(tuple, natural.tolist())) == set(map(tuple, gray.tolist()))


def test_laine_karras_and_scramble_match_reference(vectors):
    for row in vectors["laine_karras"]:
        assert model.laine_karras([row["x"]], [row["seed"]])[0] == row["lk"]
        assert model.nested_uniform_scramble([row["x"]], [row["seed"]])[0] == \
            row["nested_uniform_scramble"]


def test_fmix32_matches_reference(vectors):
    rows = vectors["fmix32"]
    assert model.fmix32([r["x"] for r in rows]).tolist() == [r["fmix32"] for r in rows]


def _is_02m_net(x: np.ndarray, y: np.ndarray, m: int) -> list[int]:
    """Splits a + b = m whose 2^m cells are not each hit once (empty list: a (0,m,2)-net)."""
    x = x.astype(np.uint64)
    y = y.astype(np.uint64)
    bad = []
    for a in range(m + 1):
        b = m - a
        cells = (x >> np.uint64(32 - a)) << np.uint64(b) | (y >> np.uint64(32 - b))
        if len(np.unique(cells)) != 1 << m:
            bad.append(a)
    return bad


@pytest.mark.parametrize("m", range(0, 17))
def test_raw_sobol_is_02m_net(m):
    for block in (0, 1, 5):
        index = np.arange(block << m, (block + 1) << m, dtype=np.uint64)
        assert _is_02m_net(model.sobol(index, 0), model.sobol(index, 1), m) == [], (m, block)


@pytest.mark.parametrize("m", range(0, 17))
def test_scrambled_sobol_is_02m_net_per_pixel(m):
    """Burley's shuffle maps {0 .. 2^m - 1} to one aligned block, and the per-dimension
    scramble is an Owen scramble, so each pixel's first 2^m samples stay a (0,m,2)-net."""
    index = np.arange(1 << m, dtype=np.uint64)
    for pixel in (0, 1, 12345, 0xFFFFFFFF):
        u0, u1 = model.scrambled_sobol(index, np.full(len(index), pixel, dtype=np.uint64))
        assert _is_02m_net(u0, u1, m) == [], (m, pixel)


def test_laine_karras_digit_property():
    """Flipping input bit j (reversed domain) never changes an output bit below j and always
    flips bit j: the lower-triangular structure that makes the hash an Owen scramble."""
    rng = np.random.default_rng(7)
    x = rng.integers(0, 1 << 32, 4096, dtype=np.uint64)
    seed = rng.integers(0, 1 << 32, 4096, dtype=np.uint64)
    base = model.laine_karras(x, seed)
    for j in range(32):
        flipped = model.laine_karras(x ^ np.uint64(1 << j), seed)
        change = (base ^ flipped).astype(np.uint64)
        below = np.uint64((1 << j) - 1)
        assert not np.any(change & below), j
        assert np.all(change >> np.uint64(j) & np.uint64(1)), j


def test_u0_u1_uncorrelated_across_pixels():
    """Per-dimension seeds are independent hashes: no u0 == u1 coincidences (Burley's
    hash_combine(0, 0/1) gives 20 in the first 1024 points of pixel 0) and no correlation."""
    n = 1 << 10
    index = np.tile(np.arange(n, dtype=np.uint64), 256)
    pixel = np.repeat(np.arange(256, dtype=np.uint64), n)
    u0, u1 = model.scrambled_sobol(index, pixel)
    assert int(np.sum(u0[:n] == u1[:n])) == 0
    a, b = fixed_point.from_u32(u0), fixed_point.from_u32(u1)
    limit = 4.0 / np.sqrt(len(a))  # four standard errors of a correlation of independent data
    assert abs(np.corrcoef(a, b)[0, 1]) < limit
    per_pixel = np.array([np.corrcoef(a[k * n:(k + 1) * n], b[k * n:(k + 1) * n])[0, 1]
                          for k in range(256)])
    assert abs(per_pixel.mean()) < 4.0 / np.sqrt(256 * n)
    # neighbouring pixels' u0 at the same sample index are unrelated too
    neighbours = np.corrcoef(a[:-n], a[n:])[0, 1]
    assert abs(neighbours) < limit


def test_constants_header_matches_model():
    text = (toolchain.RTL_DIR / model.CONSTANTS_HEADER).read_text()
    defines = {name: int(value.replace("_", ""), 16) for name, value in
               re.findall(r"`define (\w+) 32'h([0-9A-Fa-f_]+)", text)}
    assert [defines[f"LAINE_KARRAS_C{k}"] for k in range(4)] == list(model.LAINE_KARRAS_CONSTANTS)
    assert [defines["FMIX32_C0"], defines["FMIX32_C1"]] == list(model.FMIX32_CONSTANTS)
    assert defines["SEED_OFFSET_SHUFFLE"] == model.SEED_OFFSET_SHUFFLE
    assert defines["SEED_OFFSET_U0"] == model.SEED_OFFSET_U0
    assert defines["SEED_OFFSET_U1"] == model.SEED_OFFSET_U1
    assert defines["Q31_ONE"] == model.Q31_ONE


def test_golden_caps_matches_reference_vectors(vectors):
    for row in vectors["vndf_spherical_caps"]:
        wi = fixed_point.from_q31(np.array([row["wi_q31"]]))
        alpha = fixed_point.from_q31(row["alpha_q31"])
        m = golden.vndf_caps(fixed_point.from_u32([row["u0_u32"]]),
                             fixed_point.from_u32([row["u1_u32"]]), alpha, wi)
        np.testing.assert_allclose(m[0], row["m"], atol=1e-12)
        np.testing.assert_allclose(golden.vndf_pdf(m, alpha, wi)[0], row["vndf_pdf"], rtol=1e-12)


def test_sample_error_requests_answer_unit_z():
    """alpha <= 0, |wi| < 0.5, and a grazing view whose stretch rounds to zero (alpha 2^-31
    times 0.375: below half an LSB) are errors; a view exactly along -z is not."""
    alpha = np.array([0, -5, 1 << 30, 1 << 30, 1 << 30, 1], dtype=np.int64)
    wi = np.array([[0, 0, model.Q31_ONE], [0, 0, model.Q31_ONE], [0, 0, 0],
                   [0, int(0.3 * 2**31), 0], [0, 0, -model.Q31_ONE], [3 << 28, 3 << 28, 0]])
    m, error = model.sample(np.arange(6), np.zeros(6), alpha, wi)
    assert error.tolist() == [True, True, True, True, False, True]
    assert np.all(m[error] == model.UNIT_Z_Q31)


def test_sobol_equals_xor_of_direction_numbers():
    """Eq. 2 of the paper literally, over random indices, for both dimensions."""
    index = np.random.default_rng(3).integers(0, 1 << 32, 1 << 14, dtype=np.uint64)
    for dim in (0, 1):
        expected = np.zeros(len(index), dtype=np.uint64)
        for k, direction in enumerate(model.SOBOL_DIRECTIONS[dim]):
            expected ^= np.where(index >> np.uint64(k) & np.uint64(1), np.uint64(direction), 0)
        np.testing.assert_array_equal(model.sobol(index, dim), expected)


def test_scrambled_sobol_equals_burley_composition():
    """The shortcut in scrambled_sobol equals i' = nus(i, s), u_d = nus(sobol(i', d), s_d)."""
    rng = np.random.default_rng(4)
    index = rng.integers(0, 1 << 32, 1 << 14, dtype=np.uint64)
    pixel = rng.integers(0, 1 << 32, 1 << 14, dtype=np.uint64)
    seed_shuffle, seed_u0, seed_u1 = model.pixel_seeds(pixel)
    shuffled = model.nested_uniform_scramble(index, seed_shuffle)
    u0, u1 = model.scrambled_sobol(index, pixel)
    np.testing.assert_array_equal(u0, model.nested_uniform_scramble(model.sobol(shuffled, 0),
                                                                    seed_u0))
    np.testing.assert_array_equal(u1, model.nested_uniform_scramble(model.sobol(shuffled, 1),
                                                                    seed_u1))


def test_bit_length_exact_near_powers_of_two():
    powers = np.uint64(1) << np.arange(64, dtype=np.uint64)
    values = np.concatenate([powers, powers - np.uint64(1), np.array([0], dtype=np.uint64)])
    expected = [int(v).bit_length() for v in values]
    assert model.bit_length(values).tolist() == expected


def test_the_inverses_give_the_sample_index_of_a_wanted_point():
    """dut.inverses steers stimulus: the index it returns for a wanted u0 (or u1) at a pixel is
    the one whose scrambled point is that u, bit for bit."""
    from sampler_uvm.dut.inverses import sample_indices_for

    rng = np.random.default_rng(5)
    pixel = rng.integers(0, 1 << 32, 2000, dtype=np.uint64)
    wanted = rng.integers(0, 1 << 32, 2000, dtype=np.uint64)
    for axis in (0, 1):
        index = sample_indices_for(pixel_id=pixel, **{f"u{axis}": wanted})
        got = np.asarray(model.scrambled_sobol(index, pixel)[axis], dtype=np.uint64)
        wrong = np.flatnonzero(got != wanted)
        assert not len(wrong), (f"u{axis}: {len(wrong)} of 2000 indices give another point, "
                                f"first pixel {pixel[wrong[0]]}: wanted {wanted[wrong[0]]}, "
                                f"got {got[wrong[0]]}")


def test_the_visible_guard_answers_the_normal_where_the_datapath_falls_behind_the_view():
    """The stimulus's cases behind the view: without the guard each m is behind the view's
    terminator (wi . m < 0, exactly), with it each answer is the normal."""
    rows = len(stimulus.BEHIND_VIEW_U)
    u0, u1 = (np.array(column, dtype=np.uint64) for column in zip(*stimulus.BEHIND_VIEW_U,
                                                                   strict=True))
    alpha = np.full(rows, stimulus.BEHIND_VIEW_ALPHA)
    wi = np.tile(np.array(stimulus.BEHIND_VIEW_WI, dtype=np.int64), (rows, 1))
    m = model.ggx_vndf(u0, u1, alpha, wi, model.PAPER_CONFIG).astype(np.int64)
    assert ((m * wi).sum(axis=1) < 0).all(), "the cases no longer fall behind the view"
    guarded = model.ggx_vndf(u0, u1, alpha, wi, replace(model.PAPER_CONFIG, visible_guard=True))
    assert (guarded == model.UNIT_Z_Q31).all(), guarded.tolist()


@settings(max_examples=2000, deadline=None)
@given(st.lists(st.one_of(st.just(-(1 << 24)), st.integers(-(1 << 24), -1)), min_size=3,
                max_size=3),
       st.lists(st.integers(-4, 4), min_size=2, max_size=2))
def test_the_visible_guards_bound_proves_the_dot_product_positive(m_floors, view_floors):
    """At the bound itself (the floors' dot product the smallest sum at or above GUARD_BOUND)
    and with every remainder where it lowers wi . m most, wi . m > 0 exactly, for any Q1.31
    words (not only unit vectors)."""
    a = m_floors
    reach = model.GUARD_BOUND - a[0] * view_floors[0] - a[1] * view_floors[1]
    last = reach // a[2]  # a[2] < 0: the largest b with a[2] b >= reach, the smallest product
    b = [*view_floors, last]
    if not -(1 << 17) <= last < (1 << 17):
        return
    m = np.array([[(x << model.GUARD_M_DROP) + ((1 << model.GUARD_M_DROP) - 1 if y < 0 else 0)
                   for x, y in zip(a, b, strict=True)]])
    wi = np.array([[(y << model.GUARD_VIEW_DROP) + ((1 << model.GUARD_VIEW_DROP) - 1)
                    for y in b]])
    assert model.visible_proven(m, wi)[0], (a, b)
    assert sum(int(x) * int(y) for x, y in zip(m[0], wi[0], strict=True)) > 0, (a, b)
