"""The one cache of results that depend only on their inputs: a value is computed once per state of its
input files' bytes and of the code that computes it (a provenance recipe), and kept as strict JSON in
paths.RESULT_CACHE/<name>.json.  A cache, not data: safe to delete."""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

from validation.paths import RESULT_CACHE
from validation.records.atomic import dumps, write_text
from validation.records.provenance import RECIPES

#: Where the values are kept (a test points it elsewhere).
FOLDER = RESULT_CACHE


def key(recipe: str, inputs, spec=None) -> str:
    """sha256 of the code the recipe derives (provenance.Recipe.digest), of each input's path and bytes (a
    missing input counts as absent) and of the spec's strict JSON."""
    h = hashlib.sha256(RECIPES[recipe].digest().encode() + b"\0")
    for p in sorted(Path(p).resolve() for p in inputs):
        h.update(str(p).encode() + b"\0")
        h.update((p.read_bytes() if p.is_file() else b"absent") + b"\0")
    h.update(dumps(spec, indent=None).encode())
    return h.hexdigest()


def cached(recipe: str, inputs, compute, spec=None, name: str | None = None):
    """compute()'s value as strict JSON, computed only when FOLDER/<name>.json (name: the recipe's) holds
    another key; a caller gets the same value either way (a computed one is passed through JSON)."""
    k = key(recipe, inputs, spec)
    path = Path(FOLDER) / f"{name or recipe}.json"
    try:
        entry = json.loads(path.read_text())
    except (OSError, ValueError):
        entry = None
    if isinstance(entry, dict) and entry.get("key") == k:
        return entry["value"]
    text = dumps({"key": k, "recipe": RECIPES[recipe].what, "value": compute()})
    try:
        write_text(path, text + "\n")
    except OSError:
        pass                     # a read-only tree: the value is right, only computed again next time
    return json.loads(text)["value"]
