"""Run the LIGGGHTS decks of liggghts_inputs/ in a child process and return pandas tables (Sec. 3.3.2).

A LIGGGHTS ERROR calls exit() inside LIGGGHTS, so every run is a child process (``liggghts``, ``mpirun`` or,
for the library-loop hinge, a Python child that loads libliggghts through ctypes); its ERROR line becomes a
``LiggghtsError`` carrying the line and the log's path.  Only validated numbers reach the child, as
``-var`` values in an argument list (never a shell).  Beds are cached under build/dem-cache/<hash>/.
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np
import pandas as pd

from validation.paths import DECK_DIR, DEM_CACHE
from validation.run.lifecycle import Child, make_temp_dir
from validation.run.meshes import world_boxes, write_closed_intruder, write_foot_meshes
from validation.spec.dem import TABLE_COLUMNS, BedSpec, FootScene, _check

CACHE_DIR = DEM_CACHE
LIGGGHTS = "liggghts"
CACHE_FORMAT = 1
BED_SETTLE_KE = 1e-6     # in.bed's settle_ke: a bed still moving above this is refused

class LiggghtsError(RuntimeError):
    """A LIGGGHTS run failed: ``error_line`` is its ERROR line (or what went wrong), ``log_path`` its log.
    ``reproducible``: the run itself said it failed (an ERROR line, spheres lost, a bed that did not settle),
    so the same inputs fail again; False for a time limit or an exit by a signal (the machine, not the run)."""

    def __init__(self, error_line: str, log_path: Path | str | None = None, reproducible: bool = True):
        self.error_line = error_line
        self.reproducible = reproducible
        self.log_path = Path(log_path) if log_path else None
        super().__init__(f"{error_line}" + (f" (log: {self.log_path})" if self.log_path else ""))


class CorruptBedError(RuntimeError):
    """A cached bed is missing a file or fails its checksum."""


def _fmt(value) -> str:
    """A number as LIGGGHTS reads it (repr keeps every digit of a float)."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"only numbers go into -var values, got {value!r}")
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if not math.isfinite(value):
        raise ValueError(f"-var values must be finite, got {value!r}")
    return repr(float(value))


def var_args(values: dict) -> list[str]:
    args = []
    for name, value in values.items():
        if not name.replace("_", "").isalnum():
            raise ValueError(f"bad deck variable name {name!r}")
        args += ["-var", name, _fmt(value)]
    return args


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def first_error_line(*paths: Path) -> str | None:
    """The first line starting with ERROR in the given files (log, screen)."""
    for path in paths:
        try:
            with open(path, errors="replace") as f:
                for line in f:
                    if line.lstrip().startswith("ERROR"):
                        return line.strip()
        except OSError:
            continue
    return None


def liggghts_command(deck: Path, variables: dict, log: Path, ranks: int = 1) -> list[str]:
    """The argument list of a deck run (no shell is involved)."""
    if not isinstance(ranks, int) or isinstance(ranks, bool) or not 1 <= ranks <= 64:
        raise ValueError(f"ranks must be an integer in [1, 64], got {ranks!r}")
    # stdbuf: LIGGGHTS's error->one() aborts without flushing stdio, so its screen must be line-buffered for the
    # ERROR line to reach screen.txt
    cmd = ["stdbuf", "-oL", "-eL", LIGGGHTS, "-in", str(deck), "-log", str(log)] + var_args(variables)
    if ranks > 1:
        cmd = ["mpirun", "--allow-run-as-root", "-np", str(ranks)] + cmd
    return cmd


def _progress_line(label: str, done_mm: float, total_mm: float, elapsed_s: float) -> str:
    frac = min(max(done_mm / total_mm, 0.0), 1.0) if total_mm > 0 else 0.0
    left = elapsed_s * (1 - frac) / frac if frac > 0.01 else float("nan")
    left_txt = f"~{left:5.0f} s left" if math.isfinite(left) else "estimating"
    return f"dem {label}: {done_mm:6.1f}/{total_mm:.1f} mm ({frac:4.0%}), {elapsed_s:5.0f} s elapsed, {left_txt}"


