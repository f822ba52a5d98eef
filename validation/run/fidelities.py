"""One runner per fidelity.  Each returns a pandas DataFrame with units in the column names and the same
columns for the same kind of scene, so everything after this point treats every fidelity alike.

foot-drag: displacement_mm (path travelled), leg (0, 1, ... between reversals), theta_deg (mean of the two
plates), resistance_N (x-force of the medium on the foot pair with its intruder, positive against the
motion).  burrow: time_s, x_front_mm, x_rear_mm, x_body_mm, theta_front_deg, theta_rear_deg,
force_front_N, force_rear_N, actuator_force_N.  ``df.attrs`` carries wall_s and the run's own figures.
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import shutil
import time
from pathlib import Path

import numpy as np
import pandas as pd

from rft_model.designs import DESIGNS, design
from rft_model.forces import stage_path
from rft_model.locomotion import burrow
from validation.analysis.compare import mean_theta_deg
from validation.paths import DEM_RUN_CACHE, FMU_HINT, FMU_PATHS
from validation.records.atomic import write_json
from validation.records.provenance import liggghts_package_version, provenance, recipe_digest
from validation.run.lifecycle import make_temp_dir
from validation.run.liggghts import LiggghtsError, run_scene
from validation.spec.dem import (
    dem_hinge_offset_m,
    dem_specs,
    dem_theta_start_deg,
    drag_depth_m,
)
from validation.spec.scenes import Scene

#: Samples per half period in burrow runs; rft and fmu are sampled at the same instants.
SAMPLES_PER_HALF = 50


def rft_drag(scene: Scene) -> pd.DataFrame:
    """RFT stage forces along the scene's drag (Sec. 3.3.1) at the scene's depth, starting where the DEM
    run starts."""
    t0 = time.perf_counter()
    d = design(scene.design).with_(depth_m=drag_depth_m(scene), hinge_offset_m=dem_hinge_offset_m(scene))
    legs = 2 if scene.drag == "reversal" else 1
    stroke = scene.stroke_mm * 1e-3
    th0 = dem_theta_start_deg(scene)
    p = stage_path(d, scene.drag, legs * stroke, n=400 * legs + 1, reverse_at_m=stroke if legs == 2 else None,
                   mobilisation_m=scene.mobilisation_mm * 1e-3,
                   theta_start_rad=math.radians(th0) if th0 is not None else None)
    x_mm = p["x_m"] * 1e3
    df = pd.DataFrame({"displacement_mm": x_mm, "leg": (x_mm > scene.stroke_mm + 1e-9).astype(int) if legs == 2 else 0,
                       "theta_deg": np.degrees(p["theta_rad"]), "resistance_N": p["force_pair_N"]})
    df.attrs["wall_s"] = time.perf_counter() - t0
    return df


def dem_run_key(foot, bed, ranks: int) -> str:
    """Finished DEM foot runs are cached by everything that shapes them: the recipe "dem-run-library"
    (validation.records.provenance: the decks and the code a run imports, the hinge child with it), the
    foot, the bed, the ranks and the LIGGGHTS package's version."""
    blob = json.dumps({"foot": foot.as_dict(), "bed": bed.as_dict(), "ranks": ranks,
                       "code": recipe_digest("dem-run-library"), "liggghts": liggghts_package_version()},
                      sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:20]


def _made_by() -> dict:
    """When, from which commit and with which engine a DEM run is made (kept in its cache entry)."""
    prov = provenance()
    return {"run_utc": prov["utc"], "run_commit": prov["commit"], "run_dirty": prov["dirty"],
            "engine": f"LIGGGHTS {prov['versions'].get('liggghts') or 'version unknown'}"}


