"""The checks of a plan's fields (validation.spec.plans, validation.spec.burrower_plans, validation.spec.ladders):
each refuses a bad value with one line naming where it is (file, case, field) and what is allowed."""
from __future__ import annotations

import math
import re

#: A case's name: its archive folder's name.
CASE_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,79}$")


def _fail(where: str, what: str):
    raise ValueError(f"{where} {what}")


def _keys(where: str, d, allowed) -> dict:
    if not isinstance(d, dict):
        _fail(where, "must be a JSON object")
    extra = sorted(set(d) - set(allowed))
    if extra:
        _fail(where, f"has unknown key {extra[0]!r}; allowed: {', '.join(sorted(allowed))}")
    return d


def _number(where: str, v, lo: float, hi: float, unit: str = "") -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or not lo <= v <= hi:
        _fail(where, f"must be a number in [{lo:g}, {hi:g}]{unit}, got {v!r}")
    return float(v)


def _int(where: str, v, lo: int, hi: int) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
        _fail(where, f"must be a whole number in [{lo}, {hi}], got {v!r}")
    return v


def _text(where: str, v, allowed=None) -> str:
    if not isinstance(v, str):
        _fail(where, f"must be a string, got {v!r}")
    if allowed is not None and v not in allowed:
        _fail(where, f"must be one of {', '.join(allowed)}, got {v!r}")
    return v


def _bool(where: str, v) -> bool:
    if not isinstance(v, bool):
        _fail(where, f"must be true or false, got {v!r}")
    return v


def _m(mm: float) -> float:
    """mm to m, correctly rounded (a whole number of mm gives the same double as its literal in m)."""
    return mm / 1000.0


def _overrides(where: str, d, table: dict) -> dict:
    """The dataclass changes of a scene or bed override object, each checked against its table row."""
    out = {}
    for key, v in _keys(where, d, table).items():
        field, kind, lo, hi = table[key]
        w = f"{where}.{key}"
        if kind == "mm":
            out[field] = _m(_number(w, v, lo, hi, " mm/s" if key.endswith("_mm_s") else " mm"))
        elif kind == "number":
            out[field] = _number(w, v, lo, hi)
        elif kind == "int":
            out[field] = _int(w, v, lo, hi)
        elif kind == "bool":
            out[field] = _bool(w, v)
        else:
            out[field] = _text(w, v, lo)
    return out


def _required(where: str, d: dict, keys) -> None:
    for key in keys:
        if key not in d:
            _fail(where, f"needs {key!r}")


def case_head(where: str, d, allowed, required) -> tuple[str, str]:
    """The checks every plan's case shares: a JSON object of ``allowed`` keys holding each ``required`` one,
    and a name that can be its archive folder's; (the name, ``where`` with the name in it, for the messages
    of the case's other fields)."""
    _keys(where, d, allowed)
    _required(where, d, required)
    name = _text(f"{where}.name", d["name"])
    if not CASE_NAME.match(name):
        _fail(f"{where}.name", f"must be letters, digits, '.', '_' or '-' (at most 80), got {name!r}")
    return name, f"{where} ({name})"


def unique_names(where: str, names) -> None:
    """Refuse a plan that names a case twice."""
    seen = set()
    for n in names:
        if n in seen:
            _fail(where, f"names case {n!r} twice")
        seen.add(n)
