"""Alignment and metrics shared by every fidelity (after a runner, every DataFrame is treated alike), and
the figures read off a DEM foot run's table (Sec. 4.2; validation.analysis.dem_facts re-exports them): one
definition each of the closed angle, the steady force and the mobilisation length.

Vocabulary of ASME V&V 20: the comparison error E = S - D of a simulation result S against reference
data D, on a common abscissa.  The loading reversal (the foot switches from anchoring to penetrating) gets
its own numbers, because RFT is known to fail there (paper Sec. 4.2: RFT starts substantially higher
than DEM and experiment after the reversal, converging at about 20 mm).
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
from scipy.optimize import curve_fit

from rft_model.references import published

#: Window after the loading reversal over which the discrepancy is reported (paper Sec. 4.2: RFT and
#: measurements converge at about 20 mm).
REVERSAL_WINDOW_MM = published("reversal_convergence_mm").value
#: The steady force of a leg: its mean over the last STEADY_TAIL_FRACTION of the leg (choice of this project).
STEADY_TAIL_FRACTION = 0.3
#: The closed angle: the mean plate angle over the last CLOSED_TAIL_FRACTION of a closing leg (choice of this
#: project).
CLOSED_TAIL_FRACTION = 0.15


def tail_mean(values, fraction: float) -> float:
    """Mean of the last ``fraction`` of the rows (at least one row)."""
    v = np.asarray(values, dtype=float)
    n = max(1, int(len(v) * fraction))
    return float(np.mean(v[-n:]))


def steady_force(force, tail_fraction: float = STEADY_TAIL_FRACTION) -> float:
    """The steady value of a leg's force: its mean over the leg's last tail_fraction of rows."""
    return tail_mean(force, tail_fraction)


#: The end force of a run: the mean total x-force over the last END_TAIL_FRACTION of its last leg's rows (a
#: fact of the archived runs; the steady force of a leg is steady_force's longer window).
END_TAIL_FRACTION = 0.2


def end_force(df: pd.DataFrame) -> float:
    """The end force of a foot run's table (N): mean force_x_total_N over the last leg's END_TAIL_FRACTION."""
    last = df[df["leg"] == df["leg"].iloc[-1]]
    return tail_mean(last["force_x_total_N"], END_TAIL_FRACTION)


def _clean(x, y):
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.shape != y.shape or x.ndim != 1:
        raise ValueError("a curve needs x and y of equal length")
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    order = np.argsort(x, kind="stable")
    return x[order], y[order]


def align(x_sim, y_sim, x_ref, y_ref, n: int = 201):
    """Both curves on a common grid over the overlap of their abscissae: DataFrame x, S, D, E."""
    xs, ys = _clean(x_sim, y_sim)
    xr, yr = _clean(x_ref, y_ref)
    if xs.size < 2 or xr.size < 2:
        raise ValueError("each curve needs at least two finite points")
    lo, hi = max(xs[0], xr[0]), min(xs[-1], xr[-1])
    if not hi > lo:
        raise ValueError(f"the curves do not overlap (simulation {xs[0]:g}..{xs[-1]:g}, reference {xr[0]:g}..{xr[-1]:g})")
    x = np.linspace(lo, hi, n)
    S, Dv = np.interp(x, xs, ys), np.interp(x, xr, yr)
    return pd.DataFrame({"x": x, "S": S, "D": Dv, "E": S - Dv})


def error_metrics(aligned: pd.DataFrame) -> dict:
    """RMS, maximum and mean of E, and the RMS relative to the reference's range."""
    E = aligned["E"].to_numpy()
    rng = float(np.ptp(aligned["D"].to_numpy())) or float(np.max(np.abs(aligned["D"])) or 1.0)
    return {"rms_E": float(np.sqrt(np.mean(E**2))), "max_abs_E": float(np.max(np.abs(E))),
            "mean_E": float(np.mean(E)), "rms_E_over_range": float(np.sqrt(np.mean(E**2)) / rng)}