def _last_path_mm(table: Path) -> float:
    """Displacement of the last complete row of a growing table, in mm."""
    try:
        with open(table, "rb") as f:
            f.seek(0, os.SEEK_END)
            size = f.tell()
            f.seek(max(0, size - 4096))
            lines = f.read().decode(errors="replace").splitlines()
    except OSError:
        return 0.0
    for line in reversed(lines[:-1] if lines and not lines[-1].endswith("\n") else lines):
        parts = line.split()
        if len(parts) >= 2 and not parts[0].startswith(("#", "time")):
            try:
                return float(parts[1]) * 1e3
            except ValueError:
                continue
    return 0.0


def run_child(cmd: list[str], workdir: Path, log: Path, timeout_s: float | None = None, label: str = "",
              table: Path | None = None, total_mm: float = 0.0, progress: bool = True,
              usage: dict | None = None) -> float:
    """Run ``cmd`` in its own process group; raise LiggghtsError on an ERROR line, a non-zero exit or the time
    limit.  Progress (displacement done / total, time left) goes to stderr while it runs.  Returns wall s;
    ``usage`` (a dict) receives the child's cpu_s and peak_rss_mb (validation.run.lifecycle.Child)."""
    screen = workdir / "screen.txt"
    t0 = time.monotonic()
    last_print = 0.0
    with open(screen, "wb") as out:
        # its own process group, killed with this process even by SIGKILL (validation.run.lifecycle.Child)
        proc = Child(cmd, cwd=workdir, stdout=out, stderr=subprocess.STDOUT)
        try:
            while True:
                try:
                    rc = proc.wait(timeout=0.5)
                    break
                except subprocess.TimeoutExpired:
                    pass
                elapsed = time.monotonic() - t0
                if timeout_s is not None and elapsed > timeout_s:
                    proc.kill()
                    raise LiggghtsError(f"time limit of {timeout_s:g} s exceeded ({label})", log, reproducible=False)
                if progress and table is not None and elapsed - last_print >= 5.0:
                    last_print = elapsed
                    print(_progress_line(label, _last_path_mm(table), total_mm, elapsed), file=sys.stderr, flush=True)
        except BaseException:
            proc.kill()          # the whole group: mpirun and its ranks too
            raise
        proc.signal_group(signal.SIGKILL)    # nothing of the group outlives a finished run
    wall = time.monotonic() - t0
    if usage is not None:
        usage.update(cpu_s=proc.cpu_s, peak_rss_mb=proc.peak_rss_mb)
    err = first_error_line(log, screen)
    if err:
        raise LiggghtsError(err, log)
    if rc != 0:
        tail = screen.read_text(errors="replace").strip().splitlines()[-1:] or [""]
        raise LiggghtsError(f"LIGGGHTS exited with status {rc}: {tail[0]}", log, reproducible=False)
    return wall


def last_loop(log: Path) -> tuple[float, int, int] | None:
    """(seconds, steps, atoms) of the last "Loop time" line of a log: the drive of a deck-hinge run."""
    found = None
    with open(log, errors="replace") as f:
        for line in f:
            if line.startswith("Loop time of "):
                w = line.split()
                found = (float(w[3]), int(w[8]), int(w[11]))
    return found


def _read_status(path: Path) -> dict:
    out = {}
    if path.exists():
        for line in path.read_text().splitlines():
            parts = line.split()
            if line.strip().endswith(" DONE"):
                out[line.strip()] = True
            elif len(parts) == 2:
                try:
                    out[parts[0]] = float(parts[1])
                except ValueError:
                    out[parts[0]] = parts[1]
            elif line.strip():
                out[line.strip()] = True
    return out


# ---------------------------------------------------------------------------------------------------------
# bed cache

@dataclass(frozen=True)
class Bed:
    """A settled bed in the cache: its folder, restart file and manifest."""
    folder: Path
    manifest: dict

    @property
    def restart(self) -> Path:
        return self.folder / "bed.restart"

    @property
    def surface_z_m(self) -> float:
        return self.manifest["surface_z_m"]

    @property
    def n_spheres(self) -> int:
        return int(self.manifest["n_spheres"])


def bed_key(spec: BedSpec) -> str:
    """Hash of everything that shapes a bed: its deck variables, the deck's text and the cache format (and a
    graded bed's zone and in.zone; an ungraded bed keeps the key it had before the zone existed)."""
    extra = {"zone_vars": {k: _fmt(v) for k, v in spec.zone_deck_vars().items()},
             "zone_deck_sha256": _sha256(DECK_DIR / "in.zone")} if spec.graded else {}
    blob = json.dumps({"vars": {k: _fmt(v) for k, v in spec.deck_vars().items()},
                       "deck_sha256": _sha256(DECK_DIR / "in.bed"), "format": CACHE_FORMAT, **extra}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:20]


