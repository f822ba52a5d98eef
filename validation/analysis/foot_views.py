"""The top view of a DEM foot in its grains: which dumped frames show the foot closed and fully
open, which grains lie in the slab about the foot's mid-height, and the foot's outline in the x-y plane at a
frame (pure functions; validation.records.foot_views reads the dumps and writes what the archive keeps).

Geometry (liggghts_inputs/README.md, validation.run.meshes): x = travel, y = lateral; the intruder spans
x in [x_h - l, x_h], |y| <= w_c/2; each plate hangs from its hinge at (x_h, +-(w_c/2 + gap)) towards -x at its
angle theta, its thickness t on the outer side; a closed fold adds a wall x in [x_h - t, x_h] across each slot.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from validation.analysis.compare import CLOSED_TAIL_FRACTION, mean_theta_deg

#: The two frames of a view: the foot at its closed angle (theta_min) and at its full opening.
FRAMES = ("closed", "open")


def slab_mask(z_m: np.ndarray, d_m: np.ndarray, z_mid_m: float) -> np.ndarray:
    """The grains within one grain diameter (each grain's own) of the foot's mid-height: |z - z_mid| <= d."""
    return np.abs(np.asarray(z_m, dtype=float) - z_mid_m) <= np.asarray(d_m, dtype=float)


def closing_leg(df: pd.DataFrame, drive: str) -> pd.DataFrame | None:
    """The leg whose tail gives theta_min (analysis.dem_facts.run_facts): the first leg of a closing drive, the
    second of a reversal; None for an opening drive (it has no closing leg)."""
    legs = sorted(df["leg"].unique())
    if drive == "closing":
        return df[df["leg"] == legs[0]]
    if drive == "reversal" and len(legs) > 1:
        return df[df["leg"] == legs[1]]
    return None


def target_rows(df: pd.DataFrame, drive: str) -> dict:
    """What each frame shows, read off the table: "open" the row of the largest mean plate angle (its first);
    "closed" the rows whose mean angle theta_min averages (the tail CLOSED_TAIL_FRACTION of the closing leg,
    analysis.compare.closed_angle_deg) with theta_min, or, without a closing leg, the row of the smallest mean
    angle.  {"open": {"time_s", "theta_deg"}, "closed": {"t_lo_s", "t_hi_s", "theta_deg"}}."""
    theta = mean_theta_deg(df).to_numpy(dtype=float)
    t = df["time_s"].to_numpy(dtype=float)
    k = int(np.argmax(theta))
    out = {"open": {"time_s": float(t[k]), "theta_deg": float(theta[k])}}
    leg = closing_leg(df, drive)
    if leg is None or leg.empty:
        j = int(np.argmin(theta))
        out["closed"] = {"t_lo_s": float(t[j]), "t_hi_s": float(t[j]), "theta_deg": float(theta[j])}
    else:
        n = max(1, int(len(leg) * CLOSED_TAIL_FRACTION))
        tail = leg.iloc[-n:]
        out["closed"] = {"t_lo_s": float(tail["time_s"].iloc[0]), "t_hi_s": float(tail["time_s"].iloc[-1]),
                         "theta_deg": float(mean_theta_deg(tail).mean())}
    return out


def at_times(df: pd.DataFrame, times_s) -> dict[str, np.ndarray]:
    """The table linearly interpolated in time at ``times_s``: displacement, x, both plate angles, the leg of
    the nearest row."""
    t = df["time_s"].to_numpy(dtype=float)
    ts = np.asarray(times_s, dtype=float)
    out = {c: np.interp(ts, t, df[c].to_numpy(dtype=float))
           for c in ("displacement_mm", "x_mm", "theta_left_deg", "theta_right_deg")}
    near = np.clip(np.searchsorted(t, ts), 0, len(t) - 1)
    prev = np.clip(near - 1, 0, len(t) - 1)
    near = np.where(np.abs(t[prev] - ts) < np.abs(t[near] - ts), prev, near)
    out["leg"] = df["leg"].to_numpy()[near].astype(int)
    return out


def pick_frames(df: pd.DataFrame, drive: str, frame_times_s) -> dict[str, int]:
    """The index of each of FRAMES among the dumped frames (their drive times, s): "open" the frame nearest in
    time to the table's largest mean angle; "closed" of the frames inside theta_min's tail window the one whose
    mean angle is nearest theta_min (none inside: the frame nearest the window)."""
    ft = np.asarray(frame_times_s, dtype=float)
    if not len(ft):
        raise ValueError("no dumped frame to choose from (vtk_every_m = 0?)")
    rows = target_rows(df, drive)
    out = {"open": int(np.argmin(np.abs(ft - rows["open"]["time_s"])))}
    c = rows["closed"]
    inside = np.flatnonzero((ft >= c["t_lo_s"]) & (ft <= c["t_hi_s"]))
    if len(inside):
        at = at_times(df, ft[inside])
        theta = 0.5 * (at["theta_left_deg"] + at["theta_right_deg"])
        out["closed"] = int(inside[np.argmin(np.abs(theta - c["theta_deg"]))])
    else:
        gap = np.maximum(c["t_lo_s"] - ft, ft - c["t_hi_s"])
        out["closed"] = int(np.argmin(gap))
    return out


def _box(x0, y0, x1, y1) -> np.ndarray:
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=float)


def foot_outline_mm(geom: dict, hinge_x_mm: float, theta_left_deg: float, theta_right_deg: float) -> dict:
    """The foot's parts in the x-y plane (mm) as closed polygons (4 x 2 corner arrays): "intruder", "plate_left",
    "plate_right" and, for a closed fold, "fold_wall_left" / "fold_wall_right".  ``geom``: l_mm, t_mm, w_c_mm,
    gap_mm and fold_walls_mm ([[x_lo, y_lo, x_hi, y_hi], ...] in the intruder's frame, x from its hinge end)."""
    l, t, w, gap = geom["l_mm"], geom["t_mm"], geom["w_c_mm"], geom["gap_mm"]
    xh = float(hinge_x_mm)
    out = {"intruder": _box(xh - l, -0.5 * w, xh, 0.5 * w)}
    for side, sign, theta in (("left", 1.0, theta_left_deg), ("right", -1.0, theta_right_deg)):
        th = math.radians(theta)
        hinge = np.array([xh, sign * (0.5 * w + gap)])
        e_u = np.array([-math.cos(th), sign * math.sin(th)])       # along the plate, hinge to tip
        e_n = np.array([math.sin(th), sign * math.cos(th)])        # across it, outwards
        out[f"plate_{side}"] = np.array([hinge, hinge + l * e_u, hinge + l * e_u + t * e_n, hinge + t * e_n])
    for k, (x0, y0, x1, y1) in enumerate(geom.get("fold_walls_mm") or []):
        out[f"fold_wall_{'left' if y0 + y1 > 0 else 'right'}"] = _box(xh + x0, y0, xh + x1, y1)
    return out
