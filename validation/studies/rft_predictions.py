"""The RFT fidelity's predictions for the published scenes (paper Sec. 4.2-4.3), as DataFrames with
units in the column names.  Everything a report plots is computed here."""
from __future__ import annotations

import math
import time

import numpy as np
import pandas as pd

from rft_model import dem_fit, prediction
from rft_model.calibrate import PAPER_RT_45FJ, mobilisation_for_ratio
from rft_model.dem_law import CalibrationMissing, predict
from rft_model.designs import (
    CLOSE_DISTANCE_45FJ_M,
    DESIGNS,
    OPEN_DISTANCE_45FJ_M,
    SCALING_ASSUMPTION,
    design,
)
from rft_model.forces import StageForces, stage_path
from rft_model.headlines import EFFECTS_MOBILISATION_MM
from rft_model.locomotion import COMPLIANCE_BAND_N_PER_M, burrow
from rft_model.prediction import calibrated_key
from rft_model.references import BURROWER_RUNS, as_records, paper_period_s, published
from rft_model.workmap import (
    PAPER_OPTIMUM_60MM_DEG,
    crossover_stroke_mm,
    optimum_at,
    optimum_theta_max,
)
from validation.analysis import against
from validation.analysis.uncertainty import fit_diagnostics, seed_distribution
from validation.paths import CALIBRATION_FILE, DEM_ARCHIVE_RUNS
from validation.records import cache, dem_archive

#: Published points this fidelity is held against, each with its sentence (rft_model.references; the raw
#: curves are not published).  Kim et al. 2023.
PUBLISHED = [r for r in as_records() if r["id"] in ("open_distance_45FJ_mm", "close_distance_45FJ_mm",
                                                     "workmap_optimum_60mm_deg", "workmap_60_beats_45_mm",
                                                     "RT_45FJ_100mm_pct", "RT_45FJ_30mm_pct")]

STROKES_MM = (30.0, 100.0)
MOBILISATION_MM = (0.0, 5.0, 10.0, 20.0)
#: Drive periods of the two published runs (Sec. 4.3), stroke mm -> s.
PERIOD_S = {s: paper_period_s(s) for s in STROKES_MM}


def work_map_table(n_theta: int = 61, n_stroke: int = 60):
    """Fig. 11: net work of one foot on a theta_max (20-80 deg) x stroke (10-150 mm) grid."""
    th = np.linspace(20.0, 80.0, n_theta)
    st = np.linspace(10.0, 150.0, n_stroke)
    best, interior, W = optimum_theta_max(th, st)
    grid = pd.DataFrame({"theta_max_deg": np.repeat(th, len(st)), "stroke_mm": np.tile(st, len(th)),
                         "net_work_mJ": W.ravel() * 1e3})
    opt = pd.DataFrame({"stroke_mm": st, "optimal_theta_max_deg": best, "optimum_inside_grid": interior})
    crossover = crossover_stroke_mm(45.0, 60.0)
    return grid, opt, {"optimal_theta_max_at_60mm_deg": optimum_at(60.0),
                       "paper_optimal_theta_max_at_60mm_deg": PAPER_OPTIMUM_60MM_DEG,
                       "stroke_where_60_beats_45_mm": crossover,
                       "paper_stroke_where_60_beats_45_mm": published("workmap_60_beats_45_mm").value}


def stage_force_table(name: str = "45-FJ", distance_mm: float = 100.0, n: int = 201):
    """Fig. 10: theta(x) and forces along opening, closing and reversal drags (one foot and pair)."""
    d = design(name)
    rows = []
    for kind in ("opening", "closing", "reversal"):
        p = stage_path(d, kind, distance_mm * 1e-3, n)
        rows.append(pd.DataFrame({"design": name, "drag": kind, "displacement_mm": p["x_m"] * 1e3,
                                  "theta_deg": np.degrees(p["theta_rad"]), "force_foot_N": p["force_plate_N"],
                                  "force_pair_N": p["force_pair_N"], "force_over_Fc": p["force_norm"]}))
    return pd.concat(rows, ignore_index=True)


