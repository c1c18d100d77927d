"""(0,m,2)-nets of the RTL's own scrambled Sobol points (read from the RTL through the batch
runner's u probe), per pixel, every aligned block, m <= 20; and proof the check rejects."""

from __future__ import annotations

import numpy as np
import pytest

from sampler_uvm.dut import model
from sampler_uvm.flow import batch
from sampler_uvm.stats.nets import net_violations

M_MAX = 20
PIXELS = (0, 1, 0xFFFFFFFF)


@pytest.mark.rtl
def test_rtl_points_are_nets_per_pixel(figures):
    n = 1 << M_MAX
    index = np.tile(np.arange(n, dtype=np.uint64), len(PIXELS))
    pixel = np.repeat(np.array(PIXELS, dtype=np.uint64), n)
    u0, u1 = batch.run_batch_u(index, pixel)
    expected = model.scrambled_sobol(index, pixel)
    assert np.array_equal(u0, expected[0]) and np.array_equal(u1, expected[1])
    for k, p in enumerate(PIXELS):
        rows = slice(k * n, (k + 1) * n)
        assert net_violations(u0[rows], u1[rows], M_MAX) == [], f"pixel {p}"
    figures.append(f"nets: RTL points of pixels {list(PIXELS)}: every aligned block of 2^m, "
                   f"m = 0..{M_MAX}, every split, is a (0,m,2)-net")


@pytest.mark.parametrize("broken", ["equal_dimensions", "pseudo_random", "unnested_xor"])
def test_net_check_rejects(broken):
    n = 1 << 12
    index = np.arange(n, dtype=np.uint64)
    u0, u1 = model.scrambled_sobol(index, np.zeros(n, dtype=np.uint64))
    rng = np.random.default_rng(1)
    if broken == "equal_dimensions":
        u1 = u0
    elif broken == "pseudo_random":
        u0, u1 = (rng.integers(0, 1 << 32, n, dtype=np.uint64) for _ in range(2))
    else:  # a per-sample XOR of the low digits: not an Owen (nested) scramble
        u1 = u1 ^ rng.integers(0, 1 << 24, n, dtype=np.uint64).astype(np.uint32)
    assert net_violations(u0, u1, 12) != []
