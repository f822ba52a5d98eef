"""The one cache of results that depend only on their inputs: a value is computed once per state of its
input files' bytes and of the code that computes it (a provenance recipe), and kept as strict JSON in
paths.RESULT_CACHE/<name>.json.  A cache, not data: safe to delete.  Processes that want the same entry at
once take turns (a lock file beside it): the first computes it, the others read what it wrote."""
from __future__ import annotations

import fcntl
import hashlib
import json
from contextlib import contextmanager
from pathlib import Path

from validation.paths import REPO, RESULT_CACHE
from validation.records.atomic import dumps, write_text
from validation.records.provenance import RECIPES

#: Where the values are kept (a test points it elsewhere).
FOLDER = RESULT_CACHE


def key(recipe: str, inputs, spec=None, root: Path = REPO) -> str:
    """sha256 of the code the recipe derives (provenance.Recipe.digest, in the checkout root: a test passes a
    copy), of each input's path and bytes (a missing input counts as absent) and of the spec's strict JSON."""
    h = hashlib.sha256(RECIPES[recipe].digest(Path(root)).encode() + b"\0")
    for p in sorted(Path(p).resolve() for p in inputs):
        h.update(str(p).encode() + b"\0")
        h.update((p.read_bytes() if p.is_file() else b"absent") + b"\0")
    h.update(dumps(spec, indent=None).encode())
    return h.hexdigest()


@contextmanager
def _turn(path: Path):
    """Hold the entry's lock file (path.lock) while inside; no lock where none can be made (read-only tree)."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        f = open(path.with_suffix(".lock"), "a")
    except OSError:
        yield
        return
    with f:
        fcntl.flock(f, fcntl.LOCK_EX)
        yield


def _read(path: Path, k: str):
    try:
        entry = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    return entry if isinstance(entry, dict) and entry.get("key") == k else None


def lookup(recipe: str, inputs, compute, spec=None, name: str | None = None,
           refresh: bool = False) -> tuple[object, bool]:
    """(compute()'s value as strict JSON, True when it was read from FOLDER/<name>.json (name: the recipe's)
    rather than computed now): computed only when that file holds another key; the value is the same either
    way (a computed one is passed through JSON).  refresh: compute it now whatever the file holds (run --fresh)."""
    k = key(recipe, inputs, spec)
    path = Path(FOLDER) / f"{name or recipe}.json"
    entry = None if refresh else _read(path, k)
    if entry is not None:
        return entry["value"], True
    with _turn(path):
        entry = None if refresh else _read(path, k)    # another process may have written it while this one waited
        if entry is not None:
            return entry["value"], True
        text = dumps({"key": k, "recipe": RECIPES[recipe].what, "value": compute()})
        try:
            write_text(path, text + "\n")
        except OSError:
            pass                 # a read-only tree: the value is right, only computed again next time
    return json.loads(text)["value"], False


def cached(recipe: str, inputs, compute, spec=None, name: str | None = None):
    """lookup()'s value alone."""
    return lookup(recipe, inputs, compute, spec, name)[0]
