"""A gate: one figure of a scene held to a bound, with why it stands and, for a known discrepancy, its
reason; and the checked readers of the scene files' fields (each refusal one line: the field, what is
allowed, what was given)."""
from __future__ import annotations

import math
import re
from dataclasses import dataclass

from rft_model.references import (
    REFERENCES,
    published,
)

_METRIC = re.compile(r"^[A-Za-z0-9_%-]+(\.[A-Za-z0-9_%-]+)*$")


GATE_OPS = ("<", "<=", ">", ">=", "|x| <=", "within")


#: What a gate is: a validation gate holds a figure to a reference within what the evidence allows; a sanity
#: check only says the run is not broken (a bound the figure can hardly miss), and is listed apart.
GATE_KINDS = ("validation", "sanity")


#: The words a validation gate's ``why`` must hold when its bound is wider than its reference's u_D (the
#: quantity's own scatter is none for the deterministic fidelities; a per-seed figure's is in u_val).
WIDER_THAN_U_D = "wider than u_D"


_GATE_KEYS = {"metric", "op", "value", "why", "reference", "tolerance", "known_failure", "kind"}


class SceneError(ValueError):
    """A scene that cannot run; the message names the field and what is allowed."""


def _num(where: str, v, lo: float, hi: float, unit: str = "", lo_open=False) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
            or not ((v > lo if lo_open else v >= lo) and v <= hi):
        raise SceneError(f"{where} must be a number in {'(' if lo_open else '['}{lo:g}, {hi:g}]{unit}, got {v!r}")
    return float(v)


def _choice(where: str, v, allowed) -> str:
    if v not in allowed:
        raise SceneError(f"{where} must be one of {', '.join(allowed)}, got {v!r}")
    return v


def _keys(where: str, d, allowed):
    if not isinstance(d, dict):
        raise SceneError(f"{where} must be a JSON object")
    extra = sorted(set(d) - set(allowed))
    if extra:
        raise SceneError(f"{where} has unknown key {extra[0]!r}; allowed: {', '.join(sorted(allowed))}")


@dataclass(frozen=True)
class Gate:
    """A check on one figure of a scene: ``metric`` (a dotted path into the scene's metrics in summary.json)
    ``op`` ``value``; ``why`` says what it stands for; ``reference`` the id of the published point
    (rft_model.references) it holds the figure to, if any; ``tolerance`` the drift allowed against history (absolute, in the metric's unit); a gate with
    ``known_failure`` (its reason) is a known discrepancy: reported, not counted, and loud when it passes.
    ``kind`` "validation" (the default) or "sanity" (GATE_KINDS).  ``value`` "u_val" holds the mean of a
    per-seed distribution (validation.analysis.uncertainty) to its own u_val, and fails on a seed split."""
    metric: str
    op: str
    value: object
    why: str
    reference: str = ""
    tolerance: float | None = None
    known_failure: str = ""
    kind: str = "validation"


def _bool(where: str, v) -> bool:
    if not isinstance(v, bool):
        raise SceneError(f"{where} must be a JSON boolean (true or false), got {v!r}")
    return v


def _text(where: str, v, limit: int = 500) -> str:
    if not isinstance(v, str):
        raise SceneError(f"{where} must be a string, got {v!r}")
    if len(v) > limit:
        raise SceneError(f"{where} must be at most {limit} characters, got {len(v)}")
    return v


def parse_gate(where: str, g) -> Gate:
    _keys(where, g, _GATE_KEYS)
    for k in ("metric", "op", "value", "why"):
        if k not in g:
            raise SceneError(f"{where} needs {k!r} (a gate has metric, op, value and why)")
    metric = g["metric"]
    if not isinstance(metric, str) or not _METRIC.match(metric) or len(metric) > 200:
        raise SceneError(f"{where}.metric must be a dotted path of names (letters, digits, '_', '-'), got {metric!r}")
    op = _choice(f"{where}.op", g["op"], GATE_OPS)
    if op == "within":
        v = g["value"]
        if not (isinstance(v, list) and len(v) == 2):
            raise SceneError(f"{where}.value must be [lo, hi] for op 'within', got {v!r}")
        lo = _num(f"{where}.value[0]", v[0], -1e300, 1e300)
        hi = _num(f"{where}.value[1]", v[1], lo, 1e300)
        value = [lo, hi]
    elif g["value"] == "u_D":
        ref = g.get("reference", "")
        try:
            point = published(ref)
        except KeyError:
            raise SceneError(f"{where}.value 'u_D' needs a reference naming a published point, got {ref!r}") from None
        if op != "|x| <=" or point.tolerance is None:
            raise SceneError(f"{where}.value 'u_D' (the published point's tolerance) goes with op '|x| <=' and a "
                             "point that states a tolerance")
        value = point.tolerance
    elif g["value"] == "u_val":
        ref = g.get("reference", "")
        if op != "|x| <=" or ref not in REFERENCES or published(ref).tolerance is None:
            raise SceneError(f"{where}.value 'u_val' (the distribution's own validation uncertainty) goes with op "
                             "'|x| <=' and a reference naming a published point that states a tolerance")
        value = "u_val"
    else:
        value = _num(f"{where}.value", g["value"], 0.0 if op == "|x| <=" else -1e300, 1e300)
    tol = g.get("tolerance")
    if tol is not None:
        tol = _num(f"{where}.tolerance", tol, 0.0, 1e300)
    kf = g.get("known_failure", "")
    if kf != "" and (not isinstance(kf, str) or not kf.strip()):
        raise SceneError(f"{where}.known_failure must be a sentence giving the reason, got {kf!r}")
    ref = _text(f"{where}.reference", g.get("reference", ""))
    if ref and ref not in REFERENCES:
        raise SceneError(f"{where}.reference must be the id of a published point in rft_model/references.py "
                         f"(e.g. RT_45FJ_100mm_pct), got {ref!r}")
    kind = _choice(f"{where}.kind", g.get("kind", "validation"), GATE_KINDS)
    why = _text(f"{where}.why", g["why"])
    u_D = published(ref).tolerance if ref else None
    if (kind == "validation" and op == "|x| <=" and isinstance(value, float) and u_D is not None and value > u_D
            and WIDER_THAN_U_D not in why):
        raise SceneError(f"{where}: a validation gate |x| <= {value:g} is wider than u_D {u_D:g} of {ref}: say why "
                         f"in a sentence of 'why' with the words {WIDER_THAN_U_D!r}, or make it kind 'sanity'")
    return Gate(metric=metric, op=op, value=value, why=why, reference=ref, tolerance=tol, known_failure=kf, kind=kind)
