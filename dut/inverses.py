"""The scrambling chain's inverses: from a wanted scrambled point back to the sample index that
gives it (the u-targeted sequences and the coverage closure steer stimulus with them). Each
inverts one bijection of model.scrambled_sobol."""

from __future__ import annotations

import numpy as np

from sampler_uvm.dut import model


def sample_indices_for(u0=None, pixel_id=None, u1=None) -> np.ndarray:
    """sample_index giving the requested u0 (or u1) for each pixel: the inverse of each
    bijection of model.scrambled_sobol in turn."""
    seed_shuffle, seed_u0, seed_u1 = model.pixel_seeds(pixel_id)
    if u1 is None:
        shuffled = model.rev32(inverse_nested_uniform_scramble(u0, seed_u0))  # x0 = rev(i')
    else:
        x1 = inverse_nested_uniform_scramble(u1, seed_u1)
        # x1 = pascal_mod2(rev(i')), and the Pascal matrix mod 2 is its own inverse
        shuffled = model.rev32(model.pascal_mod2(x1))
    # u32 values in the uint64 the sequences' columns hold
    return inverse_nested_uniform_scramble(shuffled, seed_shuffle).astype(np.uint64)


def inverse_laine_karras(y, seed) -> np.ndarray:
    """Inverse of model.laine_karras. Each x ^= x * c (c even) fixes bit k from bits below k,
    so 32 rounds of x = y ^ (x * c) settle every bit from the bottom up."""
    x = np.asarray(y, dtype=np.uint64).astype(np.uint32)
    for constant in reversed(model.LAINE_KARRAS_CONSTANTS):
        target = x.copy()
        for _ in range(32):
            x = target ^ (x * np.uint32(constant))
    return x - np.asarray(seed, dtype=np.uint64).astype(np.uint32)


def inverse_nested_uniform_scramble(u, seed) -> np.ndarray:
    return model.rev32(inverse_laine_karras(model.rev32(u), seed))
