"""The validation matrix: one row per published quantity the paper's claims rest on, one column per fidelity,
each cell E = S - D with u_val and a verdict, from what the run's scenes computed (and the archived coupled runs).

Verdicts (VERDICTS): "validated" (|E| <= u_val), "not validated" (|E| > u_val, or a check that does not hold, or
a per-seed figure whose seeds split), "input" (the fidelity is built from this point: its E says nothing),
"stale" (the archive the figure comes from says its result is stale), "not computed" (no scene of the run, and
no archive, gives it; the cell says why).  u_val = sqrt(u_num^2 + u_input^2 + u_D^2) (ASME V&V 20): u_num is the
seeds' standard error where a figure is computed per seed (the DEM-calibrated law, the DEM reference set), 0 for
the deterministic RFT and FMU, not estimated for one coupled pour; u_input is not estimated (0).

The job writes the matrix into summary.json (``validation_matrix``); the report and the JUnit XML show it as it
is, so that the three agree.  Pure: entries (summary.json's ``scenes``) and the archived coupled runs in.
"""
from __future__ import annotations

import math

from rft_model.references import BURROWER_RUNS, published

VALIDATED, NOT_VALIDATED, INPUT, STALE, NOT_COMPUTED = "validated", "not validated", "input", "stale", "not computed"
VERDICTS = (VALIDATED, NOT_VALIDATED, INPUT, STALE, NOT_COMPUTED)

#: (id, column title, name in the headline) of each column, in the report's order.
FIDELITIES = (("rft_paper", "RFT, the paper's law", "paper-law RFT"),
              ("rft_calibrated", "RFT, DEM-calibrated law", "DEM-calibrated RFT"),
              ("fmu", "FMU (fmpy)", "FMU"), ("dem", "DEM (LIGGGHTS)", "DEM"),
              ("coupled", "coupled DEM-RFT burrower", "coupled burrower"))

RT_ROWS = {s_mm: rt_id for s_mm, (rt_id, _) in BURROWER_RUNS.items()}
#: (row id, the published point it is held against, the quantity's short name), in the report's order.
ROWS = ((RT_ROWS[100.0], RT_ROWS[100.0], "R_T, 45-FJ, 100 mm stroke"),
        (RT_ROWS[30.0], RT_ROWS[30.0], "R_T, 45-FJ, 30 mm stroke"),
        ("open_distance_45FJ_mm", "open_distance_45FJ_mm", "opening distance, 45-FJ"),
        ("close_distance_45FJ_mm", "close_distance_45FJ_mm", "closing distance, 45-FJ"),
        ("theta_min_FJ_deg", "theta_min_FJ_deg", "theta_min with the flexible joint"),
        ("theta_min_45noFJ_deg", "theta_min_45noFJ_deg", "theta_min without the joint, 45 deg"),
        ("reversal_convergence_mm", "reversal_convergence_mm", "the loading reversal (Sec. 4.2): RFT converges"),
        ("order_fig12", "order_45FJ_best", "Fig. 12 ordering: 45-FJ best, FJ above no-FJ"))

#: The DEM reference set's row of its comparison with the experiment, per matrix row.
DEM_ROWS = {"open_distance_45FJ_mm": "opening_distance_45FJ", "close_distance_45FJ_mm": "closing_distance_45FJ",
            "theta_min_FJ_deg": "theta_min_45FJ", "theta_min_45noFJ_deg": "theta_min_45noFJ"}
#: The archived coupled scene of each R_T row (the scene at its default communication step).
COUPLED_SCENES = {RT_ROWS[100.0]: "hybrid-45fj-100mm", RT_ROWS[30.0]: "hybrid-45fj-30mm"}
KINEMATIC_ROWS = tuple(DEM_ROWS)
INPUT_NOTE = ("an input: the RFT kinematics theta(x) are set from this published point (rft_model/kinematics.py, "
              "rft_model/designs.py), so E says nothing about the model")
CALIBRATED_LAW = "dem_calibrated"


def _finite(v):
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) else None


def cell(verdict: str, source: str = "", note: str = "", S=None, E=None, u_val=None, unit: str = "",
         **extra) -> dict:
    return {"verdict": verdict, "S": _finite(S), "E": _finite(E), "u_val": _finite(u_val), "unit": unit,
            "source": source, "note": note, **extra}


def judged(E, u_val, source: str, note: str = "", S=None, unit: str = "", split: bool = False, **extra) -> dict:
    """A cell with a number: validated when |E| <= u_val (and the seeds do not split)."""
    E, u_val = _finite(E), _finite(u_val)
    if E is None or u_val is None:
        return cell(NOT_VALIDATED, source, note or "no finite E", S=S, E=E, u_val=u_val, unit=unit, **extra)
    ok = abs(E) <= u_val and not split
    return cell(VALIDATED if ok else NOT_VALIDATED, source, note, S=S, E=E, u_val=u_val, unit=unit, **extra)


