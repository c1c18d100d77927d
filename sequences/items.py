"""The request item: one request's fields and its beat on the DUT's s_axis port, packed by the
port level's description (sampler_uvm.dut.ports)."""

from __future__ import annotations

import numpy as np
from pyuvm import uvm_sequence_item

from sampler_uvm.dut.layout import expanded
from sampler_uvm.dut.ports import PortLevel


class RequestItem(uvm_sequence_item):
    """One request: its field values (integers in the DUT's formats: u32 for indices and u,
    Q1.31 for alpha and the view vector) and the (tdata, tuser, tlast) words they pack to."""

    def __init__(self, name: str, values: dict[str, int], words: tuple[int, int, int]):
        super().__init__(name)
        self.values = values
        self.words = words

    def __str__(self) -> str:
        return f"{self.get_name()}: " + " ".join(f"{k}={v}" for k, v in self.values.items())


def items_from_arrays(arrays: dict[str, np.ndarray], level: PortLevel, first_tag: int = 0,
                      last: np.ndarray | None = None) -> list[RequestItem]:
    """RequestItems from the column arrays of sequences.stimulus (missing fields are 0); the
    tag (echoed by the GGX block) is the item's number."""
    n = len(arrays["alpha"])
    columns = {**arrays, "tag": np.arange(first_tag, first_tag + n, dtype=np.int64),
               "last": np.zeros(n, dtype=bool) if last is None else last}
    port = level.request
    words = port.pack(columns)
    fields = expanded(columns)
    rows = zip(*(np.asarray(fields[name]).tolist() for name in port.names), strict=True)
    return [RequestItem(f"request #{first_tag + i}", dict(zip(port.names, row, strict=True)),
                        (data, user, tlast))
            for i, (row, data, user, tlast) in enumerate(zip(
                rows, words["tdata"], words["tuser"], words["tlast"], strict=True))]
