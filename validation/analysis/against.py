"""Each scene against its references: the paper's published points and a lab's own data sets.

Vocabulary of ASME V&V 20: E = S - D, the comparison error of a simulation result S (a fidelity) against
the reference D, with u_D the reference's standard uncertainty (a published point's tolerance, the paper's
or a stated reading tolerance; a lab data set's stated uncertainty).  u_num of a fidelity is given where it
is known (not yet: the DEM's seed scatter comes with the DEM reference set); u_input is not estimated.  So
|E| <= u_D says only that the comparison cannot tell S from D at the reference's own uncertainty.

Every entry is in the published point's own unit (mm, deg, %), so that a gate can hold E to its u_D
(scenes: ``"value": "u_D"``).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from rft_model.designs import design
from rft_model.forces import StageForces
from rft_model.references import BURROWER_RUNS, published
from validation.analysis.compare import (
    REVERSAL_WINDOW_MM,
    align,
    closed_angle_deg,
    error_metrics,
    opening_distance_mm,
)
from validation.spec.dem import drag_depth_m
from validation.spec.importers import import_dataset, load_dataset


def _finite(v):
    return float(v) if isinstance(v, (int, float, np.floating)) and math.isfinite(v) else None


def entry(ref_id: str, S: dict, note: str = "") -> dict:
    """One published point held against each fidelity's S (in the point's unit): D, u_D, E per fidelity."""
    r = published(ref_id)
    S = {f: _finite(v) for f, v in S.items()}
    out = {"quantity": r.quantity, "D": r.value, "u_D": r.tolerance, "unit": r.unit, "kind": r.kind,
           "tolerance_source": r.tolerance_source, "tolerance_reason": r.tolerance_reason, "section": r.section,
           "sentence": r.sentence, "S": S, "E": {f: (v - r.value if v is not None else None) for f, v in S.items()},
           "within_u_D": {f: (abs(v - r.value) <= r.tolerance if v is not None else None) for f, v in S.items()}}
    if note:
        out["note"] = note
    return out


def rft_predictions_block(wm: dict, ratios: dict) -> dict:
    """The RFT predictions scene: the work map's optimum and crossover, R_T without mobilisation."""
    out = {"workmap_optimum_60mm_deg": entry("workmap_optimum_60mm_deg", {"rft": wm["optimal_theta_max_at_60mm_deg"]}),
           "workmap_60_beats_45_mm": entry("workmap_60_beats_45_mm", {"rft": wm["stroke_where_60_beats_45_mm"]})}
    for s_mm, (rt_id, _) in sorted(BURROWER_RUNS.items()):
        v = ratios.get(f"45-FJ_{s_mm:.0f}mm_dm0mm")
        out[rt_id] = entry(rt_id, {"rft": v * 100 if v is not None else None},
                           note="the quasi-static burrower without force mobilisation (rigid-plastic)")
    return out


def burrow_block(scene, dfs: dict) -> dict:
    """A burrow scene at one of the paper's runs: each fidelity's R_T against the robot's (Sec. 4.3)."""
    if scene.design != "45-FJ" or scene.stroke_mm not in BURROWER_RUNS:
        return {}
    rt_id = BURROWER_RUNS[scene.stroke_mm][0]
    note = (f"after {scene.n_cycles} cycles from rest, as the paper's run" if scene.n_cycles else "")
    if scene.mobilisation_mm:
        note += f"; force mobilisation d_m = {scene.mobilisation_mm:g} mm"
    e = entry(rt_id, {f: df.attrs.get("translation_ratio", math.nan) * 100 for f, df in dfs.items()},
              note=note.lstrip("; "))
    # the body travel the published R_T stands for over this run (R_T = D_b / D_s, Eq. 1)
    e["D_body_travel_mm"] = e["D"] / 100 * scene.n_cycles * scene.stroke_mm
    e["u_D_body_travel_mm"] = e["u_D"] / 100 * scene.n_cycles * scene.stroke_mm
    return {rt_id: e}


