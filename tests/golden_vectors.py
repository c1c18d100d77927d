"""The golden vectors of ALGORITHMS.md, kept in tests/data/ so that a clone of the repository
alone passes; tests/test_golden_vectors.py checks the copy against ../shared where it exists."""

from __future__ import annotations

import json
from pathlib import Path

COPY = Path(__file__).resolve().parent / "data" / "golden_vectors.json"
SHARED = Path(__file__).resolve().parents[2] / "shared" / "reference" / "golden_vectors.json"


def load() -> dict:
    return json.loads(COPY.read_text())