def translation_ratio_table():
    """R_T of all six designs at 30 and 100 mm, mobilisation off and on (5, 10, 20 mm)."""
    rows = []
    for name, d in DESIGNS.items():
        for s in STROKES_MM:
            for dm in MOBILISATION_MM:
                r = burrow(d, s * 1e-3, PERIOD_S[s], mobilisation_m=dm * 1e-3, trajectory=False)
                paper = PAPER_RT_45FJ.get(s * 1e-3) if name == "45-FJ" else None
                rows.append({"design": name, "stroke_mm": s, "mobilisation_mm": dm,
                             "translation_ratio": r.translation_ratio,
                             "translation_ratio_paper_window": r.translation_ratio_paper_window,
                             "cycles_to_periodic": r.cycles_to_periodic,
                             "mean_power_W": r.mean_power_W,
                             "paper_translation_ratio": paper if paper is not None else math.nan})
    return pd.DataFrame(rows)


def prediction_table(rt: pd.DataFrame | None = None) -> dict:
    """The prediction table (rft_model.prediction, its one generator) with the project's own calibration (its calibrated columns a note while the calibration is not fitted).
    rt: translation_ratio_table(), whose paper-law runs (the same calls) are reused."""
    runs = None if rt is None else {
        (r.design, float(r.stroke_mm), round(float(r.mobilisation_mm), 9)):
            (float(r.translation_ratio), float(r.translation_ratio_paper_window)) for r in rt.itertuples()}
    return prediction.prediction_table(*dem_archive.calibration_status(), paper_runs=runs)


def seed_distributions(table: dict) -> dict:
    """Each calibrated law's R_T per seed as a distribution ({law: {design_strokemm: ...}}, points of R_T),
    held against the paper's R_T where the row has one (validation.analysis.uncertainty)."""
    out = {}
    for key in table["laws"]:
        if key not in prediction.CALIBRATED_LAWS:
            continue
        for r in table["rows"]:
            c = r["laws"].get(key)
            if not c or not c.get("translation_ratio_per_seed"):
                continue
            ref = BURROWER_RUNS.get(r["stroke_mm"], (None,))[0] if r["design"] == "45-FJ" else None
            point = published(ref) if ref else None
            out.setdefault(key, {})[f"{r['design']}_{r['stroke_mm']:.0f}mm"] = seed_distribution(
                [100.0 * x for x in c["translation_ratio_per_seed"]], c["seeds"], 100.0 * c["translation_ratio"],
                reference=ref or "", D_pct=point.value if point else None, u_D_pct=point.tolerance if point else None)
    return out


def calibration_fit() -> dict:
    """What the archived calibration's fit can say (bounds, exactly determined fits), or its status."""
    cal, status = dem_archive.calibration_status()
    return fit_diagnostics(cal) if cal is not None else {"note": status}


def readme_text() -> str:
    """README.md's generated block of the prediction table: scene()'s table (recomputed in full whenever the
    code or the calibration changed; read from the cache otherwise)."""
    return prediction.markdown(scene()[0]["prediction_table"])


def _finite(v):
    return v if isinstance(v, (int, float)) and math.isfinite(v) else None


def _scene() -> dict:
    """Every table of the scene as CSV text ({name: text}), the prediction table and the scene's figures,
    and the wall time it took."""
    t0 = time.perf_counter()
    tables = {}
    grid, opt, wm = work_map_table()
    tables["workmap_grid"], tables["workmap_optimum"] = grid, opt
    tables["stage_forces"] = stage_force_table()
    tables["translation_ratios"] = rt = translation_ratio_table()
    pred = prediction_table(rt)
    tables["prediction"] = prediction_frame(pred)
    tables["effects_45FJ"] = effects_table(rt, pred)
    tables["mobilisation_calibration"] = cal = mobilisation_calibration()
    tables["trajectory_45FJ_100mm"] = trajectory_table()
    kin, kin_meta = kinematics_check()
    tables["designs"] = kin
    ratios = {f"{r.design}_{r.stroke_mm:.0f}mm_dm{r.mobilisation_mm:.0f}mm": float(r.translation_ratio)
              for r in rt.itertuples()}
    # differences from the published points, each published number read from its one home
    diff = {"optimum_theta_max_60mm_deg": wm["optimal_theta_max_at_60mm_deg"] - PAPER_OPTIMUM_60MM_DEG,
            "stroke_60_beats_45_mm": wm["stroke_where_60_beats_45_mm"] - wm["paper_stroke_where_60_beats_45_mm"]}
    for s_m, paper in sorted(PAPER_RT_45FJ.items()):
        diff[f"RT_45FJ_{s_m * 1e3:.0f}mm_rigid_plastic"] = ratios[f"45-FJ_{s_m * 1e3:.0f}mm_dm0mm"] - paper
    calib = {f"{r.stroke_mm:.0f}mm": _finite(float(r.mobilisation_mm_reproducing_it)) for r in cal.itertuples()}
    metrics = {"scene": "rft_predictions", "kind": "rft-predictions", "work_map": wm, "kinematics": kin_meta,
               "published": PUBLISHED, "translation_ratio": ratios, "minus_published": diff,
               "mobilisation_mm_reproducing_published": calib,
               "published_points": against.rft_predictions_block(wm, ratios),
               "published_checks": against.rft_orderings(rt, opt),
               "prediction_table": {k: pred[k] for k in ("calibration", "orderings", "minus_published_points",
                                                        "mobilisation_mm", "compliance_band_n_per_m", "laws")}
                                   | {"rows": {f"{r['design']}_{r['stroke_mm']:.0f}mm": r for r in pred["rows"]},
                                      "seed_distributions": seed_distributions(pred)},
               "calibration_fit": calibration_fit()}
    return {"csv": {name: df.to_csv(index=False) for name, df in tables.items()}, "prediction_table": pred,
            "metrics": metrics, "wall_s": time.perf_counter() - t0}


