"""The corner corpus: requests the hypothesis searches found (worst cases, failures after
shrinking), kept in sequences/corner_corpus.json in the repository and replayed by every
regression run (library.CorpusSequence, top and block level) and by the batch runner at the
gate.

Two kinds of entry: "ggx", a request of the GGX core (u0_u32, u1_u32, alpha_q31, wi_q31), found
by the searches of the model's error bound; "top", a request of the whole sampler
(sample_index, pixel_id, alpha_q31, wi_q31), found by the searches of RTL against model. Each
says which search found it and why it is there. A search adds only what is new; an entry is
removed only by remove(), which moves it, with its note, to the file's "removed" list.
"""

from __future__ import annotations

import json
from functools import partial
from pathlib import Path

from filelock import FileLock

CORPUS_FILE = Path(__file__).with_name("corner_corpus.json")
FIELDS = {"ggx": ("u0_u32", "u1_u32", "alpha_q31", "wi_q31"),
          "top": ("sample_index", "pixel_id", "alpha_q31", "wi_q31")}


def _key(kind: str, entry: dict) -> tuple:
    return tuple(tuple(entry[f]) if isinstance(entry[f], list) else entry[f]
                 for f in FIELDS[kind])


def load(path: Path = CORPUS_FILE) -> dict[str, list[dict]]:
    """{"ggx": [...], "top": [...], "removed": [...]}; empty lists when there is no file."""
    if not path.exists():
        return {"ggx": [], "top": [], "removed": []}
    data: dict[str, list[dict]] = json.loads(path.read_text())
    for kind in (*FIELDS, "removed"):
        data.setdefault(kind, [])
    return data


def _write(data: dict[str, list[dict]], path: Path) -> None:
    """One entry per line, each kind in request order, so a diff shows what a search added."""
    for kind in FIELDS:
        data[kind].sort(key=partial(_key, kind))
    parts = []
    for kind in (*FIELDS, "removed"):
        entries = ",\n".join(f"  {json.dumps(e)}" for e in data[kind])
        parts.append(f' "{kind}": [\n{entries}\n ]' if entries else f' "{kind}": []')
    path.write_text("{\n" + ",\n".join(parts) + "\n}\n")


def add(kind: str, requests: list[dict], found_by: str, why: str,
        path: Path = CORPUS_FILE) -> int:
    """Add the requests (dicts of FIELDS[kind], plain ints) not in the corpus yet; returns how
    many were new. Test workers running at once take turns on the file."""
    if kind not in FIELDS:
        raise ValueError(f"no corpus kind {kind!r}; the kinds: {', '.join(FIELDS)}")
    with FileLock(str(path) + ".lock"):
        data = load(path)
        known = {_key(kind, e) for e in data[kind]}
        new = []
        for request in requests:
            entry = {f: [int(c) for c in request[f]] if f == "wi_q31" else int(request[f])
                     for f in FIELDS[kind]}
            if _key(kind, entry) not in known:
                known.add(_key(kind, entry))
                new.append({**entry, "found_by": found_by, "why": why})
        if new:
            data[kind].extend(new)
            _write(data, path)
    return len(new)


def remove(kind: str, request: dict, note: str, path: Path = CORPUS_FILE) -> None:
    """Move one entry to "removed" with the note saying why (a corner is never dropped
    silently)."""
    if not note.strip():
        raise ValueError("removing a corpus entry needs a note saying why")
    with FileLock(str(path) + ".lock"):
        data = load(path)
        key = _key(kind, request)
        kept = [e for e in data[kind] if _key(kind, e) != key]
        if len(kept) == len(data[kind]):
            raise KeyError(f"no {kind} entry {request} in {path}")
        gone = next(e for e in data[kind] if _key(kind, e) == key)
        data[kind] = kept
        data["removed"].append({"kind": kind, **gone, "note": note})
        _write(data, path)
