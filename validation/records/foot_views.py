"""The archived top views of a DEM foot run (the foot closed and fully open in its grains): read in.foot's dumps, keep the slab of grains
about the foot's mid-height at the two frames analysis.foot_views picks, write them beside the run's table.

in.foot (``-var vtk_every`` > 0, FootScene.vtk_every_m) writes every vtk_every of travel ``vtk/grains_<step>.vtk``
(``dump custom/vtk``: legacy VTK, which LIGGGHTS writes as ASCII text unless ``dump_modify binary yes``) and
``vtk/foot_<step>.stl`` (``dump mesh/stl``, ASCII).  Both are text, so they are read here with numpy alone: no VTK
library, no ParaView, and no change to in.foot (a DEM-recipe file: a change would make every archived run stale).
The archive keeps ``views.json.gz``: per frame its step, time, the table's displacement, hinge position and plate
angles there, and the slab's grains (x, y, z, d in mm to the micrometre); the foot is drawn from the run's
geometry (FootScene) and those angles, never from the dump.
"""
from __future__ import annotations

import gzip
import json
import re
from pathlib import Path

import numpy as np
import pandas as pd

from validation.analysis.foot_views import FRAMES, at_times, pick_frames, slab_mask, target_rows
from validation.spec.dem import FootScene

#: The file of the views beside a run's table.csv.gz and run.json.
VIEWS_FILE = "views.json.gz"
VIEWS_FORMAT = 1
_GRAINS = re.compile(r"^grains_(\d+)\.vtk$")


def read_vtk_points(path: Path) -> dict[str, np.ndarray]:
    """A legacy-VTK POLYDATA file in ASCII (LIGGGHTS dump custom/vtk, VTK file versions 4 and 5): "x", "y", "z"
    from POINTS and every FIELD array by its name (one column per component: "v" of 3 components is v_0, v_1,
    v_2).  ValueError naming the file for anything else."""
    tokens = Path(path).read_text(errors="replace").split()
    if "ASCII" not in tokens[:12] or "POLYDATA" not in tokens[:14]:
        raise ValueError(f"{path}: not an ASCII legacy-VTK POLYDATA file (dump_modify binary must stay no)")
    out: dict[str, np.ndarray] = {}
    i = tokens.index("POLYDATA") + 1
    while i < len(tokens):
        key = tokens[i]
        if key == "POINTS":
            n = int(tokens[i + 1])
            xyz = np.array(tokens[i + 3:i + 3 + 3 * n], dtype=float).reshape(n, 3)
            out.update(x=xyz[:, 0], y=xyz[:, 1], z=xyz[:, 2])
            i += 3 + 3 * n
        elif key in ("VERTICES", "LINES", "POLYGONS", "TRIANGLE_STRIPS"):
            a, b = int(tokens[i + 1]), int(tokens[i + 2])
            if tokens[i + 3] == "OFFSETS":         # file version 5: offsets then connectivity, each with its type
                i += 3 + 2 + a
                if tokens[i] != "CONNECTIVITY":
                    raise ValueError(f"{path}: {key} has OFFSETS but no CONNECTIVITY")
                i += 2 + b
            else:                                  # file version 4: b integers
                i += 3 + b
        elif key == "POINT_DATA":
            i += 2
        elif key == "FIELD":
            n_arrays = int(tokens[i + 2])
            i += 3
            for _ in range(n_arrays):
                name, comps, n = tokens[i], int(tokens[i + 1]), int(tokens[i + 2])
                vals = np.array(tokens[i + 4:i + 4 + comps * n], dtype=float).reshape(n, comps)
                for c in range(comps):
                    out[name if comps == 1 else f"{name}_{c}"] = vals[:, c]
                i += 4 + comps * n
                i = _skip_metadata(tokens, i, path)
        elif key == "METADATA":
            i = _skip_metadata(tokens, i, path)
        else:
            raise ValueError(f"{path}: unexpected legacy-VTK keyword {key!r}")
    if "x" not in out or "radius" not in out:
        raise ValueError(f"{path}: needs POINTS and a radius array (in.foot's dump custom/vtk writes both)")
    return out


def _skip_metadata(tokens: list[str], i: int, path: Path) -> int:
    """Past an empty METADATA block (``METADATA INFORMATION 0``), which VTK 9 may write after an array."""
    if i < len(tokens) and tokens[i] == "METADATA":
        if tokens[i + 1:i + 3] != ["INFORMATION", "0"]:
            raise ValueError(f"{path}: a METADATA block with content is not read here")
        i += 3
    return i


def dumped_frames(run_folder: Path) -> list[tuple[int, Path]]:
    """(step, file) of every grains dump of a run folder, by step."""
    folder = Path(run_folder) / "vtk"
    found = [(int(m.group(1)), p) for p in folder.glob("grains_*.vtk") if (m := _GRAINS.match(p.name))]
    return sorted(found)


