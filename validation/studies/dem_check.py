"""The DEM check of the calibrated law.  One DEM foot pair is driven through the legs
that the DEM-calibrated model predicts for a pair of 45-FJ at a 30 mm stroke over its last three periodic
cycles (``python -m rft_model pair-motion --law dem-calibrated --stroke-mm 30 --cycles 3``: push forward,
slip back), and its force and angle histories are compared with the calibrated law's and the paper law's
on the same legs: E = S - D (S the law, D the DEM) in each reversal window (validation.analysis.compare's one
definition: REVERSAL_WINDOW_MM after each reversal, reversal_discrepancy).

The derivation and the choices behind it: docs/dem.md, section validation.studies.dem_check.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd

from rft_model import design
from rft_model.dem_fit import legs
from rft_model.dem_law import CalibrationMissing, law_sets, predict
from rft_model.halfstroke import ANCHOR, PENETRATE, PairState, RftPairLaw
from rft_model.references import paper_period_s
from validation.analysis.compare import REVERSAL_WINDOW_MM, align, reversal_discrepancy
from validation.paths import CALIBRATION_FILE, DEM_ARCHIVE, DEM_ARCHIVE_RUNS
from validation.records import cache
from validation.records.dem_archive import archived_seeds, load_calibration, read_run
from validation.spec.plans import (
    CHECK_CASE,
    CHECK_DESIGN,
    CHECK_SEEDS,
    predicted_motion,
)

#: Points per leg of the law's history (its table is exact; this only samples it for the alignment).
LAW_POINTS_PER_LEG = 401


ALIGN_POINTS = 201


LAWS = ("dem-calibrated", "paper")


# --- the laws on the same legs -------------------------------------------------------------------------------
def law_history(law, legs_m, first_dir: int, theta_start_rad: float, s_at=None) -> list[dict]:
    """A pair law driven through prescribed legs from rest: per leg its mode and, at the displacements
    s_at[k] (m, within leg k; default a uniform grid), the resistance r (N, against the motion) and the
    angle theta (rad).  The law's own half-stroke tables (rft_model.locomotion / dem_law) give both."""
    st = PairState(theta_start_rad)
    out = []
    for k, L in enumerate(legs_m):
        direction = first_dir * (-1) ** k                  # the pair's own frame: +1 penetrates
        hs = law.start(st, direction, +1)
        s = np.linspace(0.0, L, LAW_POINTS_PER_LEG) if s_at is None else np.asarray(s_at[k], dtype=float)
        out.append({"leg": k, "mode": PENETRATE if direction > 0 else ANCHOR, "s_m": s,
                    "r_N": np.array([hs.force(float(x)) for x in s]),
                    "theta_rad": np.array([hs.theta_at(float(x)) for x in s])})
        st = hs.end_state(st, float(L))
    return out


def laws_for(calibration: dict):
    d = design(CHECK_DESIGN)
    return {"dem-calibrated": law_sets(calibration, d)[0], "paper": RftPairLaw(d)}


# --- the analysis ----------------------------------------------------------------------------------------------
def compare_run(dem_legs: list[dict], law_hists: dict) -> dict:
    """E per leg and law for one archived run (dem_legs: rft_model.dem_fit.legs of the run; law_hists: each
    law's law_history on the check's legs)."""
    out = {}
    for name, hist in law_hists.items():
        rows = []
        for lg, h in zip(dem_legs, hist):
            if lg["mode"] != h["mode"]:
                raise ValueError(f"leg {lg['leg']}: the DEM run moves {lg['mode']}, the predicted motion "
                                 f"{h['mode']}: not the check's legs")
            row = {"leg": lg["leg"], "mode": lg["mode"], "kind": "from rest" if lg["leg"] == 0 else "reversal",
                   "leg_mm": float(lg["s_m"][-1] * 1e3),
                   "window_mm": min(REVERSAL_WINDOW_MM, float(lg["s_m"][-1] * 1e3))}
            for q, sim, ref, scale in (("force_N", h["r_N"], lg["r_N"], 1.0),
                                       ("theta_deg", h["theta_rad"], lg["theta_rad"], 180.0 / math.pi)):
                al = align(h["s_m"] * 1e3, sim * scale, lg["s_m"] * 1e3, ref * scale, n=ALIGN_POINTS)
                d = reversal_discrepancy(al, 0.0, REVERSAL_WINDOW_MM)      # s = 0: the reversal
                row[q] = {k: d[k] for k in ("E_at_reversal", "mean_E_in_window", "mean_abs_E_in_window")}
            rows.append(row)
        out[name] = rows
    return out


