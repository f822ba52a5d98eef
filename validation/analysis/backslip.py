"""Backslip per half-stroke: what R_T measures, each fidelity's against the experiment's and the
DEM burrower's, in mm of backslip and in points of R_T.

R_T = 1 - (s_ext + s_con) / D_s (Eq. 1, Sec. 4.3: the anchoring pair's slip back over each half-stroke, s_ext
and s_con, over the stroke D_s); in the periodic state both half-strokes slip alike, so a periodic R_T stands
for a backslip s = D_s (1 - R_T) / 2 per half-stroke, and a millimetre of it is 200 / D_s points of R_T.
"""
from __future__ import annotations

import math

#: The design the experiment's R_T is published for at both strokes (Sec. 4.3, Fig. 12).
DESIGN = "45-FJ"


def backslip_mm(translation_ratio: float, stroke_mm: float) -> float:
    """The backslip per half-stroke (mm) that a periodic R_T (a fraction) stands for: D_s (1 - R_T) / 2."""
    return stroke_mm * (1.0 - translation_ratio) / 2.0


def points_per_mm(stroke_mm: float) -> float:
    """Points of R_T per mm of backslip per half-stroke at this stroke: 200 / D_s."""
    return 200.0 / stroke_mm


def _diff(s: float | None, d: float | None, stroke_mm: float) -> dict:
    """E = S - D in mm of backslip and in points of R_T (a larger backslip is a smaller R_T)."""
    if s is None or d is None:
        return {"mm": None, "points": None}
    return {"mm": s - d, "points": -(s - d) * points_per_mm(stroke_mm)}


def _dem_burrower(summary: dict | None, stroke_mm: float) -> dict:
    """The DEM burrower's cases of DESIGN at this stroke, by foot: backslip mean, sd, se, n, R_T mean."""
    out = {}
    for c in (summary or {}).get("cases", []):
        if c.get("design") != DESIGN or c.get("stroke_mm") != stroke_mm:
            continue
        b, n = c["backslip_mm"], c["n_seeds"]
        se = b["sd"] / math.sqrt(n) if b.get("sd") is not None and n > 1 else None
        out[c["foot"]] = {"name": c["name"], "n": n, "n_planned": c.get("n_seeds_planned"), "mean_mm": b["mean"],
                          "sd_mm": b["sd"], "se_mm": se, "fresh": c.get("fresh"),
                          "translation_ratio": c["translation_ratio"]["mean"]}
    return out


def backslip_comparison(prediction: dict, burrower_summary: dict | None = None,
                        coupled_runs: list[dict] | None = None) -> dict:
    """Per stroke of DESIGN in the prediction table (rft_model.prediction.prediction_table): the experiment's
    backslip, each law's (with its standard uncertainty over the calibration's seeds), each archived coupled
    run's, the DEM burrower's per foot; each fidelity's E against the experiment and against the DEM burrower's
    folding foot; the folding foot against each locked control (E and its standard error)."""
    out = []
    for row in (r for r in prediction.get("rows", []) if r["design"] == DESIGN):
        s_mm = row["stroke_mm"]
        rt_d = row.get("paper_translation_ratio")
        d = None if rt_d is None else backslip_mm(rt_d, s_mm)
        dem = _dem_burrower(burrower_summary, s_mm)
        fold = dem.get("folding") or {}
        ref = fold.get("mean_mm")
        fidelities = []
        for key, title in prediction.get("laws", {}).items():
            cell = row["laws"].get(key) or {}
            rt, u = cell.get("translation_ratio"), cell.get("translation_ratio_u")
            s = None if rt is None else backslip_mm(rt, s_mm)
            fidelities.append({"fidelity": title, "kind": "rft", "backslip_mm": s, "translation_ratio": rt,
                               "u_mm": None if u is None else u * s_mm / 2.0, "note": cell.get("note", ""),
                               "E_experiment": _diff(s, d, s_mm), "E_dem_burrower": _diff(s, ref, s_mm)})
        for run in (coupled_runs or []):
            m = run.get("metrics", {})
            if m.get("design") != DESIGN or m.get("stroke_mm") != s_mm or m.get("translation_ratio") is None:
                continue
            s = backslip_mm(m["translation_ratio"], s_mm)
            fidelities.append({"fidelity": f"coupled ({run['scene']}, last cycle)", "kind": "coupled",
                               "backslip_mm": s, "translation_ratio": m["translation_ratio"], "u_mm": None,
                               "note": "" if run.get("freshness") == "fresh" else f"archive {run.get('freshness')}",
                               "E_experiment": _diff(s, d, s_mm), "E_dem_burrower": _diff(s, ref, s_mm)})
        controls = []
        for foot in ("locked-open", "locked-closed"):
            lk = dem.get(foot) or {}
            if ref is None or lk.get("mean_mm") is None:
                controls.append({"foot": foot, "folding_minus_locked_mm": None, "se_mm": None, "z": None})
                continue
            se = (None if fold.get("se_mm") is None or lk.get("se_mm") is None
                  else math.hypot(fold["se_mm"], lk["se_mm"]))
            e = ref - lk["mean_mm"]
            controls.append({"foot": foot, "folding_minus_locked_mm": e, "se_mm": se,
                             "z": None if not se else e / se})
        out.append({"stroke_mm": s_mm, "experiment_backslip_mm": d, "experiment_translation_ratio": rt_d,
                    "points_per_mm": points_per_mm(s_mm), "fidelities": fidelities, "dem_burrower": dem,
                    "folding_against_locked": controls})
    return {"design": DESIGN, "rows": out}
