"""A scene's fidelities against each other: foot-drag RFT (S) against DEM (D), theta(x) and the resistance
per leg aligned on the displacement, the loading reversal's discrepancy and mobilisation lengths (Sec. 4.2);
burrow rft_model against the FMU, its reference (Sec. 4.3)."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from rft_model.calibrate import PAPER_RT_45FJ
from rft_model.designs import design
from rft_model.kinematics import fit_closing, fit_opening
from rft_model.locomotion import burrow
from rft_model.references import published
from validation.analysis.compare import (
    REVERSAL_WINDOW_MM,
    align,
    closed_angle_deg,
    error_metrics,
    fit_ramp_mobilisation,
    mobilisation_length,
    opening_distance_mm,
    reversal_discrepancy,
    steady_force,
)
from validation.spec.scenes import Scene

#: Published DEM/experiment distances (Sec. 4.2) shown beside the fidelities' own (rft_model.references).
PAPER_DISTANCES_MM = {"dem_open_or_close": published("open_close_distance_dem_mm").value,
                      "exp_open_45FJ": published("open_distance_45FJ_mm").value,
                      "exp_close_45FJ": published("close_distance_45FJ_mm").value}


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
        out["opening_distance_mm"] = {
            "dem": _finite(opening_distance_mm(first, d.theta_max_deg) - first.displacement_mm.iloc[0]),
            "rft": _finite(opening_distance_mm(rfirst, d.theta_max_deg) - rfirst.displacement_mm.iloc[0]),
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
        out["closed_angle_deg"] = {"dem_end": closed_angle_deg(m),
                                   "rft_end": float(_legs(rft, leg).theta_deg.iloc[-1]), "design_theta_min": d.theta_min_deg}
    if scene.drag == "reversal":
        x_rev = scene.stroke_mm
        r1, m1 = _legs(rft, 1), _legs(dem, 1)
        al = align(r1.displacement_mm, r1.resistance_N, m1.displacement_mm, m1.resistance_N, n=401)
        rev = reversal_discrepancy(al, x_rev, REVERSAL_WINDOW_MM)
        before = steady_force(_legs(dem, 0).resistance_N)
        after = steady_force(m1.resistance_N)
        # resistance is positive against the motion on both legs: the x-force changed sign
        rev["dem_resistance_before_reversal_N"] = before
        rev["dem_resistance_after_reversal_N"] = after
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