def inputs(runs: Path | None = None) -> list[Path]:
    """Every file the check's analysis, histories and kinematics_sensitivity read: the calibration, the DEM
    reference summary, and the check case's archived runs (what a cache of their results is keyed on)."""
    folder = Path(runs or DEM_ARCHIVE_RUNS) / CHECK_CASE
    runs_files = sorted(p for p in folder.glob("*/*") if p.name in ("run.json", "table.csv.gz")) if folder.is_dir() else []
    return [Path(CALIBRATION_FILE), DEM_ARCHIVE / "summary.json", *runs_files]


def _archived(runs: Path | None, cal: dict, case: str | None) -> dict:
    """What analyse and histories both read: the predicted motion, the case, its archived seeds, each seed's
    DEM legs, and each law's history on those legs from rest (computed once per law, not per seed)."""
    runs = Path(runs or DEM_ARCHIVE_RUNS)
    motion = predicted_motion(cal)
    name = case or CHECK_CASE
    seeds = archived_seeds(runs, name)
    th0 = math.radians(motion["theta_start_deg"])
    return {"motion": motion, "case": name, "seeds": seeds,
            "dem": {s: legs(read_run(runs / name / str(s))) for s in seeds},
            "laws": {law: law_history(m, motion["legs_m"], motion["first_dir"], th0)
                     for law, m in laws_for(cal).items()} if seeds else {}}


def analyse(runs: Path | None = None, calibration: dict | None = None, case: str | None = None) -> dict:
    """The check from the archive: {"status": "not run yet" | "calibration needed" | "done", ...}; with
    runs, per law and leg the seeds' mean and sd of each E, and each seed's rows."""
    try:
        cal = calibration if calibration is not None else load_calibration()
    except CalibrationMissing as e:
        return {"status": "calibration needed", "note": f"{e}; the check's legs come from the calibration"}
    data = _archived(runs, cal, case)
    motion, name, seeds = data["motion"], data["case"], data["seeds"]
    base = {"case": name, "motion": {k: motion[k] for k in ("legs_m", "first_dir", "modes", "theta_start_deg")},
            "calibration_archive_digest": cal["archive_digest"], "window_mm": REVERSAL_WINDOW_MM,
            "seeds_planned": CHECK_SEEDS}
    if not seeds:
        return dict(base, status="not run yet", seeds=[],
                    note=f"no archived run of {name}; build it with `make dem-check`")
    per_seed = {str(seed): compare_run(data["dem"][seed], data["laws"]) for seed in seeds}
    summary = {}
    for law in data["laws"]:
        rows = []
        for j, first in enumerate(per_seed[str(seeds[0])][law]):
            row = {k: first[k] for k in ("leg", "mode", "kind", "leg_mm", "window_mm")}
            for q in ("force_N", "theta_deg"):
                row[q] = {}
                for m in ("E_at_reversal", "mean_E_in_window", "mean_abs_E_in_window"):
                    v = np.array([per_seed[str(s)][law][j][q][m] for s in seeds])
                    row[q][m] = {"mean": float(v.mean()), "sd": float(v.std(ddof=1)) if len(v) > 1 else None}
            rows.append(row)
        summary[law] = rows
    return dict(base, status="done", seeds=seeds, legs=summary, per_seed=per_seed)


def histories(runs: Path | None = None, calibration: dict | None = None, case: str | None = None) -> dict:
    """The force and angle histories the check compares, along the path the foot travelled (m, summed over
    the legs, so a reversal is a point on one axis): per archived seed the DEM's, and each law's on the same
    legs from rest.  {"travel_m": [...] per leg start, "dem": {seed: [leg...]}, "laws": {law: [leg...]}},
    each leg {"mode", "path_m", "r_N", "theta_rad"}; {} when the check has no archived run."""
    data = _archived(runs, calibration if calibration is not None else load_calibration(), case)
    if not data["seeds"]:
        return {}
    starts = np.concatenate([[0.0], np.cumsum(data["motion"]["legs_m"])[:-1]])

    def on_path(rows):
        return [{"mode": r["mode"], "path_m": starts[k] + np.asarray(r["s_m"]), "r_N": np.asarray(r["r_N"]),
                 "theta_rad": np.asarray(r["theta_rad"])} for k, r in enumerate(rows)]
    return {"travel_m": [float(x) for x in starts], "seeds": data["seeds"], "case": data["case"],
            "dem": {s: on_path(lg) for s, lg in data["dem"].items()},
            "laws": {law: on_path(h) for law, h in data["laws"].items()}}


