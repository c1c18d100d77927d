"""The request item and its packing onto the DUT's AXI-Stream ports.

Top level (axis_vndf_sampler): tdata = {pixel_id, sample_index}, tuser = {wi_z, wi_y, wi_x,
alpha}. Block level (axis_ggx_vndf): tdata = {u1, u0}, tuser = {tag, wi_z, wi_y, wi_x, alpha},
where the 64-bit tag is the item's number, echoed in m_axis_tuser.
"""

from __future__ import annotations

import numpy as np
from pyuvm import uvm_sequence_item

_MASK32 = (1 << 32) - 1


class RequestItem(uvm_sequence_item):
    """One request. Integers in the DUT's formats: u32 for indices and u, Q1.31 for alpha and
    the view vector (a 3-tuple)."""

    def __init__(self, name: str = "request", *, sample_index: int = 0, pixel_id: int = 0,
                 u0: int = 0, u1: int = 0, alpha: int = 0, wi: tuple[int, int, int] = (0, 0, 0),
                 last: bool = False, tag: int = 0):
        super().__init__(name)
        self.sample_index = sample_index
        self.pixel_id = pixel_id
        self.u0 = u0
        self.u1 = u1
        self.alpha = alpha
        self.wi = wi
        self.last = last
        self.tag = tag

    def beat(self, level: str) -> tuple[int, int, int]:
        """(tdata, tuser, tlast) of this request at the given level."""
        user = (self.alpha & _MASK32 | (self.wi[0] & _MASK32) << 32
                | (self.wi[1] & _MASK32) << 64 | (self.wi[2] & _MASK32) << 96)
        if level == "top":
            return self.pixel_id << 32 | self.sample_index, user, int(self.last)
        return self.u1 << 32 | self.u0, user | self.tag << 128, int(self.last)

    def __str__(self) -> str:
        return (f"request #{self.tag}: sample_index={self.sample_index} "
                f"pixel_id={self.pixel_id} u0={self.u0} u1={self.u1} alpha={self.alpha} "
                f"wi={list(self.wi)} last={int(self.last)}")


def items_from_arrays(arrays: dict[str, np.ndarray], first_tag: int = 0,
                      last: np.ndarray | None = None) -> list[RequestItem]:
    """RequestItems from the column arrays of sequences.stimulus (missing columns are 0)."""
    n = len(arrays["alpha"])
    zeros = np.zeros(n, dtype=np.int64)
    columns = {k: arrays.get(k, zeros).tolist() for k in ("sample_index", "pixel_id", "u0", "u1",
                                                           "alpha")}
    wi = np.asarray(arrays["wi"], dtype=np.int64).tolist()
    last_list = (np.zeros(n, dtype=bool) if last is None else last).tolist()
    return [RequestItem(sample_index=columns["sample_index"][i], pixel_id=columns["pixel_id"][i],
                        u0=columns["u0"][i], u1=columns["u1"][i], alpha=columns["alpha"][i],
                        wi=tuple(wi[i]), last=last_list[i], tag=first_tag + i)
            for i in range(n)]
