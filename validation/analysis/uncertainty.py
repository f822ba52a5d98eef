"""A figure computed per seed as a distribution (each seed's value, mean, sd, standard error, and u_val of
ASME V&V 20 against a published point, with a seed-split flag), and what a calibration fit's parameters can
say (a parameter on a bound has no quoted uncertainty; a fit with as many parameters as levels is exactly
determined)."""
from __future__ import annotations

import math

import numpy as np

from rft_model.dem_fit import D_BOUNDS_M, LAMBDA_BOUNDS_M

#: A cluster boundary: the largest gap between sorted seed values is a split when it is more than this
#: many times the wider cluster's own range (choice of this project: two tight groups far apart).
SPLIT_GAP_OVER_RANGE = 2.0
#: A parameter within this fraction of its bound interval of a bound sits on it (the optimiser's tolerance).
ON_BOUND_REL = 1e-6
#: Two travel levels closer than this are one level, mm (the planned levels are 10 mm or more apart).
LEVEL_TOLERANCE_MM = 1.0
#: The mobilisation law's parameter names per side, in the calibration's order, with their bounds (m).
MOBILISATION_PARAMETERS = (("d_0_m", D_BOUNDS_M), ("d_inf_m", D_BOUNDS_M), ("lambda_m", LAMBDA_BOUNDS_M))
STEADY_PARAMETERS = ("c0_N", "c1_N")


def _clusters(values: list[float]) -> list[list[float]] | None:
    """Two clusters of the sorted values split at their largest gap, when that gap dominates the clusters'
    own ranges and each cluster holds at least two seeds (one outlier is not a mode); else None."""
    v = sorted(values)
    if len(v) < 4:
        return None
    gaps = [b - a for a, b in zip(v, v[1:])]
    i = int(np.argmax(gaps))
    lo, hi = v[: i + 1], v[i + 1:]
    if len(lo) < 2 or len(hi) < 2:
        return None
    spread = max(lo[-1] - lo[0], hi[-1] - hi[0])
    return [lo, hi] if gaps[i] > SPLIT_GAP_OVER_RANGE * spread else None


def seed_distribution(values_pct, seeds, central_pct: float | None = None, reference: str = "",
                      D_pct: float | None = None, u_D_pct: float | None = None, u_input_pct: float = 0.0) -> dict:
    """A per-seed figure (in points) as a distribution: each seed's value, n, mean, sd, the standard error
    u_num = sd / sqrt(n); against a published point D with tolerance u_D also E = mean - D, u_val =
    sqrt(u_num^2 + u_input^2 + u_D^2) (ASME V&V 20) and the seed-split flag: two clusters of seeds, both
    farther than u_val from D (the mean can then agree while no group of seeds does)."""
    v = [float(x) for x in values_pct]
    n = len(v)
    mean = float(np.mean(v)) if n else None
    sd = float(np.std(v, ddof=1)) if n >= 2 else None
    u_num = sd / math.sqrt(n) if sd is not None else None
    out = {"seeds": [int(s) for s in seeds], "per_seed_pct": v, "n": n, "mean_pct": mean, "sd_pct": sd,
           "u_num_pct": u_num, "central_pct": central_pct}
    if D_pct is None or u_D_pct is None or u_num is None:
        return out
    u_val = math.sqrt(u_num ** 2 + u_input_pct ** 2 + u_D_pct ** 2)
    cl = _clusters(v)
    cl_means = [float(np.mean(c)) for c in cl] if cl else []
    split = bool(cl) and all(abs(m - D_pct) > u_val for m in cl_means)
    within = sum(abs(x - D_pct) <= u_val for x in v)
    seeds_txt = ", ".join(f"{x:.1f}" for x in v)
    if split:
        groups = " and ".join(f"{c[0]:.1f}-{c[-1]:.1f} % (mean {m:.1f})" for c, m in zip(cl, cl_means))
        shows = (f"the seeds split in two clusters, {groups}, both farther than u_val from {D_pct:.1f} %: the "
                 "mean's agreement is not the seeds'")
    else:
        shows = f"{within} of {n} seeds within u_val of {D_pct:.1f} %"
    out.update(reference=reference, D_pct=D_pct, u_D_pct=u_D_pct, u_input_pct=u_input_pct, u_val_pct=u_val,
               E_mean_pct=mean - D_pct, E_central_pct=None if central_pct is None else central_pct - D_pct,
               clusters_pct=cl or [], seed_split=split, seeds_within_u_val=int(within),
               summary=(f"seeds {seeds_txt} %: mean {mean:.1f}, sd {sd:.1f}, u_num {u_num:.1f}, u_val {u_val:.1f} "
                        f"points (u_D {u_D_pct:g}, u_input {u_input_pct:g}); E = {mean - D_pct:+.1f}; {shows}"))
    return out