def as_frame(result: dict) -> pd.DataFrame:
    """One row per law and leg: mean E of force and angle in the window (seeds' mean and sd)."""
    rows = []
    for law, legs_ in (result.get("legs") or {}).items():
        for r in legs_:
            rows.append({"law": law, "leg": r["leg"], "mode": r["mode"], "kind": r["kind"], "leg_mm": r["leg_mm"],
                         "window_mm": r["window_mm"],
                         **{f"{q}_{m}_{a}": r[q][m][a] for q in ("force_N", "theta_deg")
                            for m in ("E_at_reversal", "mean_E_in_window") for a in ("mean", "sd")}})
    return pd.DataFrame(rows)


def mean_abs_force_E(result: dict) -> dict:
    """Per law, the mean over the reversal legs (not the first leg from rest) of the seeds' mean |E| of the
    force in the window, N: the check's one figure of how close each law is to the DEM."""
    return {law: float(np.mean([r["force_N"]["mean_abs_E_in_window"]["mean"] for r in rows if r["kind"] == "reversal"]))
            for law, rows in (result.get("legs") or {}).items()}


#: The DEM reference's own kinematics of 45-FJ (the DEM archive's summary.json,
#: experiment_comparison: the mean over its pours), as design fields: (row id, factor to SI).
DEM_KINEMATICS = {"theta_min_rad": ("theta_min_45FJ", math.pi / 180.0),
                  "opening_distance_m": ("opening_distance_45FJ", 1e-3),
                  "closing_distance_m": ("closing_distance_45FJ", 1e-3)}


SENSITIVITY_STROKES_MM = (100.0, 30.0)


def dem_kinematics_design(summary: dict | None = None):
    """45-FJ with the kinematics the DEM reference measured (theta_min, opening and closing distance) in place
    of the experiment's (rft_model.designs): the foot the calibration's forces were measured on."""

    summary = summary if summary is not None else json.loads((DEM_ARCHIVE / "summary.json").read_text())
    rows = {r["id"]: r for r in summary.get("experiment_comparison", [])}
    missing = [rid for rid, _ in DEM_KINEMATICS.values() if rows.get(rid, {}).get("S") is None]
    if missing:
        raise ValueError(f"the DEM reference summary has no {', '.join(missing)}; build it with `make dem-reference`")
    return replace(design(CHECK_DESIGN), **{f: rows[rid]["S"] * k for f, (rid, k) in DEM_KINEMATICS.items()})


def kinematics_sensitivity(calibration: dict | None = None, summary: dict | None = None) -> list[dict]:
    """R_T of 45-FJ (periodic, ± u over the calibration's seeds) with the calibrated law on the experiment's
    kinematics (the prediction table's) and on the DEM reference's own (dem_kinematics_design), at
    SENSITIVITY_STROKES_MM: which way kinematics consistent with the DEM move the prediction.  Every input is
    the DEM archive or the design table; nothing is fitted to a published R_T."""
    cal = calibration if calibration is not None else load_calibration()
    out = []
    for name, d in (("experiment's (the prediction table)", design(CHECK_DESIGN)),
                    ("the DEM reference's", dem_kinematics_design(summary))):
        for st in SENSITIVITY_STROKES_MM:
            r, u = predict(d, st * 1e-3, paper_period_s(st), calibration=cal)
            out.append({"kinematics": name, "stroke_mm": st, "theta_min_deg": math.degrees(d.theta_min_rad),
                        "opening_distance_mm": d.opening_distance_m * 1e3, "closing_distance_mm": d.closing_distance_m * 1e3,
                        "translation_ratio": r.translation_ratio, "translation_ratio_u": u["translation_ratio_u"]})
    return out


def _as_lists(hist: dict) -> dict:
    """histories() with its arrays as lists (strict JSON)."""
    if not hist:
        return {}
    legs_ = lambda rows: [{k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in r.items()} for r in rows]
    return dict(hist, dem={str(s): legs_(rows) for s, rows in hist["dem"].items()},
                laws={law: legs_(rows) for law, rows in hist["laws"].items()})


