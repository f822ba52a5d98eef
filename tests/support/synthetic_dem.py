"""SYNTHETIC DEM calibration archive for the fit machinery's tests: NOT DEM, NOT data.

Tables in the archive's layout (runs/<case>/<seed>/{table.csv.gz,run.json}) generated from a KNOWN law
(rft_model.dem_law's form with the parameters below, one set per seed), so that the fit
(rft_model.dem_fit) can be held to recovering them.  Every run.json says "synthetic": true.
"""
from __future__ import annotations

import gzip
import json
import math
from pathlib import Path

import numpy as np

from rft_model.dem_fit import ANCHOR, ANCHOR_DIR, LOCKED_CASES, PENETRATE

#: The known law (SI), seed index j scales it by (1 + SCATTER j) so that the seeds differ.
NOMINAL = {"anchor_N": [0.9, 6.5], "penetrate_N": [1.7, 1.2],
           "anchor_mobilisation_m": [0.003, 0.024, 0.018], "penetrate_mobilisation_m": [0.002, 0.016, 0.025]}
SCATTER = 0.04
STEP_M = 0.00025
COLUMNS = ("time_s", "displacement_mm", "x_mm", "theta_left_deg", "theta_right_deg", "force_x_plate_left_N",
           "force_x_plate_right_N", "force_x_intruder_N", "force_x_total_N", "hinge_torque_left_Nm",
           "hinge_torque_right_Nm", "leg", "n_spheres")
MATRIX = {"cal-matrix-anchor-first-45-FJ-buried-d4": (-1, 10.0, [0.010, 0.070, 0.040, 0.020, 0.040]),
          "cal-matrix-penetrate-first-45-FJ-buried-d4": (+1, 45.0, [0.010, 0.070, 0.040, 0.020, 0.040])}


def params_for(j: int) -> dict:
    f = 1.0 + SCATTER * j
    return {k: [v * f for v in vals] for k, vals in NOMINAL.items()}


def _steady(p, mode, th):
    c0, c1 = p["anchor_N"] if mode == ANCHOR else p["penetrate_N"]
    return c0 + c1 * np.sin(th)


def _d(p, mode, s_prev):
    d0, dinf, lam = p["anchor_mobilisation_m" if mode == ANCHOR else "penetrate_mobilisation_m"]
    return d0 + (dinf - d0) * (1 - math.exp(-s_prev / lam))


def table(p: dict, first_dir: int, theta_start_deg: float, legs_m: list, locked: bool) -> list[tuple]:
    rows, th, x, path, prev = [], math.radians(theta_start_deg), 0.0, 0.0, 0.0
    for k, L in enumerate(legs_m):
        direction = first_dir * (-1) ** k
        mode = ANCHOR if direction == ANCHOR_DIR else PENETRATE
        s = np.arange(1, int(round(L / STEP_M)) + 1) * STEP_M
        if locked:
            theta = np.full_like(s, th)
        elif mode == ANCHOR:
            theta = np.minimum(math.radians(45.0), th + math.radians(0.8e3) * s)
        else:
            theta = math.radians(5.0) + (th - math.radians(5.0)) * np.exp(-s / 0.025)
        K = _steady(p, mode, th) / _d(p, mode, prev)
        r = np.minimum(_steady(p, mode, theta), K * s)
        for si, ti, ri in zip(s, theta, r):
            F = -direction * ri
            rows.append(((path + si) / 0.02, (path + si) * 1e3, (x + direction * si) * 1e3, math.degrees(ti),
                         math.degrees(ti), F / 3, F / 3, F / 3, F, 0.0, 0.0, k, 20000))
        th, x, path, prev = float(theta[-1]), x + direction * L, path + L, L
    return rows


def write_archive(runs: Path, seeds=(11, 13), cases=None) -> Path:
    """Write the synthetic archive under runs/ for the given seeds; returns runs."""
    specs = {c: (ANCHOR_DIR, float(a), [0.040, 0.080], True) for c, a in LOCKED_CASES.items()}
    specs.update({c: (fd, th, legs, False) for c, (fd, th, legs) in MATRIX.items()})
    for case, (fd, th, legs, locked) in specs.items():
        if cases is not None and case not in cases:
            continue
        for j, seed in enumerate(seeds):
            folder = Path(runs) / case / str(seed)
            folder.mkdir(parents=True, exist_ok=True)
            rows = table(params_for(j), fd, th, legs, locked)
            with gzip.open(folder / "table.csv.gz", "wt") as f:
                f.write(",".join(COLUMNS) + "\n")
                f.writelines(",".join(f"{v:.9g}" for v in r) + "\n" for r in rows)
            scene = {"legs_m": legs, "first_dir": fd, "hinge_locked": locked, "theta_start_deg": th}
            (folder / "run.json").write_text(json.dumps({"case": case, "seed": seed, "synthetic": True,
                                                         "case_spec": {"name": case, "scene": scene}}))
    return Path(runs)


def write_run(folder: Path, legs: list[dict], scene: dict, seed: int) -> Path:
    """One SYNTHETIC run in the archive's layout from given per-leg histories: each leg a dict with
    direction (+1 = +x), s_m (displacements within the leg, from one step on), theta_rad and r_N (the
    resistance, positive against the motion).  For the DEM check's analysis (validation.studies.dem_check)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    rows, x, path = [], 0.0, 0.0
    for k, lg in enumerate(legs):
        for si, ti, ri in zip(lg["s_m"], lg["theta_rad"], lg["r_N"]):
            F = -lg["direction"] * ri
            rows.append(((path + si) / 0.02, (path + si) * 1e3, (x + lg["direction"] * si) * 1e3, math.degrees(ti),
                         math.degrees(ti), F / 3, F / 3, F / 3, F, 0.0, 0.0, k, 20000))
        x, path = x + lg["direction"] * float(lg["s_m"][-1]), path + float(lg["s_m"][-1])
    with gzip.open(folder / "table.csv.gz", "wt") as f:
        f.write(",".join(COLUMNS) + "\n")
        f.writelines(",".join(f"{v:.12g}" for v in r) + "\n" for r in rows)
    (folder / "run.json").write_text(json.dumps({"case": folder.parent.name, "seed": seed, "synthetic": True,
                                                 "case_spec": {"name": folder.parent.name, "scene": scene}}))
    return folder