def _cached_attrs(entry: Path) -> dict:
    """A cache entry's attrs, with its date, commit and engine: an entry written before they were kept gets
    them now (the date from the entry's file time, the engine from its key, which holds the LIGGGHTS version;
    the commit unknown) and keeps them."""
    attrs = json.loads((entry / "attrs.json").read_text())
    if "run_utc" not in attrs:
        mtime = (entry / "table.csv").stat().st_mtime
        attrs.update(run_utc=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(mtime)), run_commit=None,
                     run_dirty=None, engine=f"LIGGGHTS {liggghts_package_version() or 'version unknown'}")
        try:
            write_json(entry / "attrs.json", attrs, indent=None)
        except OSError:
            pass                                 # a read-only cache: the figures are the same
    return attrs


def dem_drag(scene: Scene, out_dir: Path, progress: bool = True, fresh: bool = False) -> pd.DataFrame:
    """LIGGGHTS run of the scene (validation.dem), in a child process; a finished run is cached
    under build/dem-cache/runs/<hash>/ and reused while nothing that shapes it changes (fresh: run again,
    and the new run replaces the entry)."""
    foot, bed = dem_specs(scene)
    foot.validate(bed)
    key = dem_run_key(foot, bed, scene.dem["ranks"])
    cached = DEM_RUN_CACHE / key
    t0 = time.perf_counter()
    if not fresh and (cached / "attrs.json").exists() and (cached / "table.csv").exists():
        raw = pd.read_csv(cached / "table.csv")
        raw.attrs.update(_cached_attrs(cached))
        raw.attrs["cached_run"] = key
    else:
        tmp = make_temp_dir(DEM_RUN_CACHE, key)      # .tmp-<pid>-...: swept once this process is gone
        try:
            made_by = _made_by()
            raw = run_scene(foot, bed, tmp, ranks=scene.dem["ranks"], timeout_s=scene.dem["timeout_s"],
                            progress=progress)
            raw.attrs.update(made_by)
            (tmp / "attrs.json").write_text(json.dumps({k: v for k, v in raw.attrs.items()
                                                        if isinstance(v, (int, float, str, bool)) or v is None}))
            if fresh and cached.exists():       # the new run replaces the old entry, whole
                _replace_entry(tmp, cached)
            else:
                try:
                    os.replace(tmp, cached)      # the entry appears whole or not at all
                except OSError:                  # another run finished the same entry first: keep theirs
                    pass
        except LiggghtsError as e:
            # keep the failed run's log and screen inside the output folder (the temporary folder goes); a
            # failed bed build hands its log over with the error (runner.ensure_bed)
            out_dir.mkdir(parents=True, exist_ok=True)
            kept = []
            for name, data in getattr(e, "logs", {}).items():
                (out_dir / name).write_bytes(data)
                kept.append(out_dir / name)
            for name in ("log.foot", "log.bed", "screen.txt"):
                if (tmp / name).exists():
                    shutil.copy2(tmp / name, out_dir / name)
                    kept.append(out_dir / name)
            log = out_dir / "log.foot" if (out_dir / "log.foot").exists() else (kept[0] if kept else None)
            raise LiggghtsError(e.error_line, log) from None
        finally:
            if tmp.exists():
                shutil.rmtree(tmp, ignore_errors=True)
    out_dir.mkdir(parents=True, exist_ok=True)
    raw.to_csv(out_dir / "table.csv", index=False)
    direction = np.where(raw["leg"] % 2 == 0, foot.first_dir, -foot.first_dir)   # direction of motion per leg
    df = pd.DataFrame({"displacement_mm": raw["displacement_mm"], "leg": raw["leg"],
                       "theta_deg": mean_theta_deg(raw), "theta_left_deg": raw["theta_left_deg"],
                       "theta_right_deg": raw["theta_right_deg"],
                       "resistance_N": -direction * raw["force_x_total_N"],
                       "resistance_intruder_N": -direction * raw["force_x_intruder_N"]})
    df.attrs.update({k: raw.attrs[k] for k in ("n_spheres", "steps", "particle_steps_per_s", "dt_s")})
    df.attrs["bed_packing_fraction"] = raw.attrs.get("bed_packing_fraction", float("nan"))
    df.attrs["bed"] = scene.dem["bed"]
    df.attrs["dem_run"] = key
    from_cache = "cached_run" in raw.attrs
    df.attrs["cached"] = int(from_cache)
    # wall_s: this run's time; run_wall_s: the LIGGGHTS run's own (an earlier run's when cached)
    df.attrs["run_wall_s"] = raw.attrs["wall_s"]
    for k in ("run_utc", "run_commit", "engine"):
        if raw.attrs.get(k) is not None:
            df.attrs[k] = raw.attrs[k]
    df.attrs["wall_s"] = time.perf_counter() - t0 if from_cache else raw.attrs["wall_s"]
    return df


