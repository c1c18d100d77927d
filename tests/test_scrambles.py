"""The scrambles compared (stats/scrambles.py): every one keeps the (0,m,2)-net property and
converges on smooth integrands at Owen's rate, the slope check rejects a scramble that is not
nested (a random digital shift: N^-1), and `nox -s stability` records the full comparison."""

from __future__ import annotations

import numpy as np
import pytest

from sampler_uvm.stats import scrambles

# Owen 1997: N^-1.5 for smooth integrands; at the gate's 2^14 points and 32 randomisations the
# three measure -1.38 to -1.51, a digital shift -1.0
SLOPE_LIMIT = -1.25


def test_scrambles_keep_the_net_and_converge_like_owen(sampler_seed, record):
    result = scrambles.compare(scrambles.GATE_SIZES, sampler_seed)
    record("scrambles_gate", **result)
    repro = f"python -m pytest tests/test_scrambles.py --sampler-seed {sampler_seed}"
    for row in result["rows"]:
        assert row["net violations"] == 0, (row, repro)
        for integrand in scrambles.INTEGRANDS:
            assert row[f"slope {integrand}"] < SLOPE_LIMIT, (
                f"{row['scramble']}: RMSE slope on {integrand} expected below {SLOPE_LIMIT}, got "
                f"{row[f'slope {integrand}']:.3f}; reproduce: {repro}")


def test_the_slope_check_rejects_a_digital_shift(sampler_seed):
    def digital_shift(x, rng):
        return np.asarray(x, dtype=np.uint64).astype(np.uint32) ^ np.uint32(
            rng.integers(0, 1 << 32))

    sizes = scrambles.GATE_SIZES
    curve = scrambles.rmse_curve("digital_shift", "exp(x y)", sizes.log2_max,
                                 sizes.randomisations, sampler_seed,
                                 scramble_function=digital_shift)
    assert curve.slope > SLOPE_LIMIT, curve.slope


@pytest.mark.slow
def test_full_scramble_comparison(sampler_seed, record):
    """nox -s stability: N to 2^18 over 64 randomisations, recorded for the report."""
    result = scrambles.compare(scrambles.FULL_SIZES, sampler_seed)
    record("scrambles_full", **result)
    for row in result["rows"]:
        print(row)
    print(result["worse"])
    assert all(row["net violations"] == 0 for row in result["rows"]), result["rows"]
