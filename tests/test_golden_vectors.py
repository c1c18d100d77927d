"""The repository's copy of the golden vectors equals the reference in ../shared, where a
checkout has one beside it (a clone of the repository alone has only the copy)."""

from __future__ import annotations

import json

from sampler_uvm.tests import golden_vectors


def test_copy_equals_shared_reference():
    if not golden_vectors.SHARED.is_file():
        print(f"no {golden_vectors.SHARED}: only the copy {golden_vectors.COPY} is checked")
        assert golden_vectors.load(), f"{golden_vectors.COPY} is empty"
        return
    shared = json.loads(golden_vectors.SHARED.read_text())
    assert golden_vectors.load() == shared, (
        f"{golden_vectors.COPY} differs from {golden_vectors.SHARED}: copy the reference again "
        f"(cp {golden_vectors.SHARED} {golden_vectors.COPY})")