def surface_height_m(atoms_file: Path, spec: BedSpec) -> float:
    """Height of the bed's free surface: the median over 2d x 2d columns (away from the walls) of the top of
    the highest grain in each column."""
    data = np.loadtxt(atoms_file, skiprows=9, ndmin=2)   # id type x y z radius
    x, y, z, r = data[:, 2], data[:, 3], data[:, 4], data[:, 5]
    cell = 2 * spec.grain_d_m
    margin = 2 * spec.grain_d_m
    keep = (x > margin) & (x < spec.box_x_m - margin) & (np.abs(y) < 0.5 * spec.box_y_m - margin)
    if spec.graded:              # the surface the foot meets: the zone's (its fine grains need not settle level)
        keep &= (x > spec.zone_x_lo_m + margin) & (x < spec.zone_x_hi_m - margin) & \
            (np.abs(y) < spec.zone_y_half_m - margin)
    ix = np.floor(x[keep] / cell).astype(int)
    iy = np.floor((y[keep] + 0.5 * spec.box_y_m) / cell).astype(int)
    top = pd.Series(z[keep] + r[keep]).groupby([ix, iy]).max()
    return float(np.median(top.to_numpy()))


def packing_fraction(atoms_file: Path, box_x_m: float, box_y_m: float, surface_z_m: float) -> float:
    """Bulk solid fraction of a settled bed: the grains' volume over the box floor times the surface height
    (surface_height_m: the median of the column tops), walls and surface roughness included."""
    data = np.loadtxt(atoms_file, skiprows=9, ndmin=2)   # id type x y z radius
    return float(np.sum(4.0 / 3.0 * math.pi * data[:, 5] ** 3)) / (box_x_m * box_y_m * surface_z_m)


def check_bed(folder: Path) -> Bed:
    """Open a cached bed; CorruptBedError if its manifest, restart or checksum is wrong."""
    manifest_path = folder / "manifest.json"
    try:
        manifest = json.loads(manifest_path.read_text())
    except (OSError, ValueError) as exc:
        raise CorruptBedError(f"cached bed {folder}: manifest.json missing or unreadable ({exc})") from None
    restart = folder / "bed.restart"
    if not restart.exists():
        raise CorruptBedError(f"cached bed {folder}: bed.restart is missing")
    if _sha256(restart) != manifest.get("restart_sha256"):
        raise CorruptBedError(f"cached bed {folder}: bed.restart fails its sha256 checksum")
    return Bed(folder, manifest)


