"""Alignment and metrics shared by every fidelity (after a runner, every DataFrame is treated alike).

Vocabulary of ASME V&V 20: the comparison error E = S - D of a simulation result S against reference
data D, on a common abscissa.  The loading reversal (the foot switches from anchoring to penetrating) gets
its own numbers, because RFT is known to fail there (paper Sec. 4.2: RFT starts substantially higher
than DEM and experiment after the reversal, converging at about 20 mm).
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

#: Window after the loading reversal over which the discrepancy is reported (paper Sec. 4.2: RFT and
#: measurements converge at about 20 mm).
REVERSAL_WINDOW_MM = 20.0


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


def mobilisation_length(x, force, x_reversal: float, fraction: float = 0.95, steady_tail: float = 0.25) -> float:
    """Displacement after the reversal for |force| to reach fraction of its steady value.

    The steady value is the mean |force| over the last steady_tail of the leg after the reversal.
    NaN if the force never gets there.
    """
    x, f = _clean(x, force)
    after = x >= x_reversal
    xa, fa = x[after] - x_reversal, np.abs(f[after])
    if xa.size < 4:
        return math.nan
    tail = xa >= (1.0 - steady_tail) * xa[-1]
    steady = float(np.mean(fa[tail]))
    return first_crossing(xa, fa, fraction * steady, rising=True)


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
           "mean_abs_E_in_window": float(np.mean(np.abs(after.E))),
           "mean_abs_E_after_window": float(np.mean(np.abs(rest.E))) if not rest.empty else math.nan,
           "window": window}
    return out
