"""Gates and verdicts: each gate of a scene is held against the observed value of its metric.

Verdicts: "pass", "fail", "known-fail" (a known discrepancy that still fails: reported, not counted) and
"unexpected-pass" (a known discrepancy that passes: it counts as a failure, as a strict xfail does, so
that the gate's reason is revisited).  A scene's status: "error" (a simulation failed), "fail" (a gate
failed or passed unexpectedly, or a figure regressed against history), "known-fail" (only known
discrepancies failed), "pass".
"""
from __future__ import annotations

import math

from rft_model.references import published
from validation.analysis.metrics import lookup
from validation.spec.gates import Gate


def _holds(op: str, x: float, value) -> bool:
    if op == "<":
        return x < value
    if op == "<=":
        return x <= value
    if op == ">":
        return x > value
    if op == ">=":
        return x >= value
    if op == "|x| <=":
        return abs(x) <= value
    if op == "within":
        return value[0] <= x <= value[1]
    raise ValueError(f"unknown gate op {op!r}")


def verdict(gate: Gate, metrics: dict) -> dict:
    """The gate with its observed value and verdict (a missing or non-numeric figure fails)."""
    raw = lookup(metrics, gate.metric)
    observed = float(raw) if isinstance(raw, (int, float)) and not isinstance(raw, bool) else None
    ok = observed is not None and math.isfinite(observed) and _holds(gate.op, observed, gate.value)
    if gate.known_failure:
        v = "unexpected-pass" if ok else "known-fail"
    else:
        v = "pass" if ok else "fail"
    out = {"metric": gate.metric, "op": gate.op, "value": gate.value, "observed": observed, "verdict": v,
           "why": gate.why}
    if gate.reference:
        ref = published(gate.reference)
        out["reference"] = gate.reference
        out["reference_point"] = {"quantity": ref.quantity, "value": ref.value, "unit": ref.unit,
                                  "tolerance": ref.tolerance, "kind": ref.kind, "section": ref.section,
                                  "sentence": ref.sentence}
    if gate.known_failure:
        out["known_failure"] = gate.known_failure
    if observed is None:
        out["note"] = "the scene produced no number at this path"
    return out


def scene_status(gates: list[dict], regressions: list | None = None) -> str:
    verdicts = {g["verdict"] for g in gates}
    if verdicts & {"fail", "unexpected-pass"} or regressions:
        return "fail"
    if "known-fail" in verdicts:
        return "known-fail"
    return "pass"


def exit_status(entries: dict) -> int:
    """0 every gate passed or is a known failure; 3 a simulation failed; 1 a gate failed or a figure
    regressed (a failed simulation outranks a failed gate: its figures are missing)."""
    statuses = {e["status"] for e in entries.values()}
    if "error" in statuses:
        return 3
    if "fail" in statuses:
        return 1
    return 0