def ensure_bed(spec: BedSpec, cache_dir: Path | None = None, ranks: int = 1, timeout_s: float | None = None,
               rebuild_corrupt: bool = True, progress: bool = True) -> Bed:
    """The cached bed for ``spec``, poured and settled by in.bed when the cache misses (a graded bed: the cached
    ungraded bed, its zone regraded by in.zone).  The entry is built in a temporary folder and renamed into place, so no half-written entry survives.  A corrupt entry is
    rebuilt (``rebuild_corrupt``) or raises CorruptBedError."""
    spec.validate()
    cache_dir = Path(cache_dir or CACHE_DIR).resolve()
    folder = cache_dir / bed_key(spec)
    if folder.exists():
        try:
            return check_bed(folder)
        except CorruptBedError as exc:
            if not rebuild_corrupt:
                raise
            print(f"dem: {exc}; rebuilding it", file=sys.stderr)
            trash = make_temp_dir(cache_dir, "corrupt")
            os.replace(folder, trash / "entry")
            shutil.rmtree(trash, ignore_errors=True)
    base = ensure_bed(spec.base(), cache_dir, ranks, timeout_s, rebuild_corrupt, progress) if spec.graded else None
    cache_dir.mkdir(parents=True, exist_ok=True)
    tmp = make_temp_dir(cache_dir, folder.name)     # .tmp-<pid>-...: swept once this process is gone
    try:
        log = tmp / "log.bed"
        if base is None:
            cmd = liggghts_command(DECK_DIR / "in.bed", spec.deck_vars(), log, ranks)   # writes into its cwd, tmp
        else:                    # a graded bed: in.zone regrades the zone of the cached ungraded bed
            cmd = liggghts_command(DECK_DIR / "in.zone", {**spec.deck_vars(), **spec.zone_deck_vars()}, log, ranks)
            cmd += ["-var", "base_restart", str(base.restart)]
        wall = run_child(cmd, tmp, log, timeout_s, label="bed", progress=False)
        status = _read_status(tmp / "bed_status.txt")
        if "BED DONE" not in status:
            raise LiggghtsError("in.bed did not finish (no BED DONE in bed_status.txt)", log, reproducible=False)
        if base is not None:
            if int(status["n_inserted"]) != int(status["n_requested"]):
                raise LiggghtsError(f"in.zone inserted {int(status['n_inserted'])} of {int(status['n_requested'])} "
                                    "zone grains (the box above the zone is too small for the pour)", log)
            if int(status["n_final"]) != int(status["n_base"] - status["n_removed"] + status["n_inserted"]):
                raise LiggghtsError("spheres left the box while the graded bed settled", log)
        elif int(status["n_inserted"]) != spec.n_spheres:
            raise LiggghtsError(f"in.bed inserted {int(status['n_inserted'])} of {spec.n_spheres} spheres "
                                "(the box is too small for the pour)", log)
        if status["ke_ratio"] >= BED_SETTLE_KE:
            raise LiggghtsError(f"the bed did not settle: kinetic energy per grain {status['ke_ratio']:.3g} m g d "
                                f"after the deck's longest settling (limit {BED_SETTLE_KE:g})", log)
        if base is None and int(status["n_final"]) != int(status["n_inserted"]):
            raise LiggghtsError(f"{int(status['n_inserted'] - status['n_final'])} spheres left the box while the "
                                "bed settled", log)
        manifest = {
            "format": CACHE_FORMAT, "key": folder.name, "spec": spec.as_dict(),
            "n_spheres": int(status["n_final"]), "surface_z_m": surface_height_m(tmp / "bed_atoms.txt", spec),
            "t_rayleigh_s": status["t_rayleigh_s"], "dt_s": status["dt_s"], "ke_ratio": status["ke_ratio"],
            "build_wall_s": wall, "ranks": ranks, "restart_sha256": _sha256(tmp / "bed.restart"),
        }
        if base is not None:
            manifest.update(base_key=base.folder.name, base_build_wall_s=base.manifest.get("build_wall_s"),
                            base_surface_z_m=base.surface_z_m,
                            n_zone_removed=int(status["n_removed"]), n_zone_grains=int(status["n_inserted"]))
        (tmp / "manifest.json").write_text(json.dumps(manifest, indent=1))
        try:
            os.rename(tmp, folder)
        except OSError:            # another process finished the same bed first: keep theirs
            shutil.rmtree(tmp, ignore_errors=True)
        return check_bed(folder)
    except BaseException as exc:
        if isinstance(exc, LiggghtsError):
            # the temporary folder goes: keep the failed build's log with the error, for the caller to file
            exc.logs = {p.name: p.read_bytes() for p in (tmp / "log.bed", tmp / "screen.txt") if p.exists()}
        shutil.rmtree(tmp, ignore_errors=True)
        raise


# ---------------------------------------------------------------------------------------------------------
# foot runs

def read_table(path: Path) -> pd.DataFrame:
    """The deck's table as a DataFrame with units in the column names (lengths in mm, SI otherwise)."""
    with open(path) as f:
        header = f.readline().split()
    raw = pd.read_csv(path, sep=r"\s+", skiprows=1, names=header, comment="#")
    df = pd.DataFrame({TABLE_COLUMNS[c][0]: raw[c] * TABLE_COLUMNS[c][1] for c in header})
    df["leg"] = df["leg"].astype(int)
    df["n_spheres"] = df["n_spheres"].astype(int)
    return df