def first_crossing(x, y, level: float, rising: bool = True) -> float:
    """First abscissa at which y reaches level (linear interpolation), NaN if never."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    hit = (y >= level) if rising else (y <= level)
    idx = np.flatnonzero(hit)
    if idx.size == 0:
        return math.nan
    i = int(idx[0])
    if i == 0:
        return float(x[0])
    y0, y1 = y[i - 1], y[i]
    return float(x[i - 1] + (x[i] - x[i - 1]) * (level - y0) / (y1 - y0)) if y1 != y0 else float(x[i])


def running_mean(x, y, window: float):
    """Centred running mean of y over a window of x (rows about evenly spaced in x)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    if window <= 0 or x.size < 3:
        return y
    n = max(1, int(round(window / float(np.median(np.diff(x))))))
    return pd.Series(y).rolling(n, center=True, min_periods=1).mean().to_numpy()


def mobilisation_length(x, force, x_reversal: float, fraction: float = 0.95,
                        steady_tail: float = STEADY_TAIL_FRACTION,
                        smooth_window: float = 2.0) -> float:
    """Displacement after the reversal for the force to reach fraction of its steady value.

    The steady value is the mean force over the last steady_tail of the leg after the reversal; the force
    is taken with the sign of that steady value, so a force that still points the old way just after the
    reversal counts as not yet mobilised.  The force is smoothed over smooth_window (units of x) first,
    so that one noisy sample does not count as a crossing.  NaN if it never gets there.
    """
    xa, fa = _after_reversal(x, force, x_reversal, steady_tail)
    if xa.size < 4:
        return math.nan
    steady = steady_force(fa, steady_tail)
    return first_crossing(xa, running_mean(xa, fa, smooth_window), fraction * steady, rising=True)


def _after_reversal(x, force, x_reversal: float, steady_tail: float = STEADY_TAIL_FRACTION):
    """Displacement since the reversal and the force signed so that its steady value is positive."""
    x, f = _clean(x, force)
    after = x >= x_reversal
    xa, fa = x[after] - x_reversal, f[after]
    if xa.size and steady_force(fa, steady_tail) < 0:
        fa = -fa
    return xa, fa


def fit_ramp_mobilisation(x, force, x_reversal: float) -> dict:
    """Least-squares fit of rft_model's mobilisation law, F = F_ss min(1, s / d_m), to the force after the
    reversal (s = x - x_reversal, force signed as in mobilisation_length).  Returns d_m and F_ss (units of
    x and force) and the RMS residual.

    The fit uses the whole leg, so a slow drift of the steady force weighs less than in a 95 % length."""
    s, fa = _after_reversal(x, force, x_reversal)
    if s.size < 4 or s[-1] <= 0:
        return {"d_m": math.nan, "F_ss": math.nan, "rms_residual": math.nan}
    law = lambda ss, F_ss, d_m: F_ss * np.minimum(1.0, ss / d_m)
    p0 = (float(np.mean(fa[s >= 0.5 * s[-1]])), 0.2 * s[-1])
    try:
        (F_ss, d_m), _ = curve_fit(law, s, fa, p0=p0, bounds=([0.0, 1e-6 * s[-1]], [np.inf, 10 * s[-1]]))
    except RuntimeError:
        return {"d_m": math.nan, "F_ss": math.nan, "rms_residual": math.nan}
    res = fa - law(s, F_ss, d_m)
    return {"d_m": float(d_m), "F_ss": float(F_ss), "rms_residual": float(np.sqrt(np.mean(res**2)))}


def reversal_discrepancy(aligned: pd.DataFrame, x_reversal: float, window: float = REVERSAL_WINDOW_MM) -> dict:
    """E just after the reversal, its mean over the window, and outside it, with a relative version."""
    a = aligned
    after = a[(a.x >= x_reversal) & (a.x <= x_reversal + window)]
    rest = a[a.x > x_reversal + window]
    if after.empty:
        raise ValueError("no aligned points after the reversal")
    e0 = float(after.E.iloc[0])
    d0 = float(after.D.iloc[0])
    out = {"E_at_reversal": e0, "E_at_reversal_rel": e0 / d0 if d0 else math.nan,
           "mean_E_in_window": float(np.mean(after.E)),
           "mean_abs_E_in_window": float(np.mean(np.abs(after.E))),
           "mean_abs_E_after_window": float(np.mean(np.abs(rest.E))) if not rest.empty else math.nan,
           "window": window}
    return out


