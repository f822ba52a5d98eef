"""The one-time re-keying of the archives when the provenance recipes became derived (docs/records.md).

Every result that was fresh under the typed recipes at the commit before the move was re-keyed: the table
``validation/reference-data/rekey.json`` maps its stored hash ("from", what its record says) to the hash of
the derived recipe at the move ("to").  A stored hash is today's when it equals today's hash, or when the
table maps it to today's hash; any later change of what shapes the result makes it stale as usual.  The
records themselves are never rewritten, so the data (and every digest over it) stays byte for byte.
"""
from __future__ import annotations

import json
from functools import lru_cache

from validation.paths import REFERENCE_DATA

REKEY_FILE = REFERENCE_DATA / "rekey.json"


@lru_cache(maxsize=1)
def _table() -> dict:
    try:
        return json.loads(REKEY_FILE.read_text())["results"]
    except (OSError, ValueError, KeyError):
        return {}


def matches(key: str, stored: str | None, today: str) -> bool:
    """The stored provenance hash of result ``key`` ("dem/<case>/<seed>", "coupled/<scene>", ...) is today's."""
    if stored is None:
        return False
    if stored == today:
        return True
    entry = _table().get(key)
    return entry is not None and entry.get("from") == stored and entry.get("to") == today