def run_scene(scene: FootScene, bed: BedSpec, out_dir: Path, ranks: int = 1, timeout_s: float | None = None,
              progress: bool = True, cache_dir: Path | None = None) -> pd.DataFrame:
    """Run one foot scene and return its table.  ``df.attrs`` holds the run's figures (wall_s, n_spheres,
    steps, particle_steps_per_s, dt_s, the scene and bed)."""
    scene.validate(bed)
    if timeout_s is not None:
        _check("timeout_s", timeout_s, 1.0, 1e6, unit=" s")
    if scene.hinge != "deck" and ranks != 1:
        raise ValueError(f"ranks must be 1 for the library-loop hinge ({scene.hinge}), got {ranks}")
    cached = ensure_bed(bed, cache_dir, ranks=ranks, timeout_s=timeout_s, progress=progress)
    out_dir = Path(out_dir).resolve()
    if out_dir.exists():
        for stale in ("foot_table.txt", "foot_status.txt", "log.foot", "screen.txt", "run.json", "table.csv",
                      "hinge_timing.json"):
            (out_dir / stale).unlink(missing_ok=True)
    out_dir.mkdir(parents=True, exist_ok=True)
    foot = scene.foot
    write_foot_meshes(out_dir / "meshes", foot.l_m, foot.h_m, foot.t_m, foot.w_c_m)
    if scene.vtk_every_m > 0:
        (out_dir / "vtk").mkdir(exist_ok=True)
    log = out_dir / "log.foot"
    top_z = cached.surface_z_m - scene.foot_top_depth_m
    variables = scene.deck_vars(bed, top_z)
    paths = {"bed_restart": cached.restart, "mesh_dir": out_dir / "meshes", "out_dir": out_dir,
             "deck_dir": DECK_DIR}
    if scene.fold == "closed":
        paths["bed_restart"] = _clear_fold(scene, bed, cached, top_z, out_dir, timeout_s)
    (out_dir / "scene.json").write_text(json.dumps({"scene": scene.as_dict(), "bed": bed.as_dict(),
                                                    "bed_key": cached.folder.name, "foot_top_z_m": top_z,
                                                    "bed_packing_fraction": packing_fraction(
                                                        cached.folder / "bed_atoms.txt", bed.box_x_m, bed.box_y_m,
                                                        cached.surface_z_m),
                                                    "variables": variables}, indent=1, default=str))
    if scene.hinge == "deck":
        cmd = liggghts_command(DECK_DIR / "in.foot", variables, log, ranks)
        # paths are not numbers: they are ours (never user text), passed as separate arguments
        for name, path in paths.items():
            cmd += ["-var", name, str(path)]
    else:
        job = {"deck": str(DECK_DIR / "in.foot"), "finish": str(DECK_DIR / "in.finish"), "log": str(log),
               "variables": {k: _fmt(v) for k, v in variables.items()},
               "paths": {k: str(v) for k, v in paths.items()},
               "law": scene.hinge.split("-", 1)[1], "steps_per_call": scene.steps_per_call,
               "status_file": str(out_dir / "foot_status.txt"), "timing_file": str(out_dir / "hinge_timing.json")}
        (out_dir / "hinge_job.json").write_text(json.dumps(job, indent=1))
        cmd = ["stdbuf", "-oL", "-eL", sys.executable, "-m", "validation.run.hinge", str(out_dir / "hinge_job.json")]
    label = f"{scene.design_name} {scene.drive}" + ("" if scene.plates else " bare") + f" [{scene.hinge}]"
    usage: dict = {}
    wall = run_child(cmd, out_dir, log, timeout_s, label=label, table=out_dir / "foot_table.txt",
                     total_mm=scene.path_m * 1e3, progress=progress, usage=usage)
    (out_dir / "run.json").write_text(json.dumps({"wall_s": wall, "ranks": ranks, **usage}))
    if scene.fold == "closed":   # the walls were cleared where in.foot put the intruder
        x_h0 = _read_status(out_dir / "foot_status.txt").get("x_h0_m")
        if x_h0 is None or abs(x_h0 - scene.hinge_start_x_m(bed)) > 1e-9:
            raise LiggghtsError(f"in.foot placed the hinges at x = {x_h0} m, in.fold cleared the fold walls at "
                                f"{scene.hinge_start_x_m(bed)!r} m", log)
    df = load_run(out_dir)
    df.to_csv(out_dir / "table.csv", index=False)
    return df


