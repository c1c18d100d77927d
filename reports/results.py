"""Results the tests record for the report: one JSON file per result under build/results/, and
pytest.json with the outcome of every test of the last pytest run. The report renders these
files, so the figures and p-values a reviewer reads are the ones the tests asserted on, from the
same run and seed.

    write(name, data)   # from a test, through the record fixture of tests/conftest.py
    read(name)          # from the report: the data, or None if no test recorded it
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from sampler_uvm.flow import toolchain

OUTCOMES = "pytest"  # the file with the outcome of every test of the last pytest run
results_dir = toolchain.results_dir


def _plain(value: Any) -> Any:
    """JSON-ready: numpy arrays and scalars as lists and Python numbers."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    return value


def write(name: str, data: dict[str, Any]) -> Path:
    path = results_dir() / f"{name}.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(_plain(data)))
    return path


def read(name: str) -> dict[str, Any] | None:
    path = results_dir() / f"{name}.json"
    if not path.exists():
        return None
    data: dict[str, Any] = json.loads(path.read_text())
    return data
