"""Run a scene at each of its fidelities and compare them (the harness's core).

foot-drag scenes hold RFT (S) against DEM (D): theta(x) and the resistance per leg, aligned on the
displacement; at the loading reversal the comparison error, the mobilisation length of each, and the
burrower's R_T predicted with the DEM's mobilisation length (the chain DEM -> RFT -> free locomotion).
burrow scenes hold the FMU co-simulation against rft_model, its reference, and report each R_T.
Every fidelity's wall time is recorded: what accuracy costs in time.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd

from rft_model.calibrate import PAPER_RT_45FJ
from rft_model.designs import design
from rft_model.kinematics import fit_closing, fit_opening
from rft_model.locomotion import burrow
from rft_model.references import published

from . import runners
from .compare import (REVERSAL_WINDOW_MM, align, error_metrics, first_crossing, fit_ramp_mobilisation,
                      mobilisation_length, reversal_discrepancy)
from .scenes import Scene

#: Published DEM/experiment distances (Sec. 4.2) shown beside the fidelities' own (rft_model.references).
PAPER_DISTANCES_MM = {"dem_open_or_close": published("open_close_distance_dem_mm").value,
                      "exp_open_45FJ": published("open_distance_45FJ_mm").value,
                      "exp_close_45FJ": published("close_distance_45FJ_mm").value}
RUNNERS = {("foot-drag", "rft"): runners.rft_drag, ("foot-drag", "dem"): runners.dem_drag,
           ("burrow", "rft"): runners.rft_burrow, ("burrow", "fmu"): runners.fmu_burrow}


def _finite(v):
    return v if isinstance(v, (int, float)) and math.isfinite(v) else None


def _legs(df, leg):
    return df[df.leg == leg]


def compare_drag(scene: Scene, rft: pd.DataFrame, dem: pd.DataFrame) -> dict:
    d = design(scene.design)
    out = {"per_leg": []}
    for leg in sorted(set(rft.leg) & set(dem.leg)):
        r, m = _legs(rft, leg), _legs(dem, leg)
        th = align(r.displacement_mm, r.theta_deg, m.displacement_mm, m.theta_deg)
        fo = align(r.displacement_mm, r.resistance_N, m.displacement_mm, m.resistance_N)
        out["per_leg"].append({"leg": int(leg), "theta_deg": error_metrics(th), "resistance_N": error_metrics(fo)})
    first = _legs(dem, 0)
    rfirst = _legs(rft, 0)
    if scene.drag in ("opening", "reversal"):
        lvl = d.theta_max_deg - 1.0
        out["opening_distance_mm"] = {
            "dem": _finite(first_crossing(first.displacement_mm, first.theta_deg, lvl) - first.displacement_mm.iloc[0]),
            "rft": _finite(first_crossing(rfirst.displacement_mm, rfirst.theta_deg, lvl)),
            "paper_dem": PAPER_DISTANCES_MM["dem_open_or_close"], "paper_experiment_45FJ": PAPER_DISTANCES_MM["exp_open_45FJ"]}
        x = (first.displacement_mm - first.displacement_mm.iloc[0]).to_numpy() * 1e-3
        try:
            coeffs, res = fit_opening(x, np.radians(first.theta_deg.to_numpy()), d.theta_max_rad)
            out["dem_opening_fit"] = {"O": coeffs, "rms_residual_deg": math.degrees(res)}
        except (ValueError, RuntimeError) as e:
            out["dem_opening_fit"] = {"error": str(e)}
    if scene.drag in ("closing", "reversal"):
        leg = 0 if scene.drag == "closing" else 1
        m = _legs(dem, leg)
        x = (m.displacement_mm - m.displacement_mm.iloc[0]).to_numpy() * 1e-3
        try:
            coeffs, res = fit_closing(x, np.radians(m.theta_deg.to_numpy()))
            out["dem_closing_fit"] = {"C": coeffs, "rms_residual_deg": math.degrees(res)}
        except (ValueError, RuntimeError) as e:
            out["dem_closing_fit"] = {"error": str(e)}
        out["closed_angle_deg"] = {"dem_end": float(m.theta_deg.iloc[-max(1, len(m) // 7):].mean()),
                                   "rft_end": float(_legs(rft, leg).theta_deg.iloc[-1]), "design_theta_min": d.theta_min_deg}
    if scene.drag == "reversal":
        x_rev = scene.stroke_mm
        r1, m1 = _legs(rft, 1), _legs(dem, 1)
        al = align(r1.displacement_mm, r1.resistance_N, m1.displacement_mm, m1.resistance_N, n=401)
        rev = reversal_discrepancy(al, x_rev, REVERSAL_WINDOW_MM)
        before = float(_legs(dem, 0).resistance_N.iloc[-max(1, len(_legs(dem, 0)) // 10):].mean())
        after = float(m1.resistance_N.iloc[-max(1, len(m1) // 4):].mean())
        # resistance is positive against the motion on both legs: the x-force changed sign
        rev["dem_force_sign_change"] = bool(before > 0 and after > 0)
        lengths = {}
        for name, df in (("dem", dem), ("rft", rft)):
            leg1 = _legs(df, 1)
            lengths[name] = {f"{int(q * 100)}pct": _finite(mobilisation_length(leg1.displacement_mm, leg1.resistance_N,
                                                                                 x_rev, fraction=q))
                             for q in (0.5, 0.8, 0.95)}
        rev["mobilisation_length_mm"] = lengths
        fit = fit_ramp_mobilisation(m1.displacement_mm, m1.resistance_N, x_rev)
        rev["dem_mobilisation_fit"] = {"d_m_mm": _finite(fit["d_m"]), "F_ss_N": _finite(fit["F_ss"]),
                                       "rms_residual_N": _finite(fit["rms_residual"]),
                                       "law": "F = F_ss min(1, s/d_m), rft_model's mobilisation law"}
        dm = rev["dem_mobilisation_fit"]["d_m_mm"]
        if dm is not None and dm > 0:
            rt = {}
            for s_m, paper in sorted(PAPER_RT_45FJ.items()):
                rt[f"{s_m * 1e3:.0f}mm"] = {
                    "rft_with_dem_mobilisation": burrow(design(scene.design), s_m, mobilisation_m=dm * 1e-3).translation_ratio,
                    "paper_45FJ": paper}
            rev["translation_ratio_with_dem_mobilisation"] = rt
        out["reversal"] = rev
    return out


def compare_burrow(rft: pd.DataFrame, fmu: pd.DataFrame) -> dict:
    n = min(len(rft), len(fmu))
    a, b = rft.iloc[:n], fmu.iloc[:n]
    if not np.allclose(a.time_s, b.time_s, rtol=0, atol=1e-9):
        raise ValueError("rft and fmu were not sampled at the same instants")
    errs = {}
    for c in rft.columns:
        if c == "time_s":
            continue
        scale = max(float(np.max(np.abs(a[c]))), 1e-300)
        errs[c] = float(np.max(np.abs(a[c].to_numpy() - b[c].to_numpy())) / scale)
    return {"max_rel_error": errs, "worst": max(errs.values()),
            "translation_ratio": {"rft": rft.attrs["translation_ratio"], "fmu": fmu.attrs["translation_ratio"]}}


def run(scene: Scene, out_dir: Path, progress: bool = True) -> dict:
    """Run and compare one scene; writes <fidelity>.csv and comparison.json into out_dir."""
    out_dir.mkdir(parents=True, exist_ok=True)
    dfs, summary = {}, {"scene": scene.name, "kind": scene.kind, "design": scene.design,
                        "description": scene.description, "fidelities": {}}
    for fid in scene.fidelities:
        fn = RUNNERS[(scene.kind, fid)]
        df = fn(scene, out_dir / "dem", progress=progress) if fid == "dem" else fn(scene)
        dfs[fid] = df
        df.to_csv(out_dir / f"{fid}.csv", index=False)
        summary["fidelities"][fid] = {k: v for k, v in df.attrs.items() if isinstance(v, (int, float, str))}
    if scene.kind == "foot-drag" and {"rft", "dem"} <= set(dfs):
        summary["comparison"] = compare_drag(scene, dfs["rft"], dfs["dem"])
    if scene.kind == "burrow":
        if "rft" in dfs:
            summary["translation_ratio_rft"] = dfs["rft"].attrs["translation_ratio"]
            if scene.design == "45-FJ":
                summary["paper_translation_ratio"] = PAPER_RT_45FJ.get(round(scene.stroke_mm * 1e-3, 6))
        if {"rft", "fmu"} <= set(dfs):
            summary["comparison"] = compare_burrow(dfs["rft"], dfs["fmu"])
    walls = {f: v.get("wall_s") for f, v in summary["fidelities"].items()}
    if "rft" in walls and walls["rft"]:
        summary["wall_s_over_rft"] = {f: w / walls["rft"] for f, w in walls.items() if w}
    (out_dir / "comparison.json").write_text(json.dumps(summary, indent=1, default=float))
    return summary
