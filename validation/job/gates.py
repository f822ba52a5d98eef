"""Gates and verdicts: each gate of a scene is held against the observed value of its metric.

Verdicts: "pass", "fail", "known-fail" (a known discrepancy that still fails: reported, not counted),
"unexpected-pass" (a known discrepancy that passes: it counts as a failure, as a strict xfail does, so that
the gate's reason is revisited) and "error" (the scene gave no finite number at the gate's path: no verdict
can be drawn, known failure or not).  A scene's status: "error" (a simulation failed or a gate has no
figure), "fail" (a gate failed or passed unexpectedly, or a figure regressed against history),
"known-fail" (only known discrepancies failed), "pass".  A gate of kind "sanity" is judged the same way.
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


def _parent(path: str) -> str:
    return path.rpartition(".")[0]


def verdict(gate: Gate, metrics: dict) -> dict:
    """The gate with its observed value and verdict: "error" when the figure is missing or not finite.
    A gate on a distribution (value "u_val") holds |E| of the seeds' mean to the distribution's u_val and
    does not hold while the seeds split; its reason says what the seeds show."""
    raw = lookup(metrics, gate.metric)
    observed = float(raw) if isinstance(raw, (int, float)) and not isinstance(raw, bool) else None
    finite = observed is not None and math.isfinite(observed)
    bound, dist = gate.value, None
    if gate.value == "u_val":
        dist = lookup(metrics, _parent(gate.metric))
        u = dist.get("u_val_pct") if isinstance(dist, dict) else None
        if not (isinstance(u, (int, float)) and math.isfinite(u)) or dist.get("reference") != gate.reference:
            finite, bound = False, None
        else:
            bound = float(u)
    ok = finite and _holds(gate.op, observed, bound) and not (dist or {}).get("seed_split")
    if not finite:
        v = "error"
    elif gate.known_failure:
        v = "unexpected-pass" if ok else "known-fail"
    else:
        v = "pass" if ok else "fail"
    out = {"metric": gate.metric, "op": gate.op, "value": bound, "observed": observed if finite else None,
           "verdict": v, "why": gate.why, "kind": gate.kind}
    if gate.value == "u_val":
        out["value_rule"] = "u_val = sqrt(u_num^2 + u_input^2 + u_D^2) of the seeds (ASME V&V 20)"
        if isinstance(dist, dict) and dist.get("summary"):
            out["seeds"] = dist["summary"]
            out["seed_split"] = bool(dist.get("seed_split"))
    if gate.reference:
        ref = published(gate.reference)
        out["reference"] = gate.reference
        out["reference_point"] = {"quantity": ref.quantity, "value": ref.value, "unit": ref.unit,
                                  "tolerance": ref.tolerance, "kind": ref.kind, "section": ref.section,
                                  "sentence": ref.sentence}
    if gate.known_failure:
        out["known_failure"] = gate.known_failure
    if not finite:
        out["note"] = ("the scene produced no number at this path" if observed is None and raw is None
                       else f"the figure at this path is not a finite number ({raw!r})" if not gate.value == "u_val"
                       or observed is None else "the distribution at this path has no u_val for this reference")
    return out


def scene_status(gates: list[dict], regressions: list | None = None) -> str:
    verdicts = {g["verdict"] for g in gates}
    if "error" in verdicts:
        return "error"
    if verdicts & {"fail", "unexpected-pass"} or regressions:
        return "fail"
    if "known-fail" in verdicts:
        return "known-fail"
    return "pass"


def exit_status(entries: dict) -> int:
    """0 every gate passed or is a known failure; 3 a simulation failed or a gate has no finite figure; 1 a
    gate failed or a figure regressed (a failed simulation outranks a failed gate: its figures are missing)."""
    statuses = {e["status"] for e in entries.values()}
    if "error" in statuses:
        return 3
    if "fail" in statuses:
        return 1
    return 0