def _starts_closed(scene, df) -> bool:
    d = design(scene.design)
    return abs(float(df.theta_deg.iloc[0]) - d.theta_min_deg) < 0.5


def convergence_mm(aligned: pd.DataFrame, x_reversal: float, fraction: float = 0.1) -> float | None:
    """Distance after the reversal from which |E| stays within fraction of |D| (the paper's "converging",
    Sec. 4.2); None if it never does."""
    a = aligned[aligned.x >= x_reversal]
    if a.empty:
        return None
    scale = float(np.mean(np.abs(a.D.to_numpy()[-max(1, len(a) // 4):]))) or 1.0
    bad = np.flatnonzero(np.abs(a.E.to_numpy()) > fraction * scale)
    if bad.size == 0:
        return 0.0
    if bad[-1] == len(a) - 1:
        return None
    return float(a.x.to_numpy()[bad[-1] + 1] - x_reversal)


def drag_block(scene, dfs: dict) -> dict:
    """A foot drag: distances to open, the closed angle, and the statement on the loading reversal."""
    out = {}
    d = design(scene.design)
    if scene.drag in ("opening", "reversal") and scene.design == "45-FJ":
        S, closed_start = {}, True
        for f, df in dfs.items():
            first = df[df.leg == 0]
            closed_start &= _starts_closed(scene, first)
            S[f] = opening_distance_mm(first, d.theta_max_deg) - float(first.displacement_mm.iloc[0])
        note = "" if closed_start else ("not comparable: the scene starts the foot above its closed angle, the "
                                        "published distance is from closed to open")
        if closed_start:
            out["open_distance_45FJ_mm"] = entry("open_distance_45FJ_mm", S, note=f"within 1 deg of {d.theta_max_deg:g} deg")
            out["open_close_distance_dem_mm"] = entry("open_close_distance_dem_mm", S)
        else:
            out["open_distance_45FJ_mm"] = entry("open_distance_45FJ_mm", {f: None for f in S}, note=note)
    if scene.drag in ("closing", "reversal"):
        leg = 0 if scene.drag == "closing" else 1
        ref = "theta_min_FJ_deg" if d.flexible_joint else f"theta_min_{d.theta_max_deg:.0f}noFJ_deg"
        S = {}
        for f, df in dfs.items():
            m = df[df.leg == leg]
            S[f] = closed_angle_deg(m) if len(m) else None
        short = scene.stroke_mm < published("close_distance_45FJ_mm").value
        out[ref] = entry(ref, S, note=("the closing leg is shorter than the published closing distance: the foot "
                                       "need not be closed yet" if short else "the closed angle of validation.analysis.compare"))
    if scene.drag == "reversal" and {"rft", "dem"} <= set(dfs):
        r1, m1 = dfs["rft"][dfs["rft"].leg == 1], dfs["dem"][dfs["dem"].leg == 1]
        al = align(r1.displacement_mm, r1.resistance_N, m1.displacement_mm, m1.resistance_N, n=401)
        out["reversal_convergence_mm"] = entry(
            "reversal_convergence_mm", {"rft": convergence_mm(al, scene.stroke_mm)},
            note="RFT (S) against DEM here, where the paper holds RFT against DEM and experiment: the distance "
                 "after the reversal from which |E| stays within 10 % of the DEM's force")
    return out


def fidelity_force_over_Fc(scene, df: pd.DataFrame, window_mm) -> tuple[np.ndarray, float]:
    """A fidelity's resistance as the paper's Sec. 3.1 presents a measurement: the intruder's force
    removed and the rest divided by its mean over the data set's closed window.  The intruder's force is the
    fidelity's own where it reports one (DEM: resistance_intruder_N), else RFT's (w_c h z alpha_x, Eq. 4-5)."""
    if "resistance_intruder_N" in df:          # the DEM measures its intruder's share itself
        feet = (df.resistance_N - df.resistance_intruder_N).to_numpy()
    else:
        d = design(scene.design).with_(depth_m=drag_depth_m(scene))
        feet = df.resistance_N.to_numpy() - StageForces(d).intruder_N
    lo, hi = window_mm
    win = (df.displacement_mm >= lo) & (df.displacement_mm <= hi)
    F_c = float(np.mean(feet[win.to_numpy()])) if win.any() else math.nan
    return feet / F_c, F_c


def lab_block(scene, dfs: dict, out_dir: Path) -> dict:
    """Every lab data set the scene names, imported, aligned on the path travelled and held against each
    fidelity: E metrics of theta (video) or F/F_c (force sensor), with the data set's u_D."""
    out = {}
    for path in scene.references:
        ds = load_dataset(path)
        ref = import_dataset(ds)
        ref.to_csv(out_dir / f"reference_{ds.name}.csv", index=False)
        q = ds.quantity
        block = {"file": Path(path).name, "kind": ds.kind, "synthetic": ds.synthetic, "description": ds.description,
                 "quantity": q, "unit": "deg" if q == "theta_deg" else "1", "u_D": ds.u_D, "per_fidelity": {}}
        if q == "force_over_Fc":
            block["F_c_N"] = ref.attrs["F_c_N"]
        for f, df in dfs.items():
            if q == "theta_deg":
                S = df.theta_deg.to_numpy()
            else:
                S, F_c = fidelity_force_over_Fc(scene, df, ds.extra["F_c_window_mm"])
            try:
                al = align(df.displacement_mm, S, ref.displacement_mm, ref[q])
            except ValueError as e:
                block["per_fidelity"][f] = {"error": str(e)}
                continue
            m = error_metrics(al)
            m["rms_E_over_u_D"] = m["rms_E"] / ds.u_D if ds.u_D else None
            if scene.drag == "reversal":
                x_rev = scene.stroke_mm
                win = al[(al.x >= x_rev) & (al.x <= x_rev + REVERSAL_WINDOW_MM)]
                if not win.empty:
                    m["E_at_reversal"] = float(win.E.iloc[0])
                    m["mean_abs_E_in_window"] = float(np.mean(np.abs(win.E)))
                m["convergence_mm"] = convergence_mm(al, x_rev)
            if q == "force_over_Fc":
                m["F_c_N"] = F_c
            block["per_fidelity"][f] = m
            al.to_csv(out_dir / f"E_{ds.name}_{f}.csv", index=False)
        out[ds.name] = block
    return out


def warnings(scene, metrics: dict) -> list[str]:
    """Sentences on figures of a scene that are not to be trusted as they stand."""
    out = []
    c = metrics.get("comparison", {})
    rev = c.get("reversal") or {}
    fit = rev.get("dem_mobilisation_fit") or {}
    dm = fit.get("d_m_mm")
    if dm is not None and scene.kind == "foot-drag" and dm > scene.stroke_mm:
        out.append(f"The DEM mobilisation fit's d_m of {dm:.1f} mm is longer than the {scene.stroke_mm:g} mm leg it "
                   "was fitted on: the force never levels off within the data, so d_m is an extrapolation, and the "
                   "R_T predicted with it is not trustworthy.")
    for fid, lengths in (rev.get("mobilisation_length_mm") or {}).items():
        if lengths.get("95pct") is None:
            out.append(f"{fid}: the force does not reach 95 % of its steady value within the leg: no mobilisation "
                       "length.")
    if rev.get("E_at_reversal") is not None and rev.get("dem_resistance_after_reversal_N"):
        d0 = rev["E_at_reversal"] / rev["E_at_reversal_rel"] if rev.get("E_at_reversal_rel") else None
        if d0 is not None and abs(d0) < 0.1 * abs(rev["dem_resistance_after_reversal_N"]):
            out.append(f"E at the reversal relative to D ({rev['E_at_reversal_rel']:.3g}) divides by the DEM force at "
                       f"the reversal, {d0:.3g} N, which passes through zero there: read E in N, not relative.")
    for name, fitkey in (("opening", "dem_opening_fit"), ("closing", "dem_closing_fit")):
        f = c.get(fitkey) or {}
        if "error" in f:
            out.append(f"The DEM {name} fit failed: {f['error']}")
    if c.get("dem_opening_fit", {}).get("O") and c["dem_opening_fit"]["O"][0] > 0:
        out.append("The DEM opening curve is convex (fitted O1 > 0): the paper's opening rises fastest at first "
                   f"(O1 < 0; Sec. {published('shape_opening_rapid_start').section}).")
    return out


def check(ref_id: str, margin: float | None, observed: str) -> dict:
    """An ordering, statement or shape the paper states, held as a check: ``margin`` > 0 means it holds
    (in the unit the observed sentence names), so that a gate can hold it with op '>' 0."""
    r = published(ref_id)
    m = _finite(margin)
    return {"quantity": r.quantity, "form": r.form, "kind": r.kind, "section": r.section, "sentence": r.sentence,
            "margin": m, "holds": (m > 0) if m is not None else None, "observed": observed}


def rft_orderings(rt: pd.DataFrame, opt: pd.DataFrame) -> dict:
    """The paper's orderings (Sec. 4.2-4.3) on the RFT burrower's R_T table and the work map's optimum."""
    out = {}
    for dm, g in rt[rt.stroke_mm == 100.0].groupby("mobilisation_mm"):
        r = dict(zip(g.design, g.translation_ratio * 100))
        others = max(v for k, v in r.items() if k != "45-FJ")
        out[f"order_45FJ_best_dm{dm:g}mm"] = check(
            "order_45FJ_best", r["45-FJ"] - others,
            f"d_m {dm:g} mm: 45-FJ {r['45-FJ']:.1f} %, best other {others:.1f} % (margin in points)")
        diffs = {a: r[f"{a}-FJ"] - r[f"{a}-noFJ"] for a in (30, 45, 60)}
        out[f"order_FJ_beats_noFJ_dm{dm:g}mm"] = check(
            "order_FJ_beats_noFJ", min(diffs.values()),
            f"d_m {dm:g} mm: FJ - noFJ " + ", ".join(f"{a} deg {v:+.1f}" for a, v in diffs.items()) + " points")
    g = rt[(rt.design == "45-FJ") & (rt.mobilisation_mm == 0.0)]
    r = dict(zip(g.stroke_mm, g.translation_ratio * 100))
    out["order_longer_stroke_larger_RT"] = check(
        "order_longer_stroke_larger_RT", r[100.0] - r[30.0], f"45-FJ, d_m 0: {r[100.0]:.1f} % at 100 mm, {r[30.0]:.1f} % at 30 mm")
    inside = opt[opt.optimum_inside_grid]
    steps = np.diff(inside.optimal_theta_max_deg.to_numpy())
    out["order_longer_stroke_larger_theta_max"] = check(
        "order_longer_stroke_larger_theta_max", float(steps.min()) if steps.size else None,
        f"optimum theta_max from {inside.optimal_theta_max_deg.min():.1f} to {inside.optimal_theta_max_deg.max():.1f} deg "
        f"over strokes {inside.stroke_mm.min():.0f}-{inside.stroke_mm.max():.0f} mm; smallest step (deg)")
    return out


def shape_checks(comparison: dict) -> dict:
    """The curve shapes the paper names, on the DEM's fitted coefficients (never as invented curves)."""
    out = {}
    O = (comparison.get("dem_opening_fit") or {}).get("O")
    if O:
        out["shape_opening_rapid_start"] = check("shape_opening_rapid_start", -O[0] / 1e3,
                                                 f"fitted O1 = {O[0]:.4g} rad/m^2 (the paper's shape: O1 < 0); margin -O1 in 1000 rad/m^2")
        out["shape_opening_quadratic"] = check("shape_opening_quadratic", O[1],
                                               f"fitted O2 = {O[1]:.4g} rad/m (rising at the start: O2 > 0)")
    C = (comparison.get("dem_closing_fit") or {}).get("C")
    if C:
        out["shape_closing_exponential"] = check("shape_closing_exponential", -C[1] / 1e3,
                                                 f"fitted C2 = {C[1]:.4g} 1/m (an exponential decay: C2 < 0); margin -C2 in 1000/m")
    return out