def _on_bound(x: float, bounds) -> float | None:
    lo, hi = bounds
    tol = ON_BOUND_REL * (hi - lo)
    return lo if abs(x - lo) <= tol else hi if abs(x - hi) <= tol else None


def _levels(points: list[dict]) -> int:
    s = sorted(p["s_prev_mm"] for p in points)
    return sum(1 for i, x in enumerate(s) if i == 0 or x - s[i - 1] > LEVEL_TOLERANCE_MM)


def _determination(n_params: int, n_levels: int) -> str:
    return ("exactly determined" if n_levels == n_params else "under-determined" if n_levels < n_params
            else "over-determined")


def fit_diagnostics(cal: dict) -> dict:
    """What a calibration (rft_model.dem_fit's result) can say: per parameter its pooled value, whether it or
    any seed's fit sits on a bound (then its uncertainty is not quoted: the scatter of values held at a bound
    is no standard uncertainty), and per side and seed how many levels set how many parameters."""
    params, u, per_seed = cal["parameters"], cal.get("u") or {}, cal.get("per_seed") or {}
    out_p, notes = {}, []
    for side in ("anchor", "penetrate"):
        for i, name in enumerate(STEADY_PARAMETERS):
            key = f"{side}_N"
            out_p[f"{side}_steady_{name}"] = {"value": params[key][i], "u": (u.get(key) or [None] * 2)[i],
                                              "on_bound": False, "bound": None, "seeds_on_bound": 0, "u_quoted": True}
        key = f"{side}_mobilisation_m"
        for i, (name, bounds) in enumerate(MOBILISATION_PARAMETERS):
            x = params[key][i]
            b = _on_bound(x, bounds)
            seed_b = [s for s, p in per_seed.items() if _on_bound(p[key][i], bounds) is not None]
            quoted = b is None and not seed_b
            out_p[f"{side}_mobilisation_{name}"] = {
                "value": x, "u": (u.get(key) or [None] * 3)[i] if quoted else None, "on_bound": b is not None,
                "bound": b if b is not None else (_on_bound(per_seed[seed_b[0]][key][i], bounds) if seed_b else None),
                "seeds_on_bound": len(seed_b), "u_quoted": quoted}
            if not quoted:
                where = "the pooled fit" + (f" and {len(seed_b)} of {len(per_seed)} seeds' fits" if seed_b else "") \
                    if b is not None else f"{len(seed_b)} of {len(per_seed)} seeds' fits"
                bound = out_p[f"{side}_mobilisation_{name}"]["bound"]
                notes.append(f"{side} {name[:-2]} = {x * 1e3:.1f} mm: {where} sit on the bound {bound * 1e3:g} mm; "
                             "its uncertainty is not quoted")
    pts = (cal.get("fit_quality") or {}).get("mobilisation_points") or []
    sides = {}
    for side in ("anchor", "penetrate"):
        by_seed = {}
        for s in cal.get("seeds", []):
            lv = _levels([p for p in pts if p["mode"] == side and p["seed"] == s])
            by_seed[str(s)] = {"levels": lv, "determination": _determination(len(MOBILISATION_PARAMETERS), lv)}
        pooled = _levels([p for p in pts if p["mode"] == side])
        sides[side] = {"mobilisation_parameters": len(MOBILISATION_PARAMETERS), "mobilisation_levels": pooled,
                       "mobilisation_determination": _determination(len(MOBILISATION_PARAMETERS), pooled),
                       "per_seed": by_seed}
        exact = [s for s, r in by_seed.items() if r["determination"] != "over-determined"]
        if exact:
            notes.append(f"{side} mobilisation of {len(exact)} of {len(by_seed)} seeds: "
                         f"{by_seed[exact[0]]['determination']} ({by_seed[exact[0]]['levels']} travel levels for "
                         f"{len(MOBILISATION_PARAMETERS)} parameters): no residual, so no test of the law")
    return {"parameters": out_p, "sides": sides, "notes": notes}