def drive_start_step(log: Path) -> int:
    """The step at which in.foot's drive starts (its table's time 0): the first step of the settling run
    (``run ${n_settle}``, the thermo line after its header) plus its length."""
    lines = Path(log).read_text(errors="replace").splitlines()
    for k, line in enumerate(lines):
        if line.strip() == "run ${n_settle}":
            n_settle = int(lines[k + 1].split()[1])
            for row in lines[k + 2:]:
                w = row.split()
                if w and w[0].isdigit():
                    return int(w[0]) + n_settle
            break
    raise ValueError(f"{log}: no settling run (run ${{n_settle}}) with a thermo line")


def read_status(path: Path) -> dict:
    """The numbers of a foot_status.txt (in.foot), by name."""
    out = {}
    for line in Path(path).read_text().splitlines():
        w = line.split()
        if len(w) == 2:
            try:
                out[w[0]] = float(w[1])
            except ValueError:
                pass
    return out


def geometry_mm(scene: FootScene) -> dict:
    """The foot's top-view dimensions (mm) that analysis.foot_views.foot_outline_mm draws."""
    f = scene.foot
    walls = [[lo[0] * 1e3, lo[1] * 1e3, hi[0] * 1e3, hi[1] * 1e3] for lo, hi in scene.fold_walls_m()]
    return {"l_mm": f.l_m * 1e3, "h_mm": f.h_m * 1e3, "t_mm": f.t_m * 1e3, "w_c_mm": f.w_c_m * 1e3,
            "gap_mm": scene.gap * 1e3, "fold": scene.fold, "fold_walls_mm": walls,
            "theta_max_deg": f.theta_max_deg}


def build_views(run_folder: Path, df: pd.DataFrame, scene: FootScene) -> dict:
    """The views of a finished run folder with dumps (run.liggghts.run_scene with vtk_every_m > 0) and its
    table ``df``: the frames analysis.foot_views.pick_frames chooses, each with the slab of grains within one
    diameter of the foot's mid-height."""
    folder = Path(run_folder)
    frames = dumped_frames(folder)
    if not frames:
        raise ValueError(f"{folder}: no vtk/grains_<step>.vtk dump (the run needs vtk_every_m > 0)")
    status = read_status(folder / "foot_status.txt")
    dt, x_h0 = status["dt_s"], status["x_h0_m"]
    foot_top_z = json.loads((folder / "scene.json").read_text())["foot_top_z_m"]
    z_mid = foot_top_z - 0.5 * scene.foot.h_m
    step0 = drive_start_step(folder / "log.foot")
    times = np.array([(step - step0) * dt for step, _ in frames])
    picked = pick_frames(df, scene.drive, times)
    rows = target_rows(df, scene.drive)
    out = {"format": VIEWS_FORMAT, "z_mid_mm": round(z_mid * 1e3, 4), "x_h0_mm": round(x_h0 * 1e3, 4),
           "slab": "grains with |z - z_mid| <= their own diameter", "drive": scene.drive,
           "geometry": geometry_mm(scene), "n_frames_dumped": len(frames),
           "vtk_every_mm": scene.vtk_every_m * 1e3, "targets": rows, "frames": {}}
    for which in FRAMES:
        k = picked[which]
        step, path = frames[k]
        g = read_vtk_points(path)
        d = 2.0 * g["radius"]
        keep = slab_mask(g["z"], d, z_mid)
        at = at_times(df, [times[k]])
        out["frames"][which] = {
            "step": step, "time_s": float(times[k]), "file": path.name, "leg": int(at["leg"][0]),
            "displacement_mm": float(at["displacement_mm"][0]), "hinge_x_mm": float(x_h0 * 1e3 + at["x_mm"][0]),
            "theta_left_deg": float(at["theta_left_deg"][0]), "theta_right_deg": float(at["theta_right_deg"][0]),
            "n_grains_dumped": int(len(d)), "n_slab": int(keep.sum()),
            "grains_mm": {c: np.round(v[keep] * 1e3, 3).tolist()
                          for c, v in (("x", g["x"]), ("y", g["y"]), ("z", g["z"]), ("d", d))}}
    return out


def views_bytes(views: dict) -> bytes:
    """The archived file's bytes: compact JSON, gzip without a name and with mtime 0 (the same views, the same
    bytes)."""
    return gzip.compress(json.dumps(views, separators=(",", ":"), sort_keys=True).encode(), mtime=0)


def read_views(run_folder: Path) -> dict | None:
    """The archived views of a run folder (runs/<case>/<seed>), or None when it has none."""
    path = Path(run_folder) / VIEWS_FILE
    if not path.exists():
        return None
    with gzip.open(path, "rt") as f:
        return json.loads(f.read())