def _scenes(entries: dict, kind: str):
    return [(n, e) for n, e in entries.items() if e.get("kind") == kind and e.get("status") != "error"]


def _point(entries: dict, rid: str, fid: str, kinds=("rft-predictions", "burrow", "foot-drag")):
    """(scene, its published-point entry) of the first scene giving fidelity fid's S for rid; a scene run with
    force mobilisation is skipped (the paper's law is rigid-plastic)."""
    for kind in kinds:
        for name, e in _scenes(entries, kind):
            p = ((e.get("metrics") or {}).get("published_points") or {}).get(rid)
            if p and fid in p.get("S", {}) and "mobilisation d_m" not in p.get("note", ""):
                return name, p
    return None, None


def _fidelity_point(entries: dict, rid: str, fid: str) -> dict:
    name, p = _point(entries, rid, fid)
    if p is None:
        return cell(NOT_COMPUTED, note="no scene of this run computes it")
    src = f"{name}: published_points.{rid}"
    if p["S"].get(fid) is None:
        return cell(NOT_VALIDATED, src, "never reached in this run" + (f" ({p['note']})" if p.get("note") else ""),
                    unit=p["unit"])
    # deterministic fidelity: u_num 0, u_input not estimated: u_val = u_D
    return judged(p["E"][fid], p["u_D"], src, "u_val = u_D (a deterministic model: u_num 0; u_input not estimated)",
                  S=p["S"][fid], unit=p["unit"])


def _rft_paper(entries: dict, row: str) -> dict:
    if row in KINEMATIC_ROWS:
        return cell(INPUT, "rft_model/kinematics.py", INPUT_NOTE)
    if row == "order_fig12":
        return _ordering(entries, "paper")
    return _fidelity_point(entries, row, "rft")


def _ordering(entries: dict, law: str) -> dict:
    for name, e in _scenes(entries, "rft-predictions"):
        checks = (((e.get("metrics") or {}).get("prediction_table") or {}).get("orderings") or {}).get(law)
        if not checks:
            continue
        margins = [c["margin_points"] for c in checks.values()]
        if any(m is None for m in margins):
            return cell(NOT_COMPUTED, f"{name}: prediction_table.orderings.{law}", "the calibration is not fitted")
        held = sum(bool(c["holds"]) for c in checks.values())
        worst = min(margins)
        return cell(VALIDATED if held == len(checks) else NOT_VALIDATED, f"{name}: prediction_table.orderings.{law}",
                    f"{held} of {len(checks)} orderings hold at 100 mm; worst margin {worst:+.1f} points of R_T "
                    "(a check: margin > 0 holds, no u_val)", S=worst, unit="points", held=held, checks=len(checks))
    return cell(NOT_COMPUTED, note="no rft_predictions scene in this run")


def _rft_calibrated(entries: dict, row: str) -> dict:
    if row in KINEMATIC_ROWS:
        return cell(INPUT, "rft_model/kinematics.py", INPUT_NOTE + " (the calibrated law moves the foot by the same theta(x))")
    if row == "order_fig12":
        return _ordering(entries, CALIBRATED_LAW)
    if row == "reversal_convergence_mm":
        return cell(NOT_COMPUTED, note="the DEM check holds the calibrated law against the DEM after each reversal "
                                       "(its section), not against the paper's convergence distance")
    s_mm = next(s for s, r in RT_ROWS.items() if r == row)
    for name, e in _scenes(entries, "rft-predictions"):
        d = ((((e.get("metrics") or {}).get("prediction_table") or {}).get("seed_distributions") or {})
             .get(CALIBRATED_LAW) or {}).get(f"45-FJ_{s_mm:.0f}mm")
        if not d or d.get("reference") != row:
            return cell(NOT_COMPUTED, f"{name}: prediction_table", "the calibration is not fitted or has too few seeds")
        split = bool(d.get("seed_split"))
        note = d.get("summary", "")
        return judged(d["E_mean_pct"], d["u_val_pct"],
                      f"{name}: prediction_table.seed_distributions.{CALIBRATED_LAW}.45-FJ_{s_mm:.0f}mm",
                      note, S=d["mean_pct"], unit="%", split=split, seed_split=split,
                      per_seed=d.get("per_seed_pct"))
    return cell(NOT_COMPUTED, note="no rft_predictions scene in this run")


def _fmu(entries: dict, row: str) -> dict:
    if row in KINEMATIC_ROWS:
        return cell(INPUT, "fmu/ (the C port of rft_model)", INPUT_NOTE + " (the FMU carries the same theta(x))")
    if row in RT_ROWS.values():
        return _fidelity_point(entries, row, "fmu")
    return cell(NOT_COMPUTED, note="no FMU scene computes it")


