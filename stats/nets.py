"""Exact (0,m,2)-net check (ALGORITHMS.md section 1): for every split a + b = m, the 2^m cells
(x >> (32 - a), y >> (32 - b)) of each aligned block of 2^m consecutive points are all
distinct. Points are u32 pairs in sample order; every block of the array is checked at once
with one bincount over (block, cell) keys, so m up to 20 over 2^20 points takes about a second.
"""

from __future__ import annotations

import numpy as np


def net_violations(x_u32, y_u32, m_max: int) -> list[tuple[int, int, int]]:
    """(m, a, first offending block) for every m <= m_max and split a + b = m at which some
    aligned block of 2^m points is not a (0,m,2)-net; empty when all are."""
    x = np.asarray(x_u32, dtype=np.uint64)
    y = np.asarray(y_u32, dtype=np.uint64)
    n = len(x)
    if n & (n - 1) or n < (1 << m_max):
        raise ValueError(f"need a power-of-two number of points >= 2^{m_max}, got {n}")
    bits = n.bit_length() - 1
    block_of_point = np.arange(n, dtype=np.uint64)
    violations = []
    for m in range(m_max + 1):
        block = block_of_point >> np.uint64(m)
        for a in range(m + 1):
            b = m - a
            cell = (x >> np.uint64(32 - a)) << np.uint64(b) | (y >> np.uint64(32 - b))
            counts = np.bincount((block << np.uint64(m) | cell).astype(np.int64),
                                 minlength=1 << bits)
            if counts.max() > 1:
                first = int(np.argmax(counts > 1)) >> m
                violations.append((m, a, first))
    return violations
