"""The coverage exports (coverage/exports.py) round-trip: what a database holds comes back from
the UCIS file through pyucis, bin for bin, and from the Cobertura file through pycobertura."""

from __future__ import annotations

import numpy as np
import pytest
from lxml import etree
from pycobertura import Cobertura
from ucis.xml.xml_reader import XmlReader

from sampler_uvm.coverage import exports
from sampler_uvm.coverage.points import ALL_POINTS, POINTS


@pytest.fixture(scope="module")
def database():
    """A cocotb-coverage YAML database with seeded random hits, zeros among them, and one
    point missing (never sampled)."""
    rng = np.random.default_rng(7)
    print("seed 7")
    points = [p for p in ALL_POINTS.values() if p.name != "sampler.reset.cycles"]
    return {p.name: {"bins:_hits": {label: int(rng.choice([0, 1, 3, 1000]))
                                    for label in p.labels}, "at_least": 1}
            for p in points}


@pytest.fixture(scope="module")
def written(database, tmp_path_factory):
    return exports.write_all(database, tmp_path_factory.mktemp("exports"))


def test_ucis_is_valid_and_reads_back_with_every_hit(database, written):
    XmlReader.validate(str(written["ucis"]))  # pyucis' UCIS schema; raises when invalid
    back = exports.read_ucis(written["ucis"])
    expected = exports.expected_hits(database)
    assert len(back) == sum(len(p.bins) for p in ALL_POINTS.values())
    assert back == expected
    assert back[("sampler.reset.cycles", "1")] == 0  # the point the database lacks


def test_a_changed_count_does_not_read_back_the_same(database, written, tmp_path):
    tree = etree.parse(str(written["ucis"]))
    contents = tree.find(".//coverpointBin/range/contents")
    contents.set("coverageCount", str(int(contents.get("coverageCount")) + 1))
    edited = tmp_path / "edited.ucis.xml"
    tree.write(str(edited))
    assert exports.read_ucis(edited) != exports.expected_hits(database)


def test_ucis_bins_carry_their_field_ranges(written):
    tree = etree.parse(str(written["ucis"]))
    ranges = {(cp.get("name"), b.get("name")): (int(b.find("range").get("from")),
                                                 int(b.find("range").get("to")))
              for cp in tree.iter("coverpoint") for b in cp.iter("coverpointBin")}
    assert ranges[("u1.boundary", "[0.51,0.52)")] == (int(0.51 * 2**32), int(0.52 * 2**32) - 1)
    assert ranges[("u0.uniform", "[15/16,16/16)")] == (15 << 28, (1 << 32) - 1)
    assert ranges[("view", "normal")] == (-1, -1)  # an angle, no request field's range


def test_cobertura_reads_back_the_coverpoints_hits(database, written):
    report = Cobertura(str(written["cobertura"]))
    (source,) = report.files()
    lines = dict(report.line_statuses(source))
    points = list(POINTS.values())  # pyucis' Cobertura writes the coverpoints, not crosses
    hits = [database.get(p.name, {"bins:_hits": {}})["bins:_hits"].get(label, 0)
            for p in points for label in p.labels]
    assert len(lines) == len(hits)
    assert [lines[n + 1] for n in range(len(hits))] == ["hit" if h else "miss" for h in hits]


def test_lcov_holds_every_coverpoint_bin(database, written):
    records = [line for line in written["lcov"].read_text().splitlines()
               if line.startswith("DA:")]
    counts = [int(line.split(",")[1]) for line in records]
    expected = [database.get(p.name, {"bins:_hits": {}})["bins:_hits"].get(label, 0)
                for p in POINTS.values() for label in p.labels]
    assert counts == expected


@pytest.mark.parametrize("text", ["- just\n- a list\n", "key: [unclosed\n"])
def test_a_malformed_database_is_exit_2(tmp_path, capsys, text):
    path = tmp_path / "bad.yml"
    path.write_text(text)
    assert exports.main([str(path), "--out", str(tmp_path / "out")]) == 2
    assert "exports:" in capsys.readouterr().err


def test_a_missing_database_is_exit_2(tmp_path, capsys):
    assert exports.main([str(tmp_path / "none.yml"), "--out", str(tmp_path)]) == 2
    assert "cannot read" in capsys.readouterr().err


def test_the_alpha_ranges_are_the_codes_coverage_labels_so():
    from sampler_uvm.coverage.sampler_coverage import alpha_labels

    point = ALL_POINTS["sampler.alpha"]
    for bin_ in point.bins:
        low, high = exports.field_range(bin_)
        inside = alpha_labels(np.array([low, high], dtype=np.int64))
        assert inside == [bin_.label, bin_.label]
        outside = [code for code in (low - 1, high + 1) if -(1 << 31) <= code < (1 << 31)]
        assert bin_.label not in alpha_labels(np.array(outside, dtype=np.int64))


def test_pyucis_merges_two_exports_into_the_summed_hits(database, written, tmp_path):
    from ucis.mem.mem_factory import MemFactory
    from ucis.merge.db_merger import DbMerger
    from ucis.xml.xml_writer import XmlWriter

    doubled = {name: {"bins:_hits": {label: 2 * count
                                     for label, count in entry["bins:_hits"].items()}}
               for name, entry in database.items()}
    other = exports.write_all(doubled, tmp_path / "other")
    merged = MemFactory.create()
    DbMerger().merge(merged, [XmlReader().read(str(written["ucis"])),
                              XmlReader().read(str(other["ucis"]))])
    path = tmp_path / "merged.ucis.xml"
    with path.open("w") as stream:
        XmlWriter().write(stream, merged)
    expected = exports.expected_hits(database)
    assert exports.read_ucis(path) == {key: 3 * hits for key, hits in expected.items()}
