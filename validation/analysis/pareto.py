"""What a point of a cost ladder is worth: its curves on a common grid, its errors against the finest DEM
run and the published points, one scalar per ladder, and the Pareto front of error against cost."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from rft_model.references import published
from validation.analysis.compare import REVERSAL_WINDOW_MM, mean_theta_deg
from validation.spec.ladders import load_ladder

#: The published points of the reversal ladder: (fact, reference id) (Sec. 4.1, 4.2).
REVERSAL_FACTS = tuple(tuple(f) for f in load_ladder("reversal")["published_facts"])


#: The burrower ladder's published point.
BURROW_RT_ID = load_ladder("burrow-30mm")["published"]
#: The finest coupled run of the burrower ladder (its other points are held to it).
FINEST_COUPLED_SCENE = load_ladder("burrow-30mm")["coupled_scenes"][0]


#: Grid of the curve comparison along the path, mm.
GRID_STEP_MM = load_ladder("reversal")["grid_step_mm"]


def drag_curve(table: pd.DataFrame, first_dir: int) -> pd.DataFrame:
    """A DEM-format foot table as path s (mm), leg, mean plate angle (deg) and resistance (N, against the
    motion)."""
    direction = np.where(table["leg"] % 2 == 0, first_dir, -first_dir)
    return pd.DataFrame({"s_mm": table["displacement_mm"].to_numpy(), "leg": table["leg"].to_numpy(),
                         "theta_deg": mean_theta_deg(table).to_numpy(),
                         "resistance_N": (-direction * table["force_x_total_N"]).to_numpy()})


def on_grid(curve: pd.DataFrame, grid: np.ndarray) -> pd.DataFrame:
    s = curve["s_mm"].to_numpy()
    order = np.argsort(s, kind="stable")
    return pd.DataFrame({"s_mm": grid, **{k: np.interp(grid, s[order], curve[k].to_numpy()[order])
                                           for k in ("theta_deg", "resistance_N")}})


def curve_errors(curve: pd.DataFrame, finest: pd.DataFrame, reversal_mm: float) -> dict:
    """RMS of E = S - D of the angle (deg) and the resistance (N) against the finest DEM's mean, in the
    reversal window and on the steady branches."""
    c = on_grid(curve, finest["s_mm"].to_numpy())
    s = finest["s_mm"].to_numpy()
    window = (s >= reversal_mm) & (s <= reversal_mm + REVERSAL_WINDOW_MM)
    out = {}
    for key, name in (("theta_deg", "theta_rms_deg"), ("resistance_N", "force_rms_N")):
        E = c[key].to_numpy() - finest[key].to_numpy()
        out[name] = {"reversal": float(np.sqrt(np.mean(E[window] ** 2))),
                     "steady": float(np.sqrt(np.mean(E[~window] ** 2))),
                     "all": float(np.sqrt(np.mean(E ** 2)))}
    return out


def published_errors(facts: dict) -> dict:
    """E = S - D of each published point of the reversal ladder, E / u_D, and their RMS (the ladder's
    scalar error against the experiment)."""
    out, ratios = {}, []
    for fact, rid in REVERSAL_FACTS:
        ref = published(rid)
        S = facts.get(fact)
        if S is None or not math.isfinite(S):
            out[rid] = {"S": None, "E": None, "E_over_u_D": None}
            continue
        E = S - ref.value
        ratio = E / ref.tolerance if ref.tolerance else None
        out[rid] = {"S": S, "D": ref.value, "u_D": ref.tolerance, "E": E, "E_over_u_D": ratio}
        if ratio is not None:
            ratios.append(ratio)
    out["rms_E_over_u_D"] = float(np.sqrt(np.mean(np.square(ratios)))) if len(ratios) == len(REVERSAL_FACTS) else None
    return out


def scalar_reversal(p: dict) -> float | None:
    e = p["error"].get("vs_finest_dem")
    return e["force_rms_N"]["all"] if e else None


def scalar_published(p: dict) -> float | None:
    return p["error"]["vs_published"].get("rms_E_over_u_D")


def scalar_burrow(p: dict) -> float | None:
    return abs(p["error"]["vs_published"][BURROW_RT_ID]["E"])


def scalar_burrow_vs_coupled(p: dict) -> float | None:
    e = p["error"].get("vs_finest_dem")
    return abs(e["E_points"]) if e else None


def pareto_front(points: list[dict], scalar) -> list[str]:
    """Settings on the front of error against wall time: each cheaper than every point with an error as small
    or smaller (stale points are kept off)."""
    ok = [(p["wall_s"], scalar(p), p["setting"]) for p in points
          if not p.get("stale") and p.get("wall_s") and scalar(p) is not None and math.isfinite(scalar(p))]
    front, best = [], math.inf
    for wall, err, setting in sorted(ok):
        if err < best:
            front.append(setting)
            best = err
    return front


def panels(metrics: dict) -> list[dict]:
    """The ladder's figure, one entry per panel: its axis label, each point's error and error bar (None where
    it has none; the bar is the seeds' u) and the settings on its Pareto front, in the points' order."""
    pts = metrics["pareto"]
    if metrics["ladder"] == "reversal":
        axes = [("resistance: RMS of E against the finest DEM, N", scalar_reversal,
                 lambda p: (p.get("error_bar") or {}).get("force_rms_N")),
                ("published points: RMS of E / u_D", scalar_published, lambda p: None)]
    else:
        bar = lambda p: (p.get("error_bar") or {}).get("translation_ratio_pct")
        axes = [("|R_T - published R_T|, points", scalar_burrow, bar),
                (f"|R_T - R_T of {FINEST_COUPLED_SCENE}|, points", scalar_burrow_vs_coupled, bar)]
    return [{"label": label, "error": [scalar(p) for p in pts], "error_bar": [bar(p) for p in pts],
             "front": pareto_front(pts, scalar)} for label, scalar, bar in axes]
