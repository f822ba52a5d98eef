"""The metric paths each scene kind writes (its metrics in summary.json), so a gate's metric is checked before
anything runs.  A path is dotted; a segment ``*`` is any key (a case, a law, a row, a seed), ``{reference}`` the
id of a published point (rft_model.references), ``{fidelity}`` a fidelity's name.  Read off what each kind's
code writes (validation.job.kinds and the studies it calls); tests/validation/test_metric_schema.py holds it to
the metrics of real runs, both ways."""
from __future__ import annotations

import difflib
import json

from rft_model.references import REFERENCES
from validation.paths import METRIC_SCHEMA_FILE

#: The fidelities a metric path may name.
FIDELITY_NAMES = ("rft", "fmu", "dem", "hybrid")

#: kind -> every leaf path its metrics hold (a leaf: a number, a string, a list, a boolean or null).
SCHEMA = {k: tuple(v) for k, v in json.loads(METRIC_SCHEMA_FILE.read_text()).items()}


def _segment(pattern: str, key: str) -> bool:
    if pattern == "*":
        return True
    if pattern == "{reference}":
        return key in REFERENCES
    if pattern == "{fidelity}":
        return key in FIDELITY_NAMES
    return pattern == key


def matches(pattern: str, path) -> bool:
    """Whether a path (dotted, or a tuple of keys: a key may hold a dot) is an instance of a schema pattern."""
    p, k = pattern.split("."), (path.split(".") if isinstance(path, str) else list(path))
    return len(p) == len(k) and all(_segment(a, b) for a, b in zip(p, k))


def allowed(kind: str, path: str) -> bool:
    return any(matches(p, path) for p in SCHEMA[kind])


def nearest(kind: str, path: str, n: int = 3) -> list[str]:
    """The schema patterns of kind closest to path (by their text)."""
    pats = list(SCHEMA[kind])
    close = difflib.get_close_matches(path, pats, n=n, cutoff=0.0)
    return close or pats[:n]


def check_metric(where: str, kind: str, path: str) -> str | None:
    """None when path is a metric of kind, else the one line saying what is allowed nearby."""
    if allowed(kind, path):
        return None
    return (f"{where}.metric {path!r} is not a metric a {kind} scene writes; nearest allowed: "
            + ", ".join(nearest(kind, path)))


def leaf_paths(metrics: dict, prefix: tuple = ()) -> list[tuple]:
    """Every leaf path of a metrics dict as a tuple of keys (an empty dict is a leaf)."""
    out = []
    for k, v in metrics.items():
        p = prefix + (str(k),)
        if isinstance(v, dict) and v:
            out += leaf_paths(v, p)
        else:
            out.append(p)
    return out