def _clear_fold(scene: FootScene, bed: BedSpec, cached: Bed, top_z: float, out_dir: Path,
                timeout_s: float | None) -> Path:
    """The closed fold (Sec. 2.1, validation.run.meshes): write intruder.stl with its fold walls and run in.fold,
    which deletes the grains the walls overlap; return the restart in.foot reads."""
    foot = scene.foot
    walls = scene.fold_walls_m()
    write_closed_intruder(out_dir / "meshes", foot.l_m, foot.h_m, foot.w_c_m, walls)
    (lo, hi) = world_boxes(walls, scene.hinge_start_x_m(bed), top_z)[0]
    names = ("grain_d", "grain_d_min", "density", "youngs", "poisson", "restitution", "friction", "friction_foot",
             "rolling", "dt_fraction", "box_x", "box_y")
    full = scene.deck_vars(bed, top_z)
    variables = {**{k: full[k] for k in names}, "fold_x_lo": lo[0], "fold_x_hi": hi[0], "fold_y_lo": lo[1],
                 "fold_y_hi": hi[1], "fold_z_lo": lo[2], "fold_z_hi": hi[2]}
    log = out_dir / "log.fold"
    restart = out_dir / "fold.restart"
    cmd = liggghts_command(DECK_DIR / "in.fold", variables, log)
    cmd += ["-var", "bed_restart", str(cached.restart), "-var", "out_restart", str(restart),
            "-var", "status_file", str(out_dir / "fold_status.txt")]
    run_child(cmd, out_dir, log, timeout_s, label="fold", progress=False)
    if "FOLD DONE" not in _read_status(out_dir / "fold_status.txt"):
        raise LiggghtsError("in.fold did not finish (no FOLD DONE in fold_status.txt)", log, reproducible=False)
    return restart


def load_run(out_dir: Path) -> pd.DataFrame:
    """A finished foot run read back from its folder: the table, with the run's figures in ``df.attrs``
    (LiggghtsError if the run did not finish or lost spheres)."""
    out_dir = Path(out_dir)
    log = out_dir / "log.foot"
    info = json.loads((out_dir / "scene.json").read_text())
    names = {f.name for f in fields(FootScene)}
    scene = FootScene(**{k: v for k, v in info["scene"].items() if k in names})
    status = _read_status(out_dir / "foot_status.txt")
    if "FOOT DONE" not in status:
        raise LiggghtsError("in.foot did not finish (no FOOT DONE in foot_status.txt)", log, reproducible=False)
    if status.get("n_lost", 0) > 0:
        raise LiggghtsError(f"{int(status['n_lost'])} spheres left the box during the foot run", log)
    run_info = out_dir / "run.json"
    usage = {"cpu_s": None, "peak_rss_mb": None}
    if run_info.exists():
        rec = json.loads(run_info.read_text())
        wall, ranks = rec["wall_s"], rec["ranks"]
        usage.update({k: rec.get(k) for k in usage})
    else:   # a run of an older runner: from the files' times
        wall = (out_dir / "foot_status.txt").stat().st_mtime - (out_dir / "scene.json").stat().st_mtime
        ranks = 1
    df = read_table(out_dir / "foot_table.txt")
    n = int(status["n_start"])
    steps = int(status["n_drive"]) + math.ceil(scene.settle_time_s / status["dt_s"])
    df.attrs["bed_packing_fraction"] = info.get("bed_packing_fraction", float("nan"))
    df.attrs.update(wall_s=wall, n_spheres=n, n_active=int(status.get("n_active", n)), steps=steps, particle_steps_per_s=n * steps / wall,
                    dt_s=status["dt_s"], t_rayleigh_s=status["t_rayleigh_s"], bed_key=info.get("bed_key"),
                    bed_surface_z_m=info.get("foot_top_z_m", float("nan")) + scene.foot_top_depth_m,
                    scene=scene.as_dict(), out_dir=str(out_dir), ranks=ranks, **usage)
    timing = out_dir / "hinge_timing.json"
    if scene.hinge != "deck" and timing.exists():
        df.attrs["hinge_timing"] = json.loads(timing.read_text())
        drive_s, drive_steps = df.attrs["hinge_timing"]["drive_wall_s"], df.attrs["hinge_timing"]["n_steps"]
    else:
        drive_s, drive_steps, _ = last_loop(log)
    # the drive alone (without start-up, bed reading and settling)
    df.attrs.update(drive_s=drive_s, drive_steps=drive_steps,
                    drive_particle_steps_per_s=n * drive_steps / drive_s if drive_s > 0 else float("nan"))
    return df
