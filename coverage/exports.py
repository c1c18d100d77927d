"""The merged functional coverage in the formats other tools read: UCIS XML (Accellera's
interchange format, each bin with its goal and, where the bin is a range of a request field, that
range), Cobertura XML and LCOV (CI's coverage views). pyucis writes all three from one UCIS
database built here from the cover points (coverage/points.py) and a cocotb-coverage database;
pyucis reads the UCIS file back.

    python -m sampler_uvm.coverage.exports build/env/coverage/merged.yml --out DIR

The UCIS tree: one instance (the sampler), one covergroup per top-level name ("sampler"), a
coverpoint per point ("u0.uniform") and a cross per cross, its crossed points named.
"""

from __future__ import annotations

import argparse
import io
import math
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml
from lxml import etree
from ucis import UCIS_INST_ONCE, UCIS_INSTANCE, UCIS_OTHER
from ucis.cover_type_t import CoverTypeT
from ucis.formatters.format_cobertura import CoberturaFormatter
from ucis.formatters.format_lcov import LcovFormatter
from ucis.mem.mem_factory import MemFactory
from ucis.scope_type_t import ScopeTypeT
from ucis.source_t import SourceT
from ucis.xml.xml_reader import XmlReader
from ucis.xml.xml_writer import XmlWriter

from sampler_uvm.coverage.points import ALL_POINTS, ALPHA_EDGES, AlphaBin, Bin, Point, UBin
from sampler_uvm.dut import model

INSTANCE = "sampler"
FORMATS = {"ucis": "coverage.ucis.xml", "cobertura": "coverage.cobertura.xml",
           "lcov": "coverage.info"}


def field_range(bin_: Bin) -> tuple[int, int] | None:
    """The closed range of request-field codes a bin covers, where it is one: u0/u1 as u32;
    alpha as its signed Q1.31 code, bin k holding ALPHA_EDGES[k-1] < alpha <= ALPHA_EDGES[k]
    as coverage/sampler_coverage.py labels it (the first bin down to the field's least code,
    the last up to 1 - 2^-31)."""
    if isinstance(bin_, UBin):
        return bin_.low, bin_.high - 1
    if isinstance(bin_, AlphaBin):
        k = ALL_POINTS["sampler.alpha"].bins.index(bin_)
        edges = [code * 2**31 for code in ALPHA_EDGES]
        low = math.floor(edges[k - 1]) + 1 if k > 0 else -(1 << 31)
        high = math.floor(edges[k]) if k < len(edges) else model.Q31_ONE
        return low, high
    return None


def _hits(entry: Any) -> dict[str, int]:
    """A point's hits by label text, from the YAML export (a dict) or a live coverage_db item."""
    hits = entry["bins:_hits"] if isinstance(entry, dict) else entry.detailed_coverage
    return {str(label): int(count) for label, count in hits.items()}


def _split(point: Point) -> tuple[str, str]:
    group, _, name = point.name.partition(".")
    return group, name


def ucis_database(database: Mapping[str, Any]):
    """A pyucis in-memory database of every cover point's bins and hits (a bin the database
    lacks counts 0), each bin's goal as its at_least."""
    db = MemFactory.create()
    du = db.createScope(INSTANCE, None, 1, SourceT.NONE, ScopeTypeT.DU_MODULE, UCIS_INST_ONCE)
    instance = db.createInstance(INSTANCE, None, 1, SourceT.NONE, UCIS_INSTANCE, du,
                                 UCIS_INST_ONCE)
    groups: dict[str, Any] = {}
    coverpoints: dict[str, Any] = {}
    for point in sorted(ALL_POINTS.values(), key=lambda p: bool(p.crossed)):
        group_name, name = _split(point)
        if group_name not in groups:
            groups[group_name] = instance.createCovergroup(group_name, None, 1, UCIS_OTHER)
        group = groups[group_name]
        if point.crossed:
            scope = group.createCross(name, None, 1, UCIS_OTHER,
                                      [coverpoints[p] for p in point.crossed])
        else:
            scope = coverpoints[point.name] = group.createCoverpoint(name, None, 1, UCIS_OTHER)
        scope.setAtLeast(point.goal)
        hits = _hits(database[point.name]) if point.name in database else {}
        for bin_, label in zip(point.bins, point.labels, strict=True):
            scope.createBin(str(label), None, point.goal, hits.get(str(label), 0),
                            str(field_range(bin_) or ""))
    return db


def ucis_xml(db) -> str:
    """The UCIS XML of ucis_database's database, each coverpoint bin's range element holding
    its field range (pyucis writes -1 for both ends: its database keeps no range)."""
    text = io.StringIO()
    XmlWriter().write(text, db)
    root = etree.fromstring(text.getvalue().encode())
    for group in root.iter("cgInstance"):
        for coverpoint in group.iter("coverpoint"):
            point = ALL_POINTS[f"{group.get('name')}.{coverpoint.get('name')}"]
            for element, bin_ in zip(coverpoint.iter("coverpointBin"), point.bins, strict=True):
                bounds = field_range(bin_)
                if bounds is not None:
                    element.find("range").set("from", str(bounds[0]))
                    element.find("range").set("to", str(bounds[1]))
    return etree.tostring(root, pretty_print=True, xml_declaration=True,
                          encoding="UTF-8").decode()


def read_ucis(path: Path) -> dict[tuple[str, str], int]:
    """(point, bin label) -> hits, read back from a UCIS XML file by pyucis."""
    db = XmlReader().read(str(path))
    found: dict[tuple[str, str], int] = {}
    bins = CoverTypeT.CVGBIN
    for instance in db.scopes(ScopeTypeT.INSTANCE):
        for group in instance.scopes(ScopeTypeT.COVERGROUP):
            members = [group, *group.scopes(ScopeTypeT.COVERINSTANCE)]
            for member in members:
                for scope in member.scopes(ScopeTypeT.COVERPOINT | ScopeTypeT.CROSS):
                    point = f"{group.getScopeName()}.{scope.getScopeName()}"
                    for item in scope.coverItems(bins):
                        found[(point, item.getName())] = item.getCoverData().data
    return found


def expected_hits(database: Mapping[str, Any]) -> dict[tuple[str, str], int]:
    """(point, bin label) -> hits as the coverage database holds them (0 where it lacks one)."""
    found = {}
    for point in ALL_POINTS.values():
        hits = _hits(database[point.name]) if point.name in database else {}
        for label in point.labels:
            found[(point.name, str(label))] = hits.get(str(label), 0)
    return found


def write_all(database: Mapping[str, Any], out: Path) -> dict[str, Path]:
    """The three files under out, by format."""
    out.mkdir(parents=True, exist_ok=True)
    paths = {name: out / file for name, file in FORMATS.items()}
    db = ucis_database(database)
    paths["ucis"].write_text(ucis_xml(db))
    with paths["cobertura"].open("w") as stream:
        CoberturaFormatter().format(db, stream)
    with paths["lcov"].open("w") as stream:
        LcovFormatter().format(db, stream)
    return paths


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("database", type=Path, help="a cocotb-coverage YAML database")
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args(argv)
    try:
        database = yaml.safe_load(args.database.read_text())
    except (OSError, yaml.YAMLError) as error:
        print(f"exports: cannot read {args.database}: {error}", file=sys.stderr)
        return 2
    if not isinstance(database, dict):
        print(f"exports: {args.database} is not a cocotb-coverage database", file=sys.stderr)
        return 2
    for name, path in write_all(database, args.out).items():
        print(f"{name}: {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
