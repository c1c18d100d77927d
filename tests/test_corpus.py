"""The corner corpus (sequences/corpus.py): a search adds only what is new, nothing leaves it
without a note, and its requests reach each level with the u the search found."""

from __future__ import annotations

import numpy as np
import pytest

from sampler_uvm.dut import model
from sampler_uvm.sequences import corpus, library

GGX = {"u0_u32": 7, "u1_u32": (1 << 32) - 1, "alpha_q31": 1 << 20, "wi_q31": [5, -6, 1 << 30]}
TOP = {"sample_index": 3, "pixel_id": 9, "alpha_q31": 1 << 30, "wi_q31": [0, 0, (1 << 31) - 1]}


def test_a_search_adds_only_new_requests(tmp_path):
    path = tmp_path / "corpus.json"
    assert corpus.add("ggx", [GGX], "search A", "worst case", path) == 1
    assert corpus.add("ggx", [GGX, {**GGX, "u0_u32": 8}], "search B", "worst case", path) == 1
    data = corpus.load(path)
    assert [e["found_by"] for e in data["ggx"]] == ["search A", "search B"]
    with pytest.raises(ValueError, match="no corpus kind"):
        corpus.add("block", [GGX], "search", "why", path)


def test_an_entry_leaves_only_with_a_note(tmp_path):
    path = tmp_path / "corpus.json"
    corpus.add("top", [TOP], "search", "a failure after shrinking", path)
    with pytest.raises(ValueError, match="needs a note"):
        corpus.remove("top", TOP, " ", path)
    corpus.remove("top", TOP, "fixed in the RTL; kept in test_rtl's corners", path)
    data = corpus.load(path)
    assert data["top"] == [] and data["removed"][0]["note"].startswith("fixed")
    with pytest.raises(KeyError):
        corpus.remove("top", TOP, "again", path)


def test_requests_reach_each_level_with_the_u_found():
    entries = {"ggx": [GGX], "top": [TOP], "removed": []}
    block = library.corpus_requests(True, entries)
    u0, u1 = model.scrambled_sobol(np.array([TOP["sample_index"]], np.uint64),
                                   np.array([TOP["pixel_id"]], np.uint64))
    assert block["u0"].tolist() == [GGX["u0_u32"], int(u0[0])]
    assert block["u1"].tolist() == [GGX["u1_u32"], int(u1[0])]
    top = library.corpus_requests(False, entries)
    # the top entry as it is, then the GGX entry once with its u0 and once with its u1
    assert top["sample_index"][0] == TOP["sample_index"]
    u0, _ = model.scrambled_sobol(top["sample_index"][1:2], top["pixel_id"][1:2])
    _, u1 = model.scrambled_sobol(top["sample_index"][2:3], top["pixel_id"][2:3])
    assert (int(u0[0]), int(u1[0])) == (GGX["u0_u32"], GGX["u1_u32"])
    assert top["wi"].tolist() == [TOP["wi_q31"], GGX["wi_q31"], GGX["wi_q31"]]


def test_the_committed_corpus_is_well_formed():
    data = corpus.load()
    assert data["ggx"], f"{corpus.CORPUS_FILE}: no GGX entries (the bound searches add them)"
    for kind, fields in corpus.FIELDS.items():
        for entry in data[kind]:
            assert set(fields) | {"found_by", "why"} == set(entry), entry
            assert entry["found_by"] and entry["why"], entry
