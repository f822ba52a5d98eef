"""Write the SYNTHETIC lab data sets the importers are tested on (tests/fixtures/lab/).

    python -m tests.support.make_lab_fixtures [OUTDIR]

They imitate the paper's single-foot tests (Sec. 3.1): a 45-FJ foot at the tests' centroid depth dragged
one stroke in the anchoring direction (it opens) and back (it closes), tracked on video at 30 frames/s
(Tracker-style CSV: time, the intruder probe and each plate tip) and measured by a wrist F/T sensor at
the paper's 150 Hz (time, Fx, Fy, Fz, the arm's position), with an intruder-only run.  The "truth" is
rft_model's theta(x) and stage forces plus invented lab effects (a lag of the opening, mounding where
Sec. 4.2 sees it, sensor noise), so these are NOT measurements: every file says so in its first line.  Fixed seeds:
the files are the same on every run (a test checks that).
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from rft_model.designs import design
from rft_model.forces import StageForces, stage_path
from rft_model.references import published

HERE = Path(__file__).resolve().parents[1]
OUT = HERE / "fixtures" / "lab"
NOTE = ("# SYNTHETIC data written by tests/support/make_lab_fixtures.py from rft_model plus invented lab effects; "
        "not a measurement\n")
STROKE_MM = published("single_foot_stroke_mm").value
DEPTH_MM = published("single_foot_depth_mm").value
SPEED_MM_S = 20.0          # the arm's speed is not published; 20 mm/s is the paper's DEM drag speed (Sec. 3.3.2)
FPS = 30.0
RATE_HZ = published("force_sensor_rate_Hz").value


def _truth(t_s):
    """Position (mm, penetrating direction +x), path, theta (deg) and pair + intruder force (N) at t."""
    d = design("45-FJ").with_(depth_m=DEPTH_MM * 1e-3)
    p = stage_path(d, "reversal", 2 * STROKE_MM * 1e-3, n=2001, reverse_at_m=STROKE_MM * 1e-3)
    path = SPEED_MM_S * t_s
    x = np.where(path <= STROKE_MM, -path, -2 * STROKE_MM + path)        # out along -x (anchoring), then back
    th = np.degrees(np.interp(path, p["x_m"] * 1e3, p["theta_rad"]))
    F = np.interp(path, p["x_m"] * 1e3, p["force_pair_N"])
    return d, x, path, th, F


def _write(path: Path, header: list[str], rows: np.ndarray, fmt: str):
    lines = [NOTE.rstrip("\n"), ",".join(header)]
    lines += [",".join(fmt.format(v) for v in r) for r in rows]
    path.write_text("\n".join(lines) + "\n")


def write(out: Path = OUT) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    T = 2 * STROKE_MM / SPEED_MM_S
    rng = np.random.default_rng(20230614)
    # --- video (Tracker-style): the intruder probe and the two plate tips, mm -----------------------
    t = np.arange(0.0, T + 1e-9, 1.0 / FPS)
    d, x, path, th, _ = _truth(t)
    th_lab = np.maximum(th - 2.0 * np.exp(-path / 15.0), d.theta_min_deg) + rng.normal(0, 0.4, t.size)
    l_mm, half_mm = d.l_m * 1e3, (d.w_c_m / 2 + d.dem_gap_m) * 1e3
    xi = x + rng.normal(0, 0.05, t.size)
    yi = np.zeros_like(t) + rng.normal(0, 0.05, t.size)
    r = np.radians(th_lab)
    cols = [t, xi, yi, xi - l_mm * np.cos(r), yi + half_mm + l_mm * np.sin(r),
            xi - l_mm * np.cos(r), yi - half_mm - l_mm * np.sin(r)]
    video = out / "video_45FJ_reversal.csv"
    _write(video, ["t", "x_bar", "y_bar", "x_tipL", "y_tipL", "x_tipR", "y_tipR"], np.column_stack(cols), "{:.4f}")
    (out / "video_45FJ_reversal.json").write_text(json.dumps({
        "name": "45FJ_video_synthetic", "kind": "video-tracking", "synthetic": True,
        "description": "SYNTHETIC Tracker-style export (tests/support/make_lab_fixtures.py): rft_model's theta(x) with an "
                       "invented slow start and 0.4 deg tracking noise; not a measurement.",
        "files": {"run": video.name},
        "columns": {"time": "t", "intruder": ["x_bar", "y_bar"],
                    "plates": {"left": ["x_tipL", "y_tipL"], "right": ["x_tipR", "y_tipR"]}},
        "units": {"time": "s", "length": "mm"},
        "hinge_offset": {"left": [0.0, half_mm], "right": [0.0, -half_mm]},
        "penetrating_direction": "+x",
        "uncertainty": {"theta_deg": 1.0}}, indent=1) + "\n")
    # --- force sensor, 150 Hz: the run and the intruder-only run ------------------------------------
    t = np.arange(0.0, T + 1e-9, 1.0 / RATE_HZ)
    d, x, path, _, F = _truth(t)
    moving = np.where(path <= STROKE_MM, -1.0, 1.0)              # direction of motion along x
    x_mound = published("opening_force_agreement_mm").value                  # Sec. 4.2, Fig. 10 B1
    mound = np.where(path <= STROKE_MM, 0.02 * np.maximum(path - x_mound, 0.0), 0.0)   # 0.02 N per mm
    bar = StageForces(d).intruder_N
    files = {}
    for key, resistance in (("run", F + mound), ("intruder_only", np.full_like(t, bar))):
        fx = -moving * resistance + rng.normal(0, 0.03, t.size)            # the medium's force on the foot
        rows = np.column_stack([t, fx, rng.normal(0, 0.03, t.size), 0.5 + rng.normal(0, 0.03, t.size), x])
        f = out / f"ft_45FJ_{key}.csv"
        _write(f, ["time", "Fx", "Fy", "Fz", "arm_x"], rows, "{:.5f}")
        files[key] = f.name
    (out / "ft_45FJ_reversal.json").write_text(json.dumps({
        "name": "45FJ_force_synthetic", "kind": "force-sensor", "synthetic": True,
        "description": "SYNTHETIC F/T log at 150 Hz (tests/support/make_lab_fixtures.py): rft_model's pair force with "
                       "invented mounding late in the opening and 0.03 N noise, and an intruder-only run; not a measurement.",
        "files": files,
        "columns": {"time": "time", "force_x": "Fx", "position": "arm_x"},
        "units": {"time": "s", "force": "N", "position": "mm"},
        "sample_rate_Hz": RATE_HZ, "penetrating_direction": "+x", "force_sign": 1,
        "F_c_window_mm": [2 * STROKE_MM - 30.0, 2 * STROKE_MM],
        "uncertainty": {"force_over_Fc": 0.05}}, indent=1) + "\n")
    return sorted(out.iterdir())


if __name__ == "__main__":
    for f in write(Path(sys.argv[1]) if len(sys.argv) > 1 else OUT):
        print(f)
