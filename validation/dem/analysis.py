"""Figures read off a foot run's table (Kim et al. 2023, Sec. 4.2): opening and closing distances, the
closed angle, the sign change of the force and its mobilisation length at the loading reversal."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd


def mean_theta_deg(df: pd.DataFrame) -> pd.Series:
    return 0.5 * (df["theta_left_deg"] + df["theta_right_deg"])


def smooth(series: pd.Series, df: pd.DataFrame, window_mm: float) -> pd.Series:
    """Centred running mean over ``window_mm`` of displacement (validation.compare.running_mean)."""
    from validation.compare import running_mean
    return pd.Series(running_mean(df["displacement_mm"], series, window_mm), index=series.index)


def first_crossing_mm(df: pd.DataFrame, mask: pd.Series) -> float:
    """Displacement of the first row where ``mask`` holds (NaN if never)."""
    hit = df.loc[mask.to_numpy(), "displacement_mm"]
    return float(hit.iloc[0]) if len(hit) else float("nan")


def opening_distance_mm(df: pd.DataFrame, theta_max_deg: float, tol_deg: float = 1.0) -> float:
    """Displacement at which both plates have reached theta_max - tol (the paper's 'fully open', Sec. 4.2)."""
    both = df[["theta_left_deg", "theta_right_deg"]].min(axis=1)
    return first_crossing_mm(df, both >= theta_max_deg - tol_deg)


def closed_angle_deg(df: pd.DataFrame, tail_fraction: float = 0.15) -> float:
    """The steady closed angle: mean plate angle over the last ``tail_fraction`` of the run."""
    n = max(1, int(len(df) * tail_fraction))
    return float(mean_theta_deg(df).iloc[-n:].mean())


def closing_distance_mm(df: pd.DataFrame, tol_deg: float = 1.0) -> float:
    """Displacement at which the mean plate angle first comes within tol of its steady closed angle."""
    theta = smooth(mean_theta_deg(df), df, 1.0)
    return first_crossing_mm(df, theta <= closed_angle_deg(df) + tol_deg)


def reversal_figures(df: pd.DataFrame, window_mm: float = 2.0, steady_fraction: float = 0.3) -> dict:
    """Around the first reversal: force sign change and mobilisation length (displacement after the reversal
    for the smoothed total force to reach 95 % of its steady value on the second leg; the harness's own
    definition, validation.compare.mobilisation_length)."""
    from validation.compare import mobilisation_length
    leg0, leg1 = df[df["leg"] == 0], df[df["leg"] == 1]
    if leg0.empty or leg1.empty:
        return {"force_sign_change_at_reversal": False, "mobilisation_length_mm": float("nan")}
    f0 = float(leg0["force_x_total_N"].iloc[-max(1, len(leg0) // 5):].mean())
    n_tail = max(1, int(len(leg1) * steady_fraction))
    f_steady = float(leg1["force_x_total_N"].iloc[-n_tail:].mean())
    s_rev = float(leg0["displacement_mm"].iloc[-1])
    mob = mobilisation_length(leg1["displacement_mm"], leg1["force_x_total_N"], s_rev, fraction=0.95,
                              steady_tail=steady_fraction, smooth_window=window_mm)
    return {
        "force_before_reversal_N": f0, "force_steady_after_reversal_N": f_steady,
        "force_sign_change_at_reversal": bool(np.sign(f0) != np.sign(f_steady) and f0 != 0 and f_steady != 0),
        "mobilisation_length_mm": mob if math.isfinite(mob) else float("nan"),
        "reversal_at_mm": s_rev,
    }