def inputs() -> tuple[list, dict]:
    """What scene() reads besides its code: the calibration file, and (the calibrated cells' note while it is
    missing) how many seeds the DEM archive holds for every calibration case."""
    n = len(dem_fit.complete_seeds(dem_archive.seeds_by_case(DEM_ARCHIVE_RUNS, dem_fit.CALIBRATION_CASES)))
    return [CALIBRATION_FILE], {"archived_calibration_seeds": n}


def scene(refresh: bool = False) -> tuple[dict, bool]:
    """(_scene()'s value as strict JSON, True when it was read from the one cache rather than computed now):
    computed once per state of the calibration and of the code that shapes it (records.cache, recipe
    "rft-predictions")."""
    files, spec = inputs()
    return cache.lookup("rft-predictions", files, _scene, spec, refresh=refresh)


def prediction_frame(table: dict) -> pd.DataFrame:
    """The prediction table as one row per (design, stroke, law): the CSV the report reads."""
    rows = []
    for r in table["rows"]:
        for key, c in r["laws"].items():
            rows.append({"design": r["design"], "stroke_mm": r["stroke_mm"], "law": key,
                         "law_title": table["laws"][key],
                         **{k: (math.nan if c[k] is None else c[k]) for k in
                            ("translation_ratio", "translation_ratio_u", "translation_ratio_paper_window",
                             "translation_ratio_paper_window_u")},
                         "note": c["note"], "paper_translation_ratio": (math.nan if r["paper_translation_ratio"] is None
                                                                        else r["paper_translation_ratio"])})
    return pd.DataFrame(rows)


def effects_table(rt: pd.DataFrame, pred: dict | None = None) -> pd.DataFrame:
    """R_T of 45-FJ at 30 and 100 mm with the optional effects (periodic and over the paper's
    cycle window from rest): the paper law rigid-plastic (rigid and at both ends of the stated compliance
    band) and with one d_m; the DEM-calibrated law when its calibration is archived (a row saying it
    is not, otherwise).  rt: translation_ratio_table() (its rigid rows are reused); pred: the prediction
    table (prediction_table()), whose calibrated 45-FJ cells are reused rather than computed again."""
    rows = []
    for s in STROKES_MM:
        paper = PAPER_RT_45FJ.get(s * 1e-3)
        for dm in EFFECTS_MOBILISATION_MM:
            g = rt[(rt.design == "45-FJ") & (rt.stroke_mm == s) & (rt.mobilisation_mm == dm)]
            if len(g):
                rows.append({"law": "paper", "stroke_mm": s, "mobilisation_mm": dm, "compliance_n_per_m": math.nan,
                             "translation_ratio": float(g.translation_ratio.iloc[0]),
                             "translation_ratio_paper_window": float(g.translation_ratio_paper_window.iloc[0]),
                             "translation_ratio_u": math.nan, "paper_translation_ratio": paper, "note": ""})
            for k in COMPLIANCE_BAND_N_PER_M if dm == 0 else ():     # the band on the rigid-plastic law
                r = burrow(design("45-FJ"), s * 1e-3, PERIOD_S[s], compliance_n_per_m=k, trajectory=False)
                rows.append({"law": "paper", "stroke_mm": s, "mobilisation_mm": dm, "compliance_n_per_m": k,
                             "translation_ratio": r.translation_ratio,
                             "translation_ratio_paper_window": r.translation_ratio_paper_window,
                             "translation_ratio_u": math.nan, "paper_translation_ratio": paper, "note": ""})
        for k in (None,) + COMPLIANCE_BAND_N_PER_M:
            row = {"law": "dem-calibrated", "stroke_mm": s, "mobilisation_mm": math.nan,
                   "compliance_n_per_m": math.nan if k is None else k, "paper_translation_ratio": paper}
            try:
                c = _calibrated_cell(pred, s, k)
                if c is not None:
                    if c["translation_ratio"] is None:
                        raise CalibrationMissing(c["note"])
                    row.update(translation_ratio=c["translation_ratio"],
                               translation_ratio_paper_window=c["translation_ratio_paper_window"],
                               translation_ratio_u=(math.nan if c["translation_ratio_u"] is None
                                                    else c["translation_ratio_u"]),
                               note=c.get("note") or "")
                else:
                    r, u = predict(design("45-FJ"), s * 1e-3, PERIOD_S[s], compliance_n_per_m=k)
                    row.update(translation_ratio=r.translation_ratio,
                               translation_ratio_paper_window=r.translation_ratio_paper_window,
                               translation_ratio_u=(math.nan if u["translation_ratio_u"] is None
                                                    else u["translation_ratio_u"]),
                               note="provisional: one seed, no uncertainty" if u["calibration_provisional"] else "")
            except CalibrationMissing as e:
                row.update(translation_ratio=math.nan, translation_ratio_paper_window=math.nan,
                           translation_ratio_u=math.nan, note=str(e))
                rows.append(row)
                break
            rows.append(row)
    return pd.DataFrame(rows)