def _dem(entries: dict, row: str) -> dict:
    if row in RT_ROWS.values():
        return cell(NOT_COMPUTED, note="a DEM foot pair alone does not burrow: the coupled burrower's column")
    if row not in DEM_ROWS:
        return cell(NOT_COMPUTED, note="no DEM scene of this run holds the DEM to it")
    for name, e in _scenes(entries, "dem-reference"):
        m = e.get("metrics") or {}
        r = (m.get("experiment") or {}).get(DEM_ROWS[row])
        if not r or r.get("S") is None:
            return cell(NOT_COMPUTED, f"{name}: experiment.{DEM_ROWS[row]}", "not archived yet")
        u_num, u_D = r.get("u_num") or 0.0, r.get("u_D") or 0.0
        src = f"{name}: experiment.{DEM_ROWS[row]} (the archived reference set, {r.get('n')} pours)"
        c = judged(r["E"], math.hypot(u_num, u_D), src,
                   f"u_val = sqrt(u_num^2 + u_D^2), u_num {u_num:.2g} (seed scatter) and u_D {u_D:g}",
                   S=r["S"], unit=published(row).unit)
        if m.get("stale_runs"):
            c.update(verdict=STALE, note=f"{m['stale_runs']} archived DEM runs are stale; " + c["note"])
        return c
    return cell(NOT_COMPUTED, note="no dem_reference scene in this run (the archived reference set)")


def _coupled(entries: dict, hybrid_runs: list[dict], row: str) -> dict:
    if row not in COUPLED_SCENES:
        return cell(NOT_COMPUTED, note="the coupled burrower gives R_T only")
    scene = COUPLED_SCENES[row]
    ref = published(row)
    fresh = [(f"{n} (this run)", e.get("metrics") or {}, "fresh") for n, e in _scenes(entries, "hybrid-burrow")
             if n == scene]
    archived = [(f"{r['scene']} (archived)", r["metrics"], r.get("freshness", "stale")) for r in hybrid_runs
                if r.get("scene") == scene]
    for src, m, freshness in fresh + archived:
        tr = _finite(m.get("translation_ratio"))
        if tr is None:
            return cell(NOT_VALIDATED, src, "no R_T: the run did not complete a cycle")
        per = m.get("translation_ratio_per_cycle") or []
        note = (f"one pour, the last of {len(per)} cycles (each: {', '.join(f'{100 * x:.1f}' for x in per)} %); "
                "u_num not estimated, u_val = u_D")
        c = judged(100 * tr - ref.value, ref.tolerance, src, note, S=100 * tr, unit="%")
        if freshness != "fresh":
            c.update(verdict=STALE, note="the archive says this run is stale (its scene or code changed); " + note)
        return c
    return cell(NOT_COMPUTED, note=f"{scene} is neither in this run nor archived")


def _headline(rows: list[dict]) -> tuple[str, dict]:
    """One sentence: how many quantities each fidelity validates (of those it computes), and R_T's verdict."""
    counts, parts = {}, []
    for fid, _, short in FIDELITIES:
        verdicts = [r["cells"][fid]["verdict"] for r in rows]
        n = counts[fid] = {v: verdicts.count(v) for v in VERDICTS}
        computed = n[VALIDATED] + n[NOT_VALIDATED] + n[STALE]
        parts.append(f"{short} {n[VALIDATED]} of the {computed} it computes"
                     + (f" ({n[STALE]} stale)" if n[STALE] else ""))
    rt_ok = [f"{r['quantity']} by the {short}" for r in rows if r["id"] in RT_ROWS.values()
             for fid, _, short in FIDELITIES if r["cells"][fid]["verdict"] == VALIDATED]
    text = (f"Of the paper's {len(rows)} published quantities, each fidelity validates (|E| <= u_val): "
            + "; ".join(parts) + ". "
            + ("R_T is validated by no fidelity at either stroke." if not rt_ok
               else "R_T validated: " + "; ".join(rt_ok) + "."))
    return text, counts


def validation_matrix(entries: dict, hybrid_runs: list[dict] | None = None) -> dict:
    """The matrix of a run: {"fidelities", "rows": [{"id", "reference", "quantity", "D", "u_D", "unit",
    "sentence", "section", "cells": {fidelity: cell}}], "headline", "counts"}."""
    hybrid_runs = hybrid_runs or []
    rows = []
    for rid, ref_id, quantity in ROWS:
        ref = published(ref_id)
        cells = {"rft_paper": _rft_paper(entries, rid), "rft_calibrated": _rft_calibrated(entries, rid),
                 "fmu": _fmu(entries, rid), "dem": _dem(entries, rid), "coupled": _coupled(entries, hybrid_runs, rid)}
        rows.append({"id": rid, "reference": ref_id, "quantity": quantity, "D": ref.value, "u_D": ref.tolerance,
                     "unit": ref.unit, "kind": ref.kind, "section": ref.section, "sentence": ref.sentence,
                     "cells": cells})
    headline, counts = _headline(rows)
    return {"fidelities": [{"id": f, "title": t, "short": short} for f, t, short in FIDELITIES], "verdicts": list(VERDICTS),
            "rows": rows, "headline": headline, "counts": counts,
            "rule": "validated: |E| <= u_val, u_val = sqrt(u_num^2 + u_input^2 + u_D^2) (ASME V&V 20)"}
