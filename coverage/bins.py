"""The u bins both coverage models count (the environment's, coverage/sampler_coverage.py, and
the profiled designs', coverage/profile_coverage.py), and the batch counting of labels into
cocotb-coverage items. Importing it declares no cover point.
"""

from __future__ import annotations

from collections import Counter

import numpy as np

U_UNIFORM = [f"[{k}/16,{k + 1}/16)" for k in range(16)]
# (label, low, high) on u in [0, 1), as u32 bounds
U_BOUNDARY = [
    ("[0,2^-20)", 0, 1 << 12),
    ("[0.5-2^-10,0.5)", (1 << 31) - (1 << 22), 1 << 31),
    ("[0.5,0.51)", 1 << 31, int(0.51 * 2**32)),
    ("[0.51,0.52)", int(0.51 * 2**32), int(0.52 * 2**32)),
    ("[1-2^-20,1)", (1 << 32) - (1 << 12), 1 << 32),
]


def u_labels(u: np.ndarray) -> tuple[list[str], list[str | None]]:
    u = np.asarray(u, dtype=np.uint64)
    uniform = [U_UNIFORM[k] for k in (u >> np.uint64(28)).tolist()]
    boundary: list[str | None] = [None] * len(u)
    for label, low, high in U_BOUNDARY:
        for i in np.nonzero((u >= low) & (u < high))[0].tolist():
            boundary[i] = label
    return uniform, boundary


def add_hits(item, labels) -> None:
    """Add one hit per label (None: no bin) to a cocotb-coverage item, then update its coverage
    and its parents' once, as the library's own sampling would over the same labels. It works on
    the item's bin map (_hits) and coverage update, as the library's merge_coverage does."""
    before = item.coverage
    counts = Counter(labels)
    for bin_ in item._hits:
        item._hits[bin_] += counts.get(bin_, 0)
    item._parent._update_coverage(item.coverage - before)
