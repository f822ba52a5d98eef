"""The re-keying of archived results whose inputs did not change when the code that hashes them did
(docs/records.md).

``validation/reference-data/rekey.json`` holds the steps.  Its first table (``results``) is the one-time
re-keying when the provenance recipes became derived: every result fresh under the typed recipes at the commit
before the move maps its stored hash ("from", what its record says) to the hash of the derived recipe at the
move ("to").  Each later step (``steps``, in order) was made the same way after a change that changes no
physics (a bitwise check of a tiny DEM case, its ``tiny_check``): it maps the hash a result had at the step's
``from_commit`` to the hash at the step.  A stored hash is today's when it equals today's hash, or when the
chain of steps leads from it to today's hash; any later change of what shapes the result makes it stale as
usual.  The records themselves are never rewritten, so the data (and every digest over them) stays byte for
byte.
"""
from __future__ import annotations

import json
from functools import lru_cache

from validation.paths import REFERENCE_DATA

REKEY_FILE = REFERENCE_DATA / "rekey.json"


@lru_cache(maxsize=1)
def _tables() -> tuple[dict, ...]:
    """The results table of every step, in order (the move's first)."""
    try:
        data = json.loads(REKEY_FILE.read_text())
    except (OSError, ValueError):
        return ()
    return tuple(t for t in [data.get("results") or {}] + [s.get("results") or {} for s in data.get("steps", [])])


def chain(key: str, stored: str | None) -> list[str]:
    """The hashes the steps lead through from the stored hash of result ``key`` (the stored one first)."""
    if stored is None:
        return []
    out = [stored]
    for table in _tables():
        entry = table.get(key)
        if entry is not None and entry.get("from") == out[-1]:
            out.append(entry.get("to"))
    return out


def matches(key: str, stored: str | None, today: str) -> bool:
    """The stored provenance hash of result ``key`` ("dem/<case>/<seed>", "coupled/<scene>", ...) is today's."""
    return stored is not None and today in chain(key, stored)
