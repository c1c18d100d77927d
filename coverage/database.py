"""Coverage databases of several runs summed into one (cocotb-coverage's merge), the one place
the regression, the gate, nox -s coverage and the report merge them."""

from __future__ import annotations

from pathlib import Path

import yaml
from cocotb_coverage.coverage import merge_coverage


def merge(files: list[str], merged: Path) -> dict:
    """Sum the hits of the given YAML databases into merged and return it."""
    if not files:
        raise ValueError("no coverage databases to merge")
    merged.parent.mkdir(parents=True, exist_ok=True)
    if len(files) == 1:
        merged.write_text(Path(files[0]).read_text())
    else:
        merge_coverage(lambda *_: None, str(merged), *files)
    database: dict = yaml.safe_load(merged.read_text())
    return database
