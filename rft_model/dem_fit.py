"""Fit the DEM-calibrated force law (rft_model.dem_law) to the DEM calibration runs handed to it.

A run is a dict of arrays (SI: m, rad, N) with its scene, as validation.records.dem_archive.read_run gives
it; this module opens no file and imports nothing from the project, so nothing but the runs enters the fit
(tests/rft_model/test_dem_law.py guards both).  Steady curves c0 + c1 sin(theta) from feet locked at fixed
angles (the mean force in STEADY_*_WINDOW_M of each leg); a mobilisation length d per leg, then per side
d(s_prev) = d_0 + (d_inf - d_0) (1 - exp(-s_prev / lambda)) by bounded least squares, beside its null (one
d whatever s_prev); the uncertainty is the seeds' scatter over sqrt(n), the central values the pooled fit.
``python -m validation calibrate`` reads the archive, hands the runs here and writes the result.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import least_squares, minimize_scalar

LOCKED_ANGLES_DEG = (10, 20, 30, 45)
LOCKED_CASES = {f"cal-locked-{a}deg-45-FJ-buried-d4": a for a in LOCKED_ANGLES_DEG}
MATRIX_CASES = ("cal-matrix-anchor-first-45-FJ-buried-d4", "cal-matrix-penetrate-first-45-FJ-buried-d4")
#: Required for a fit: the locked feet and the reversal matrix.
CALIBRATION_CASES = tuple(LOCKED_CASES) + MATRIX_CASES
#: Used as further mobilisation points when archived (one reversal anchoring -> penetrating, fresh bed).
EXTRA_REVERSAL_CASES = ("ref-45-FJ-reversal-buried-d4",)
PLANNED_SEEDS = 4
#: Seeds needed for a fit with an uncertainty.
MIN_SEEDS = 2
#: Seeds needed for a PROVISIONAL fit (``--provisional``): central values only, no uncertainty, marked so in
#: the generated file and everywhere the law's results are printed; refitted when MIN_SEEDS are archived.
MIN_SEEDS_PROVISIONAL = 1
#: In the decks the foot points +x: moving -x it anchors (opens), +x it penetrates (closes).
ANCHOR_DIR = -1
ANCHOR, PENETRATE = "anchor", "penetrate"
#: Steady windows of the locked runs (displacement within the leg, m); see the module docstring.
STEADY_ANCHOR_WINDOW_M = (0.020, 0.040)
STEADY_PENETRATE_WINDOW_M = (0.050, 0.080)
#: Part of each leg after its start that the mobilisation fit sees, m.
MOBILISATION_WINDOW_M = 0.040
D_BOUNDS_M = (0.0, 0.3)
LAMBDA_BOUNDS_M = (1e-3, 1.0)


# --- which runs a fit uses --------------------------------------------------------------------------
def missing_cases(archived: dict, min_seeds: int = MIN_SEEDS) -> list[tuple[str, int, int]]:
    """(case, seeds archived, seeds planned) of every calibration case with fewer than min_seeds seeds;
    archived: {case: [seed, ...]}."""
    return [(c, len(archived.get(c, ())), PLANNED_SEEDS) for c in CALIBRATION_CASES
            if len(archived.get(c, ())) < min_seeds]


def complete_seeds(archived: dict) -> list[int]:
    """The seeds archived for every calibration case (those a fit can use); archived: {case: [seed, ...]}."""
    return sorted(set.intersection(*(set(archived.get(c, ())) for c in CALIBRATION_CASES)))


def select_seeds(archived: dict, provisional: bool = False) -> dict:
    """{case: [seed, ...]} a fit uses of the archived ones ({case: [seed, ...]}): the seeds complete over
    the calibration cases, and the extra reversal cases that have one of them.  ValueError (one line: what
    is missing, which command builds it) when they do not suffice."""
    need = MIN_SEEDS_PROVISIONAL if provisional else MIN_SEEDS
    missing = missing_cases(archived, need)
    if missing:
        raise ValueError("the DEM calibration runs are not archived yet: missing "
                         + ", ".join(f"{c} ({n} of {need} seeds)" for c, n, need in missing)
                         + "; build them with `make dem-reference`")
    seeds = complete_seeds(archived)
    if len(seeds) < need:
        raise ValueError(f"the DEM calibration needs {need} or more seeds with every calibration case, "
                         f"found {len(seeds)}; build them with `make dem-reference`")
    extra = [c for c in EXTRA_REVERSAL_CASES if set(seeds) & set(archived.get(c, ()))]
    return {c: [s for s in seeds if s in set(archived.get(c, ()))] for c in list(CALIBRATION_CASES) + extra}


def legs(run: dict) -> list[dict]:
    """The run cut into its legs: mode, previous travel (m), and per row s since the leg's start (m),
    angle (rad) and resistance (N, positive against the motion)."""
    out, prev_len, s_start = [], 0.0, 0.0
    th_rev = math.radians(float(run["scene"]["theta_start_deg"]))
    for k in np.unique(run["leg"]):
        m = run["leg"] == k
        x = run["x_m"][m]
        direction = 1 if x[-1] > x[0] else -1
        s = run["s_m"][m] - s_start
        out.append({"leg": int(k), "mode": ANCHOR if direction == ANCHOR_DIR else PENETRATE, "s_prev_m": prev_len,
                    "theta_rev_rad": th_rev, "s_m": s, "theta_rad": run["theta_rad"][m],
                    "r_N": -direction * run["force_N"][m]})
        th_rev = float(run["theta_rad"][m][-1])
        s_start = float(run["s_m"][m][-1])
        prev_len = float(s[-1])
    return out


# --- the fits --------------------------------------------------------------------------------------
def steady_points(runs: dict, seed: int) -> dict:
    """{mode: [(theta_rad, force_N)]} of the locked runs of one seed; runs: {case: {seed: run}}."""
    pts = {ANCHOR: [], PENETRATE: []}
    for case in LOCKED_CASES:
        for lg in legs(runs[case][seed]):
            lo, hi = STEADY_ANCHOR_WINDOW_M if lg["mode"] == ANCHOR else STEADY_PENETRATE_WINDOW_M
            w = (lg["s_m"] >= lo) & (lg["s_m"] <= hi)
            if lg["leg"] <= 1 and w.sum() >= 3:
                pts[lg["mode"]].append((float(np.mean(lg["theta_rad"][w])), float(np.mean(lg["r_N"][w]))))
    return pts


def fit_curve(points) -> tuple[tuple, float]:
    """(c0, c1) of c0 + c1 sin(theta) by linear least squares, and the rms residual (N)."""
    th, F = np.array(points).T
    A = np.column_stack([np.ones_like(th), np.sin(th)])
    c, *_ = np.linalg.lstsq(A, F, rcond=None)
    return (float(c[0]), float(c[1])), float(np.sqrt(np.mean((A @ c - F) ** 2)))


def fit_leg_d(leg: dict, curve: tuple) -> tuple[float, float]:
    """The mobilisation length d (m) that best fits one leg, and the rms misfit (N)."""
    w = leg["s_m"] <= MOBILISATION_WINDOW_M
    s, th, r = leg["s_m"][w], leg["theta_rad"][w], leg["r_N"][w]
    R = np.maximum(0.0, curve[0] + curve[1] * np.sin(th))
    R0 = max(float(curve[0] + curve[1] * math.sin(leg["theta_rev_rad"])), 1e-12)
    model = lambda d: R if d <= 0.0 else np.minimum(R, R0 / d * s)
    sse = lambda d: float(np.sum((model(d) - r) ** 2))
    res = minimize_scalar(sse, bounds=D_BOUNDS_M, method="bounded", options={"xatol": 1e-8})
    d = float(res.x) if sse(res.x) < sse(0.0) else 0.0
    return d, math.sqrt(sse(d) / len(s))


def mobilisation_points(runs: dict, seed: int, curves: dict, cases) -> list[dict]:
    pts = []
    for case in cases:
        if seed not in runs.get(case, {}):
            continue
        for lg in legs(runs[case][seed]):
            d, rms = fit_leg_d(lg, curves[lg["mode"]])
            pts.append({"case": case, "seed": seed, "leg": lg["leg"], "mode": lg["mode"],
                        "s_prev_mm": lg["s_prev_m"] * 1e3, "d_mm": d * 1e3, "rms_N": rms})
    return pts


def d_law(s_prev, d0, dinf, lam):
    return d0 + (dinf - d0) * (1.0 - np.exp(-np.asarray(s_prev) / lam))


def fit_mobilisation(points: list[dict], mode: str) -> tuple[tuple, float]:
    """(d_0, d_inf, lambda) in m for one side, and the rms residual (m)."""
    p = [q for q in points if q["mode"] == mode]
    if len(p) < 3:
        raise ValueError(f"the {mode} mobilisation needs 3 or more legs, got {len(p)}")
    s = np.array([q["s_prev_mm"] for q in p]) * 1e-3
    d = np.array([q["d_mm"] for q in p]) * 1e-3
    fresh = d[s == 0.0].mean() if np.any(s == 0.0) else d.min()
    x0 = (min(max(fresh, 0.0), D_BOUNDS_M[1]), min(max(d.max(), 1e-4), D_BOUNDS_M[1]), 0.02)
    res = least_squares(lambda x: d_law(s, *x) - d, x0, bounds=([D_BOUNDS_M[0], D_BOUNDS_M[0], LAMBDA_BOUNDS_M[0]],
                                                               [D_BOUNDS_M[1], D_BOUNDS_M[1], LAMBDA_BOUNDS_M[1]]),
                        xtol=1e-14, ftol=1e-14, gtol=1e-14)
    return tuple(float(v) for v in res.x), float(np.sqrt(np.mean(res.fun ** 2)))


def _fit(runs: dict, seeds: list[int], extra: list[str]) -> tuple[dict, dict]:
    steady = {ANCHOR: [], PENETRATE: []}
    for seed in seeds:
        for k, v in steady_points(runs, seed).items():
            steady[k] += v
    curves, rms = {}, {}
    for mode in (ANCHOR, PENETRATE):
        curves[mode], rms[f"{mode}_steady_rms_N"] = fit_curve(steady[mode])
    pts = []
    for seed in seeds:
        pts += mobilisation_points(runs, seed, curves, list(CALIBRATION_CASES) + extra)
    mob = {}
    for mode in (ANCHOR, PENETRATE):
        mob[mode], rms[f"{mode}_mobilisation_rms_mm"] = fit_mobilisation(pts, mode)
        rms[f"{mode}_mobilisation_rms_mm"] *= 1e3
        # the hypothesis against its null: one d whatever the previous travel (the rms about the mean)
        d = np.array([q["d_mm"] for q in pts if q["mode"] == mode])
        rms[f"{mode}_constant_d_rms_mm"] = float(np.sqrt(np.mean((d - d.mean()) ** 2)))
    params = {"anchor_N": list(curves[ANCHOR]), "penetrate_N": list(curves[PENETRATE]),
              "anchor_mobilisation_m": list(mob[ANCHOR]), "penetrate_mobilisation_m": list(mob[PENETRATE])}
    quality = dict(rms, steady_points={k: [[math.degrees(t), f] for t, f in v] for k, v in steady.items()},
                   mobilisation_points=pts)
    return params, quality


def calibrate(runs: dict, archive_digest: str, inputs: list[dict], provisional: bool = False) -> dict:
    """The fitted law with its uncertainty (the content of the generated file) from runs {case: {seed:
    run}}; archive_digest and inputs (the digest and listing of the runs' files) are recorded beside it.
    provisional: accept MIN_SEEDS_PROVISIONAL seeds (no uncertainty: ``u`` is None, ``provisional`` True)."""
    used = select_seeds({c: sorted(v) for c, v in runs.items()}, provisional)
    seeds = used[CALIBRATION_CASES[0]]
    extra = [c for c in used if c not in CALIBRATION_CASES]
    central, quality = _fit(runs, seeds, extra)
    per_seed = {str(s): _fit(runs, [s], extra)[0] for s in seeds}
    n = len(seeds)
    u = {k: [float(np.std([per_seed[str(s)][k][i] for s in seeds], ddof=1) / math.sqrt(n))
             for i in range(len(central[k]))] for k in central} if n >= 2 else None
    return {
        "about": "Generated by python -m rft_model.dem_fit --write (make dem-calibration) from the DEM archive "
                 "only; do not edit. The one source of the DEM-calibrated law's constants (rft_model.dem_law).",
        "law": "dem-calibrated", "design": "45-FJ",
        "forms": {"steady": "R(theta) = c0 + c1 sin(theta), N (per side, the pair with its intruder)",
                  "mobilisation": "d(s_prev) = d_0 + (d_inf - d_0) (1 - exp(-s_prev / lambda)), m; "
                                  "r = min(R(theta_rev) / d * s, R(theta(s)))"},
        "archive_digest": archive_digest, "inputs": inputs, "seeds": seeds, "n_seeds": n, "provisional": n < MIN_SEEDS,
        "parameters": central, "u": u, "per_seed": per_seed, "fit_quality": quality,
    }


#: The partial fit's steady window on the reference reversal's penetrating leg (s since the reversal, m):
#: past its mobilisation, before the end of the drag.
PARTIAL_STEADY_WINDOW_M = (0.020, 0.090)


def partial_reversal_fit(runs: dict, case: str = EXTRA_REVERSAL_CASES[0]) -> dict:
    """PARTIAL: what the reference reversal runs alone say ({seed: run} of ``case``; one kind of reversal,
    anchoring -> penetrating, after one pre-travel): the penetrating steady curve from the leg's own later
    part (PARTIAL_STEADY_WINDOW_M, a narrow range of angles) and per seed the mobilisation length after the
    reversal against it.  Never written to the calibration file."""
    seeds = sorted(runs)
    if not seeds:
        raise ValueError(f"no archived run of {case}; build it with `make dem-reference`")
    pen = {seed: [lg for lg in legs(runs[seed]) if lg["mode"] == PENETRATE][0] for seed in seeds}
    pts = []
    for lg in pen.values():
        w = (lg["s_m"] >= PARTIAL_STEADY_WINDOW_M[0]) & (lg["s_m"] <= PARTIAL_STEADY_WINDOW_M[1])
        pts += list(zip(lg["theta_rad"][w], lg["r_N"][w]))
    curve, rms = fit_curve(pts)
    th = np.array([p[0] for p in pts])
    per = {}
    for seed, lg in pen.items():
        d, r = fit_leg_d(lg, curve)
        per[str(seed)] = {"s_prev_mm": lg["s_prev_m"] * 1e3, "theta_rev_deg": math.degrees(lg["theta_rev_rad"]),
                          "d_mm": d * 1e3, "rms_N": r}
    ds = np.array([v["d_mm"] for v in per.values()])
    return {"partial": True, "case": case, "seeds": seeds, "kind": "anchoring -> penetrating",
            "penetrate_steady_N": list(curve), "penetrate_steady_rms_N": rms,
            "steady_theta_range_deg": [math.degrees(th.min()), math.degrees(th.max())],
            "per_seed": per, "d_mm_mean": float(ds.mean()),
            "d_mm_u": float(ds.std(ddof=1) / math.sqrt(len(ds))) if len(ds) > 1 else math.nan}
