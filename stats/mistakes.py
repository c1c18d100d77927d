"""Deliberately wrong VNDF samplers: the known ways to get the sampler wrong, each a float64
variant of golden.vndf_caps with its signature. Every statistical test of the sampler's output
(chi-square, convergence, pulled-back discrepancy) proves that it rejects each of them.
"""

from __future__ import annotations

import numpy as np

from sampler_uvm.stats import golden


def alpha_times_1_02(u0, u1, alpha, wi) -> np.ndarray:
    """The roughness off by 2%."""
    return golden.vndf_caps(u0, u1, np.asarray(alpha) * 1.02, wi)


def no_stretch(u0, u1, alpha, wi) -> np.ndarray:
    """The view vector left unstretched: the cap is built around wi instead of the stretched
    view (caps given the view that stretches back to wi)."""
    alpha = np.asarray(alpha, dtype=np.float64)
    wi = np.asarray(wi, dtype=np.float64)
    unstretched = np.stack([wi[:, 0] / alpha, wi[:, 1] / alpha, wi[:, 2]], axis=-1)
    return golden.vndf_caps(u0, u1, alpha, unstretched / np.linalg.norm(unstretched, axis=-1,
                                                                         keepdims=True))


def no_unstretch(u0, u1, alpha, wi) -> np.ndarray:
    """The final unstretch left out: m = normalize(h) on the stretched hemisphere."""
    return golden.vndf_caps(u0, u1, 1.0, np.asarray(wi) * np.array([alpha, alpha, 1.0]))


def u_signed_read(u0, u1, alpha, wi) -> np.ndarray:
    """The paper's u > 0.51 failure: u1 >= 0.5 read as a signed Q1.31 value (u1 - 1)."""
    u1 = np.asarray(u1, dtype=np.float64)
    return golden.vndf_caps(u0, np.where(u1 >= 0.5, u1 - 1.0, u1), alpha, wi)


MISTAKES = {"alpha_times_1.02": alpha_times_1_02, "no_stretch": no_stretch,
            "no_unstretch": no_unstretch, "u_signed_read": u_signed_read}