def _calibrated_cell(pred: dict | None, stroke_mm: float, k):
    """The prediction table's calibrated 45-FJ cell at this stroke and compliance (None: not in it)."""
    if pred is None:
        return None
    key = "dem_calibrated" if k is None else calibrated_key(k)
    for r in pred["rows"]:
        if r["design"] == "45-FJ" and r["stroke_mm"] == stroke_mm:
            return r["laws"].get(key)
    return None


def mobilisation_calibration():
    """The d_m that reproduces each published R_T of 45-FJ (Sec. 4.3), by root finding."""
    d = design("45-FJ")
    out = []
    for s_m, target in sorted(PAPER_RT_45FJ.items()):
        dm = mobilisation_for_ratio(d, s_m, target, PERIOD_S[s_m * 1e3])
        out.append({"stroke_mm": s_m * 1e3, "paper_translation_ratio": target,
                    "mobilisation_mm_reproducing_it": dm * 1e3 if dm is not None else math.nan})
    return pd.DataFrame(out)


def trajectory_table(name: str = "45-FJ", stroke_mm: float = 100.0, mobilisation_mm: float = 0.0,
                     n_cycles: int = 8):
    """The paper's 8-cycle run (Sec. 4.3): positions, angles and forces in time."""
    r = burrow(design(name), stroke_mm * 1e-3, PERIOD_S.get(stroke_mm, PERIOD_S[100.0]), mobilisation_m=mobilisation_mm * 1e-3,
               n_cycles=n_cycles)
    return pd.DataFrame({"time_s": r.t_s, "actuator_extension_mm": r.actuator_extension_m * 1e3,
                         "x_front_mm": r.x_front_m * 1e3, "x_rear_mm": r.x_rear_m * 1e3,
                         "x_body_mm": r.x_body_m * 1e3, "theta_front_deg": np.degrees(r.theta_front_rad),
                         "theta_rear_deg": np.degrees(r.theta_rear_rad), "force_front_N": r.force_front_N,
                         "force_rear_N": r.force_rear_N, "actuator_force_N": r.actuator_force_N})


def kinematics_check():
    """The 45-FJ calibration against the published distances, and F_c, RF_2, RF_4 of every design."""
    rows = []
    for name, d in DESIGNS.items():
        F = StageForces(d)
        rows.append({"design": name, "theta_min_deg": d.theta_min_deg, "theta_max_deg": d.theta_max_deg,
                     "opening_distance_mm": d.opening_distance_m * 1e3,
                     "closing_distance_mm": d.closing_distance_m * 1e3,
                     "distances_published": name == "45-FJ",
                     "RF2_open_pair_N": F.RF2_N, "RF4_closed_pair_N": F.RF4_N, "F_c_foot_N": F.F_c_N})
    return pd.DataFrame(rows), {"published_open_mm": OPEN_DISTANCE_45FJ_M * 1e3,
                                "published_close_mm": CLOSE_DISTANCE_45FJ_M * 1e3,
                                "assumption": SCALING_ASSUMPTION}