def _replace_entry(new: Path, entry: Path):
    """Put the finished folder new at the cache entry's place (an old entry is moved aside, then removed)."""
    old = new.with_name(new.name + "-old")
    os.replace(entry, old)
    os.replace(new, entry)
    shutil.rmtree(old, ignore_errors=True)


def rft_burrow(scene: Scene) -> pd.DataFrame:
    """The quasi-static burrower of rft_model (triangle drive)."""
    if scene.waveform != "triangle":
        raise ValueError("the rft burrow runner drives a triangle wave only; use fidelity fmu for sine")
    t0 = time.perf_counter()
    r = burrow(design(scene.design), scene.stroke_mm * 1e-3, scene.period_s, mobilisation_m=scene.mobilisation_mm * 1e-3,
               n_cycles=scene.n_cycles, samples_per_half=SAMPLES_PER_HALF)
    df = pd.DataFrame({"time_s": r.t_s, "x_front_mm": r.x_front_m * 1e3, "x_rear_mm": r.x_rear_m * 1e3,
                       "x_body_mm": r.x_body_m * 1e3, "theta_front_deg": np.degrees(r.theta_front_rad),
                       "theta_rear_deg": np.degrees(r.theta_rear_rad), "force_front_N": r.force_front_N,
                       "force_rear_N": r.force_rear_N, "actuator_force_N": r.actuator_force_N})
    df.attrs.update(wall_s=time.perf_counter() - t0, translation_ratio=r.translation_ratio,
                    mean_power_W=r.mean_power_W)
    return df


def fmu_burrow(scene: Scene, fmi_version: int = 2) -> pd.DataFrame:
    """The built FMU as a co-simulation through fmpy (the importer any user would use)."""
    from fmpy import simulate_fmu
    path = FMU_PATHS[fmi_version]
    if not path.exists():
        raise FileNotFoundError(f"{path} is missing: {FMU_HINT}")
    t0 = time.perf_counter()
    start = {"design": list(DESIGNS).index(scene.design) + 1, "stroke_m": scene.stroke_mm * 1e-3,
             "period_s": scene.period_s, "mobilisation_length_m": scene.mobilisation_mm * 1e-3,
             "waveform": 1 if scene.waveform == "triangle" else 2}
    outputs = ["x_front_m", "x_rear_m", "x_body_m", "theta_front_rad", "theta_rear_rad", "force_front_N",
               "force_rear_N", "actuator_force_N", "translation_ratio", "mean_power_W", "cycle_count"]
    res = simulate_fmu(str(path), start_time=0.0, stop_time=scene.n_cycles * scene.period_s,
                       output_interval=scene.period_s / (2 * SAMPLES_PER_HALF), start_values=start, output=outputs)
    df = pd.DataFrame({"time_s": res["time"], "x_front_mm": res["x_front_m"] * 1e3, "x_rear_mm": res["x_rear_m"] * 1e3,
                       "x_body_mm": res["x_body_m"] * 1e3, "theta_front_deg": np.degrees(res["theta_front_rad"]),
                       "theta_rear_deg": np.degrees(res["theta_rear_rad"]), "force_front_N": res["force_front_N"],
                       "force_rear_N": res["force_rear_N"], "actuator_force_N": res["actuator_force_N"]})
    df.attrs.update(wall_s=time.perf_counter() - t0, translation_ratio=float(res["translation_ratio"][-1]),
                    mean_power_W=float(res["mean_power_W"][-1]), cycle_count=int(res["cycle_count"][-1]),
                    fmi_version=fmi_version)
    return df