def _result() -> dict:
    res = analyse()
    out = {"analysis": res}
    if res["status"] == "done":
        out.update(mean_abs_force_E_N=mean_abs_force_E(res), histories=_as_lists(histories()),
                   kinematics_sensitivity=kinematics_sensitivity())
    return out


def result() -> dict:
    """Everything the report shows of the check, as strict JSON: {"analysis": analyse()} and, once its runs
    are archived, per law the mean |E| of the force (N), the histories of its figure and the kinematics
    sensitivity.  Computed once per state of its inputs and code (records.cache)."""
    return result_reused()[0]


def result_reused(refresh: bool = False) -> tuple[dict, bool]:
    """(result(), True when it was read from the cache rather than computed now; refresh: computed now)."""
    return cache.lookup("dem-check", inputs(), _result, refresh=refresh)


README_BLOCK_NAME = "dem-check-table"


def readme_table(result: dict | None = None, sensitivity: list[dict] | None = None) -> str:
    """README.md's generated block of the check (the archive is its one source; a test holds the README to
    it): per leg and law, E = S - D of the force at the reversal and its mean in the window, and the mean E
    of the angle in the window, each the mean ± sd over the seeds; then kinematics_sensitivity (or the rows
    given)."""
    res = analyse() if result is None else result
    if res["status"] != "done":
        return f"Not run yet: {res['note']}."
    pm = lambda d, f: f"{d['mean']:{f}}" + ("" if d["sd"] is None else f" ± {d['sd']:{f}}")
    legs_txt = ", ".join(f"{x * 1e3:.1f}" for x in res["motion"]["legs_m"])
    out = [f"Generated by `python -m validation readme` from the archived runs of `{res['case']}` "
           f"({len(res['seeds'])} of {res['seeds_planned']} seeds; legs {legs_txt} mm from "
           f"{res['motion']['theta_start_deg']:.1f} deg, calibration {res['calibration_archive_digest']}). "
           f"E = S - D, mean ± sd over the seeds; window {res['window_mm']:g} mm after the reversal, clipped to the leg.",
           "", "| leg | law | leg length | E force at the reversal, N | mean E force in window, N | "
           "mean E angle in window, deg |", "| --- | --- | --- | --- | --- | --- |"]
    laws = list(res["legs"])
    for j in range(len(res["legs"][laws[0]])):
        for law in laws:
            r = res["legs"][law][j]
            out.append(f"| {r['leg']} ({r['kind']}, {r['mode']}) | {law} | {r['leg_mm']:.1f} mm | "
                       f"{pm(r['force_N']['E_at_reversal'], '.2f')} | {pm(r['force_N']['mean_E_in_window'], '.2f')} | "
                       f"{pm(r['theta_deg']['mean_E_in_window'], '.1f')} |")
    out += ["", "Mean |E| of the force over the reversal windows (legs 1 on): "
            + "; ".join(f"{law} {v:.2f} N" for law, v in mean_abs_force_E(res).items()) + "."]
    out += ["", "R_T of 45-FJ with the calibrated law on the experiment's kinematics and on the DEM reference's own "
            "(`kinematics_sensitivity`; periodic, ± u over the calibration's seeds):", "",
            "| kinematics | theta_min | opening distance | closing distance | stroke | R_T |", "| --- | --- | --- | --- | --- | --- |"]
    for r in kinematics_sensitivity() if sensitivity is None else sensitivity:
        u = "" if r["translation_ratio_u"] is None else f" ± {100 * r['translation_ratio_u']:.1f}"
        out.append(f"| {r['kinematics']} | {r['theta_min_deg']:.1f} deg | {r['opening_distance_mm']:.1f} mm | "
                   f"{r['closing_distance_mm']:.1f} mm | {r['stroke_mm']:g} mm | {100 * r['translation_ratio']:.1f}{u} % |")
    return "\n".join(out)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m validation check", description=__doc__.splitlines()[0])
    p.add_argument("--archive", type=Path, default=None, help="the archive's runs/ folder")
    p.add_argument("--legs", action="store_true", help="print only the predicted legs the case drives")
    a = p.parse_args(argv)
    try:
        out = predicted_motion() if a.legs else analyse(a.archive)
    except CalibrationMissing as e:
        print(f"python -m validation check: error: {e}; the check's legs come from the calibration "
              "(`make dem-calibration`)", file=sys.stderr)
        return 2
    print(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