# ---------------------------------------------------------------------------------------------------------
# figures of a DEM foot run's table (validation.run.liggghts.read_table; Kim et al. 2023, Sec. 4.2)

def mean_theta_deg(df: pd.DataFrame) -> pd.Series:
    """The foot's angle: the mean of its two plates (a DEM table), or its theta_deg column (a runner's)."""
    if "theta_left_deg" in df:
        return 0.5 * (df["theta_left_deg"] + df["theta_right_deg"])
    return df["theta_deg"]


def smooth(series: pd.Series, df: pd.DataFrame, window_mm: float) -> pd.Series:
    """Centred running mean over ``window_mm`` of displacement."""
    return pd.Series(running_mean(df["displacement_mm"], series, window_mm), index=series.index)


def first_crossing_mm(df: pd.DataFrame, mask: pd.Series) -> float:
    """Displacement of the first row where ``mask`` holds (NaN if never)."""
    hit = df.loc[mask.to_numpy(), "displacement_mm"]
    return float(hit.iloc[0]) if len(hit) else float("nan")


def opening_distance_mm(df: pd.DataFrame, theta_max_deg: float, tol_deg: float = 1.0) -> float:
    """Displacement at which both plates have reached theta_max - tol (the paper's 'fully open', Sec. 4.2);
    a table with one angle per row (theta_deg, RFT's) has both plates at it."""
    both = df[["theta_left_deg", "theta_right_deg"]].min(axis=1) if "theta_left_deg" in df else df["theta_deg"]
    return first_crossing_mm(df, both >= theta_max_deg - tol_deg)


def closed_angle_deg(df: pd.DataFrame, tail_fraction: float = CLOSED_TAIL_FRACTION) -> float:
    """The steady closed angle: mean foot angle over the last ``tail_fraction`` of the run (or leg)."""
    return tail_mean(mean_theta_deg(df), tail_fraction)


def closing_distance_mm(df: pd.DataFrame, tol_deg: float = 1.0) -> float:
    """Displacement at which the mean plate angle first comes within tol of its steady closed angle."""
    theta = smooth(mean_theta_deg(df), df, 1.0)
    return first_crossing_mm(df, theta <= closed_angle_deg(df) + tol_deg)


def reversal_figures(df: pd.DataFrame, window_mm: float = 2.0, steady_fraction: float = STEADY_TAIL_FRACTION) -> dict:
    """Around the first reversal of a DEM table: the steady x-force before and after it, whether it changed
    sign, and the mobilisation length (displacement after the reversal for the smoothed total force to
    reach 95 % of its steady value on the second leg, mobilisation_length)."""
    leg0, leg1 = df[df["leg"] == 0], df[df["leg"] == 1]
    if leg0.empty or leg1.empty:
        return {"force_sign_change_at_reversal": False, "mobilisation_length_mm": float("nan")}
    f0 = steady_force(leg0["force_x_total_N"], steady_fraction)
    f_steady = steady_force(leg1["force_x_total_N"], steady_fraction)
    s_rev = float(leg0["displacement_mm"].iloc[-1])
    mob = mobilisation_length(leg1["displacement_mm"], leg1["force_x_total_N"], s_rev, fraction=0.95,
                              steady_tail=steady_fraction, smooth_window=window_mm)
    return {
        "force_before_reversal_N": f0, "force_steady_after_reversal_N": f_steady,
        "force_sign_change_at_reversal": bool(np.sign(f0) != np.sign(f_steady) and f0 != 0 and f_steady != 0),
        "mobilisation_length_mm": mob if math.isfinite(mob) else float("nan"),
        "reversal_at_mm": s_rev,
    }
