"""What the closed joint changes: per design, the facts of the reference drag on the open-slot foot (the joint's
margin open at its fold end) beside the same drag on the closed-fold foot (the fold end closed, as the robot's
joint is built), each per pour, with its mean and sd over the pours and the experiment's band
(rft_model.references).  Both are "reference" cases of the plans; which one the plans flag as the reference
does not change this comparison.  A planned pour that is not archived is named so, never left out silently.
"""
from __future__ import annotations

from rft_model.references import published
from validation.analysis.dem_facts import _stats

#: The facts compared: the summary's key, its name in the tables and its unit.
JOINT_FACTS = (("theta_min_deg", "theta_min", "deg"), ("opening_distance_mm", "opening distance", "mm"),
               ("closing_distance_mm", "closing distance", "mm"), ("opening_O1_sign", "opening fit's O1 sign", ""),
               ("reopening_deg_20mm", "reopening 20 mm into the anchoring after a full close", "deg"))
#: The published point each fact of a design is read against (rft_model.references ids; "*" every design);
#: a fact without one has no band.
BANDS = {("45-FJ", "theta_min_deg"): "theta_min_FJ_deg", ("45-noFJ", "theta_min_deg"): "theta_min_45noFJ_deg",
         ("45-FJ", "opening_distance_mm"): "open_distance_45FJ_mm",
         ("45-FJ", "closing_distance_mm"): "close_distance_45FJ_mm",
         ("*", "opening_O1_sign"): "shape_opening_rapid_start"}
#: The legs a drag needs for the reopening fact: opening, closing, then the anchoring leg after the close.
REOPENING_LEGS = 3
FOLD_COLUMNS = (("open", "open-slot"), ("closed", "closed"))


def _band(design: str, key: str) -> dict | None:
    rid = BANDS.get((design, key)) or BANDS.get(("*", key))
    if rid is None:
        return None
    ref = published(rid)
    if key == "opening_O1_sign":
        return {"id": rid, "kind": "negative", "text": "O1 < 0 (rapid start)"}
    return {"id": rid, "kind": "band", "D": ref.value, "u_D": ref.tolerance, "unit": ref.unit}


def _column(planned: dict | None, case: dict | None, failed: dict, key: str, band: dict | None) -> dict | None:
    """One fold's column of one fact: each planned pour's value and status, the statistics over those with a
    value, and whether the mean (the band) or every pour (the sign) meets the experiment."""
    if planned is None:
        return None
    runs = {r["seed"]: r for r in (case or {}).get("runs", [])}
    pours = []
    for seed in planned["seeds"]:
        r = runs.get(seed)
        status = r["status"] if r else ("failed" if (planned["name"], seed) in failed else "not archived")
        pours.append({"seed": seed, "status": status, "value": (r["facts"].get(key) if r else None)})
    stats = _stats([p["value"] for p in pours if p["status"] in ("fresh", "stale")])
    col = {"case": planned["name"], "flagged": planned["reference"], "n_planned": len(planned["seeds"]),
           "n_archived": sum(p["status"] in ("fresh", "stale") for p in pours), "pours": pours, "stats": stats,
           "in_drag": key != "reopening_deg_20mm" or planned["legs"] >= REOPENING_LEGS, "meets_band": None}
    if band and stats["n"]:
        vals = [p["value"] for p in pours if p["value"] is not None]
        col["meets_band"] = (abs(stats["mean"] - band["D"]) <= band["u_D"] if band["kind"] == "band"
                             else all(v < 0 for v in vals))
    return col


def joint_change(summary: dict, planned: list[dict]) -> dict:
    """Per design with a reference case of each fold in the plans (``planned``: the summarised plans'
    reference-study cases as {"name", "design", "fold", "seeds", "legs", "reference"}), each fact of
    JOINT_FACTS on both folds, the closed-minus-open difference of the means and that difference in the
    open-slot pours' sd."""
    cases = {c["name"]: c for c in summary["cases"]}
    failed = {(f["case"], f["seed"]) for f in summary.get("failed_runs") or []}
    designs = []
    for design in dict.fromkeys(p["design"] for p in planned):
        by_fold = {}
        for col, fold in FOLD_COLUMNS:
            picks = [p for p in planned if p["design"] == design and p["fold"] == fold]
            by_fold[col] = max(picks, key=lambda p: p["reference"]) if picks else None
        if by_fold["open"] is None or by_fold["closed"] is None:
            continue
        rows = []
        for key, label, unit in JOINT_FACTS:
            band = _band(design, key)
            row = {"fact": key, "label": label, "unit": unit, "band": band,
                   **{col: _column(p, cases.get(p["name"]), failed, key, band) for col, p in by_fold.items()}}
            a, b = row["open"]["stats"]["mean"], row["closed"]["stats"]["mean"]
            row["closed_minus_open"] = None if a is None or b is None or key == "opening_O1_sign" else b - a
            sd = row["open"]["stats"]["sd"]
            diff = row["closed_minus_open"]
            row["closed_minus_open_sd"] = None if diff is None or not sd else diff / sd
            rows.append(row)
        designs.append({"design": design, "open_case": by_fold["open"]["name"],
                        "closed_case": by_fold["closed"]["name"], "rows": rows})
    return {"designs": designs}
