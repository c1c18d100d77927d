"""Functional coverage of a profiled design's runs in cocotb-coverage's database: each u role's
hits of the environment's u bins (sixteen uniform ones, and the boundary: below 2^-20, either
side of 1/2, [0.5, 0.51), [0.51, 0.52), the last 2^-20), and beside each point the hits whose
response failed its check, under profiles.<profile>.<simulator>.<role>. One profile_run writes
one database for all its profiles (export), the shape the environment's regression writes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from cocotb_coverage.coverage import CoverPoint, coverage_db

from sampler_uvm.coverage.bins import U_BOUNDARY, U_UNIFORM, add_hits, u_labels

BOUNDARY_LABELS = [label for label, _, _ in U_BOUNDARY]
ROOT = "profiles"


def _point(name: str, bins: list[str]) -> CoverPoint:
    """The cover point of that name (cocotb-coverage keeps one per name)."""
    return CoverPoint(name, bins=bins)


def record(profile: str, simulator: str, role: str, u32: np.ndarray,
           failed: np.ndarray) -> dict[str, str]:
    """Count one run's u values (u32 codes) of one role and the failed ones among them; the
    boundary bins as 'hits (failed)', '0' for a bin never hit."""
    uniform, boundary = u_labels(u32)
    base = f"{ROOT}.{profile}.{simulator}.{role}"
    failed_rows = np.nonzero(failed)[0].tolist()
    add_hits(_point(f"{base}.uniform", U_UNIFORM), uniform)
    add_hits(_point(f"{base}.boundary", BOUNDARY_LABELS), boundary)
    add_hits(_point(f"{base}.boundary_failed", BOUNDARY_LABELS),
             [boundary[i] for i in failed_rows])
    hits = {label: boundary.count(label) for label in BOUNDARY_LABELS}
    failures = {label: sum(boundary[i] == label for i in failed_rows) for label in BOUNDARY_LABELS}
    return {label: f"{hits[label]} ({failures[label]} failed)" if hits[label] else "0"
            for label in BOUNDARY_LABELS}


def export(folder: Path) -> tuple[Path, Path]:
    """The database of every profile recorded in this process, as YAML and XML."""
    folder.mkdir(parents=True, exist_ok=True)
    yaml_file, xml_file = folder / "coverage.yml", folder / "coverage.xml"
    coverage_db.export_to_yaml(str(yaml_file))
    coverage_db.export_to_xml(str(xml_file))
    return yaml_file, xml_file
