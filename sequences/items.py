"""The request item: a run of consecutive requests, their field values (integers in the DUT's
formats) and the (tdata, tuser, tlast) words they pack to on the DUT's s_axis port, by the port
level's description (sampler_uvm.dut.ports)."""

from __future__ import annotations

import numpy as np
from pyuvm import uvm_sequence_item

from sampler_uvm.dut.layout import expanded
from sampler_uvm.dut.ports import PortLevel

# requests per item: pyuvm's sequencer handshake (start_item, finish_item, item_done and the
# sequence's three resumes) cost the environment a third of its time with one item per request
BURST_REQUESTS = 64


class RequestBurst(uvm_sequence_item):
    """Consecutive requests, offered one beat each (one beat per lane count on a lanes top) and
    finished (item_done) at the last beat's handshake. fields holds each field's values by
    request (u32 for indices and u, Q1.31 for alpha and the view vector), beats each beat's
    (tdata, tuser, tlast)."""

    def __init__(self, name: str, fields: dict[str, list[int]],
                 beats: list[tuple[int, int, int]]):
        super().__init__(name)
        self.fields = fields
        self.beats = beats

    @property
    def requests(self) -> int:
        return len(next(iter(self.fields.values())))

    def request(self, index: int) -> dict[str, int]:
        """The field values of the burst's request number index."""
        return {name: values[index] for name, values in self.fields.items()}

    def __str__(self) -> str:
        return f"{self.get_name()}: {self.requests} requests, the first " + " ".join(
            f"{k}={v}" for k, v in self.request(0).items())


def bursts_from_arrays(arrays: dict[str, np.ndarray], level: PortLevel, first_tag: int = 0,
                       last: np.ndarray | None = None,
                       size: int = BURST_REQUESTS) -> list[RequestBurst]:
    """RequestBursts of up to size requests from the column arrays of sequences.stimulus
    (missing fields are 0); the tag (echoed by the GGX block) is the request's number. On a
    lanes top every beat is full: the last request is repeated until the lanes are filled (a
    real request, checked as the others are), and a burst holds whole beats."""
    lanes = level.lanes
    n = len(arrays["alpha"])
    columns = {**arrays, "tag": np.arange(first_tag, first_tag + n, dtype=np.int64),
               "last": np.zeros(n, dtype=bool) if last is None else last}
    columns = level.request_beats.filled(expanded(columns))
    n = len(columns["alpha"])
    words = level.request_beats.pack(columns)
    values = {name: np.asarray(columns[name]).tolist() for name in level.request.names}
    beats = list(zip(words["tdata"], words["tuser"], words["tlast"], strict=True))
    size -= size % lanes
    return [RequestBurst(f"requests #{first_tag + start}..{first_tag + min(start + size, n) - 1}",
                         {name: column[start:start + size] for name, column in values.items()},
                         beats[start // lanes:(start + size) // lanes])
            for start in range(0, n, size)]
