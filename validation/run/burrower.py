"""The whole burrower in DEM (issue 22, items 2-5): both foot pairs in one LIGGGHTS bed (in.burrower, in the
child validation.run.burrower_child), driven by the quasi-static master: the actuator's extension
prescribed (a triangle 0 -> stroke -> 0 at the paper's period), each exchange gives each pair its
displacement increment and reads back its resistance (the grains' mean x-force on it over the exchange), the
split of the next increment from validation.analysis.quasi_static_split.front_share, the rule of
validation.run.quasi_static.run_master.  Resumable across sittings: at a checkpoint the LIGGGHTS restart,
the master's state and the table so far are written (compressed) into a folder the archive commits while
the run is in progress.  The checkpoints are the scene's schedule (BurrowerScene.checkpoint_schedule): every
run, broken into sittings or not, restarts its LIGGGHTS child at each, and a sitting's budget ends it only
there, so a run's table does not depend on when its sittings ended.

The derivation and the choices behind it: docs/burrower.md.
"""
from __future__ import annotations

import csv
import gzip
import io
import json
import math
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

from validation.analysis.quasi_static_split import cycle_translation_ratios, front_share
from validation.paths import DECK_DIR, REPO
from validation.run.lifecycle import Child
from validation.run.liggghts import LiggghtsError, _fmt, ensure_bed, first_error_line, packing_fraction
from validation.run.meshes import write_closed_intruder, write_foot_meshes
from validation.run.resumable import _gzip_file
from validation.spec.burrower import INFLUENCE_HEIGHTS, BurrowerScene
from validation.spec.dem import BedSpec

STOPPED = 3
STATE = "state.json"
JOB = "job.json"
RESTART_GZ = "burrower.restart.gz"
TABLE_GZ = "burrower_table.csv.gz"
COLUMNS = ("exchange", "cycle", "extension", "phi", "extension_m", "x_front_m", "x_rear_m", "force_x_front_N",
           "force_x_rear_N", "theta_left_front_deg", "theta_right_front_deg", "theta_left_rear_deg",
           "theta_right_rear_deg", "resist_front_N", "resist_rear_N")
#: A DEM pair's resistance is what it takes to move it: a pair answers with the grains' mean force over an
#: exchange in which it took at least this share of the increment, and holds that answer while it stands (its
#: grains relax within a few steps once it stops, so the force on a standing pair is not its resistance;
#: docs/burrower.md).  Choice of this project.
MIN_PROBE_SHARE = 0.25


class DemPairs:
    """The LIGGGHTS child of validation.run.burrower_child, spoken to line by line."""

    def __init__(self, job_path: Path, out_dir: Path):
        self.out_dir = out_dir
        job = json.loads(job_path.read_text())
        self.log, self.screen = Path(job["log"]), Path(job["screen"])
        self.err = open(out_dir / "child_stderr.txt", "ab")
        self.t0 = time.monotonic()
        self.proc = Child([sys.executable, "-m", "validation.run.burrower_child", str(job_path)], cwd=REPO,
                          stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self.err)
        first = self._read()
        self.dt_s, self.n, self.n_atoms = first[0], int(first[1]), int(first[2])

    def _fail(self, what: str):
        self.proc.kill()
        self.err.close()
        err = first_error_line(self.log, self.screen)
        if err is None:
            tail = (self.out_dir / "child_stderr.txt").read_text(errors="replace").strip().splitlines()[-1:]
            err = f"the burrower's LIGGGHTS child {what}" + (f": {tail[0]}" if tail else "")
        raise LiggghtsError(err, self.log)

    def _send(self, text: str):
        try:
            self.proc.proc.stdin.write(text.encode())
            self.proc.proc.stdin.flush()
        except BrokenPipeError:
            self._fail("stopped")

    def _read(self) -> list[float]:
        line = self.proc.proc.stdout.readline()
        if not line:
            self._fail("stopped")
        return [float(w) for w in line.split()]

    def move(self, dx_front_m: float, dx_rear_m: float) -> list[float]:
        """(mean force front, rear, x front, x rear, theta LF, RF, LR, RR) after moving both pairs."""
        self._send(f"move {dx_front_m!r} {dx_rear_m!r}\n")
        return self._read()

    def checkpoint(self, path: Path):
        self._send(f"checkpoint {path}\n")
        if self.proc.proc.stdout.readline().strip() != b"ok":
            self._fail("did not write its checkpoint")

    def finish(self) -> tuple[int, float | None, float]:
        """(spheres at the end, the child's CPU seconds, its wall seconds)."""
        self._send("end\n")
        n_end = int(self._read()[0])
        self.proc.wait(120)
        self.err.close()
        return n_end, self.proc.cpu_s, time.monotonic() - self.t0


def _write_meshes(scene: BurrowerScene, out_dir: Path):
    """Both pairs' foot meshes (and the closed fold's intruder) into out_dir/meshes; the foot design."""
    f = scene.foot_design
    write_foot_meshes(out_dir / "meshes", f.l_m, f.h_m, f.t_m, f.w_c_m)
    if scene.fold == "closed":
        write_closed_intruder(out_dir / "meshes", f.l_m, f.h_m, f.w_c_m, scene.fold_walls_m())
    return f


def write_job(scene: BurrowerScene, bed: BedSpec, out_dir: Path, cache_dir: Path | None = None,
              progress: bool = False) -> Path:
    """Check the scene, make its bed (cached), write the meshes and the child's job; return the job file."""
    scene.validate(bed)
    cached = ensure_bed(bed, cache_dir, progress=progress)
    out_dir = Path(out_dir).resolve()
    out_dir.mkdir(parents=True, exist_ok=True)
    f = _write_meshes(scene, out_dir)
    top_z = cached.surface_z_m - scene.foot_top_depth_m()
    variables = scene.deck_vars(bed, top_z)
    job = {"deck": str(DECK_DIR / "in.burrower"), "log": str(out_dir / "log.burrower"),
           "screen": str(out_dir / "screen.txt"), "variables": {k: _fmt(x) for k, x in variables.items()},
           "paths": {"bed_restart": str(cached.restart), "mesh_dir": str(out_dir / "meshes"),
                     "status_file": str(out_dir / "burrower_status.txt")},
           "law": {"locked": scene.locked, "theta_max_deg": f.theta_max_deg, "theta_closed_deg": 0.0,
                   "hinge_damping_Nms": scene.hinge_damping_Nms, "omega_cap_rad_s": scene.omega_cap_rad_s},
           "scene": scene.as_dict(), "bed": bed.as_dict(), "bed_key": cached.folder.name,
           "bed_packing_fraction": packing_fraction(cached.folder / "bed_atoms.txt", bed.box_x_m, bed.box_y_m,
                                                    cached.surface_z_m),
           "foot_top_z_m": top_z}
    path = out_dir / "burrower_job.json"
    path.write_text(json.dumps(job, indent=1))
    return path


def job_for(scene: BurrowerScene, bed: BedSpec, out_dir: Path, checkpoint_dir: Path, cache_dir: Path | None = None,
            progress: bool = False) -> Path:
    """The job of a run in out_dir: from its checkpoint's job when it is in progress (another machine needs
    no bed: the checkpoint carries the grains), else written afresh (write_job, the bed built if need be)."""
    kept = Path(checkpoint_dir) / JOB
    if not (Path(checkpoint_dir) / STATE).exists():
        return write_job(scene, bed, out_dir, cache_dir, progress)
    job = json.loads(kept.read_text())
    if job["scene"] != json.loads(json.dumps(scene.as_dict())) or job["bed"] != json.loads(json.dumps(bed.as_dict())):
        raise ValueError(f"the checkpoint in {checkpoint_dir} is of another scene or bed: remove it to start again")
    out_dir = Path(out_dir).resolve()
    out_dir.mkdir(parents=True, exist_ok=True)
    _write_meshes(scene, out_dir)
    job.update(log=str(out_dir / "log.burrower"), screen=str(out_dir / "screen.txt"))
    job["paths"].update(mesh_dir=str(out_dir / "meshes"), status_file=str(out_dir / "burrower_status.txt"),
                        bed_restart="(the checkpoint's)")
    path = out_dir / "burrower_job.json"
    path.write_text(json.dumps(job, indent=1))
    return path


def _sitting_job(job_path: Path, restart: Path | None) -> Path:
    """The child's job of this sitting: the bed's restart, or a checkpoint's (resume = 1)."""
    job = json.loads(job_path.read_text())
    job["variables"]["resume"] = "1" if restart else "0"
    if restart:
        job["paths"]["bed_restart"] = str(restart)
        job["paths"]["status_file"] = str(job_path.parent / "resume_status.txt")
    path = job_path.with_name("sitting_job.json")
    path.write_text(json.dumps(job, indent=1))
    return path


def _fresh_state(scene: BurrowerScene) -> dict:
    return {"cycle": 0, "half": 0, "k": 0, "r_f": None, "r_r": None, "f_f": 0.0, "f_r": 0.0, "s_f": 0.0, "s_r": 0.0,
            "x_f": 0.0, "x_r": 0.0, "body": [0.0], "half_strokes": [], "exchanges": 0, "sittings": 0,
            "wall_s": 0.0, "cpu_s": 0.0, "n_start": None, "front_tail_min_m": None, "rear_in_front_track": None,
            "closest_approach_m": None, "checkpoints": [], "children": 0,
            "checkpoint_overhead_s": [], "pending_overhead_t0": None, "restart_bytes": None}


def _rows_csv(rows: list) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    for r in rows:
        w.writerow([repr(x) if isinstance(x, float) else x for x in r])
    return buf.getvalue()


def run_sitting(job_path: Path, checkpoint_dir: Path, stop_after: int | None = None,
                sitting_s: float | None = None) -> int:
    """One sitting of the run whose job is job_path: from the checkpoint in checkpoint_dir if there is one,
    else from the bed.  The run passes through its scheduled checkpoints (BurrowerScene.checkpoint_schedule)
    whether or not the sitting ends there: at each one the restart, the table so far and the master's state
    go into checkpoint_dir, the LIGGGHTS child ends and a new one goes on from that restart.  A budget ends
    the sitting only there: at the first scheduled checkpoint at which stop_after exchanges of this sitting
    were run or sitting_s seconds have passed (STOPPED).  At the run's end: 0, the table in the job's folder
    (burrower_table.csv) and result.json."""
    t_sitting, done_here, first = time.monotonic(), 0, True
    while True:
        finished, n = _leg(Path(job_path), Path(checkpoint_dir), first)
        first, done_here = False, done_here + n
        if finished:
            return 0
        if ((stop_after is not None and done_here >= stop_after)
                or (sitting_s is not None and time.monotonic() - t_sitting >= sitting_s)):
            return STOPPED


def _leg(job_path: Path, ck: Path, new_sitting: bool) -> tuple[bool, int]:
    """One LIGGGHTS child: from the checkpoint in ck (or the bed) to the next scheduled checkpoint (written
    into ck) or the run's end.  (finished, exchanges run)."""
    out = job_path.parent
    job = json.loads(job_path.read_text())
    scene = BurrowerScene(**{k: v for k, v in job["scene"].items() if k in BurrowerScene.__dataclass_fields__})
    state_file = ck / STATE
    if state_file.exists():
        state = json.loads(state_file.read_text())
        restart = out / "resume.restart"
        with gzip.open(ck / RESTART_GZ, "rb") as g, open(restart, "wb") as fo:
            shutil.copyfileobj(g, fo)
        rows_so_far = gzip.decompress((ck / TABLE_GZ).read_bytes()).decode()
    else:
        state, restart, rows_so_far = _fresh_state(scene), None, ""
    state["sittings"] += int(new_sitting)
    state["children"] += 1
    pairs = DemPairs(_sitting_job(job_path, restart), out)
    if state["pending_overhead_t0"] is not None and not new_sitting:
        # a checkpoint's cost: from the restart's writing to the new child's first answer (same sitting)
        state["checkpoint_overhead_s"].append(time.time() - state["pending_overhead_t0"])
    state["pending_overhead_t0"] = None
    if state["n_start"] is None:
        state["n_start"] = pairs.n_atoms
    x_front0, x_rear0 = float(job["variables"]["x_front"]), float(job["variables"]["x_rear"])
    box_x, l_m, h_m = float(job["variables"]["box_x"]), scene.foot_design.l_m, scene.foot_design.h_m
    grain = float(job["variables"]["grain_d"])
    n_half = scene.exchanges_per_half(pairs.dt_s)
    schedule = set(scene.checkpoint_schedule(pairs.dt_s))
    de = scene.stroke_m / n_half
    rows: list = []
    done_here = 0
    try:
        while state["cycle"] < scene.n_cycles:
            sign = +1 if state["half"] == 0 else -1
            if state["k"] == 0:
                # a reversal: neither pair has moved the new way yet; both take half the first increment
                state["r_f"] = state["r_r"] = 0.0
                state["s_f"] = state["s_r"] = 0.0
            while state["k"] < n_half:
                r_f, r_r = max(0.0, state["r_f"]), max(0.0, state["r_r"])
                phi = front_share(r_f, r_r, scene.split_width_rel * max(r_f, r_r), scene.rail_friction_N)
                fxf, fxr, xf, xr, *th = pairs.move(sign * phi * de, -sign * (1.0 - phi) * de)
                state["f_f"], state["f_r"] = fxf, fxr
                if phi >= MIN_PROBE_SHARE:
                    state["r_f"] = -sign * fxf
                if 1.0 - phi >= MIN_PROBE_SHARE:
                    state["r_r"] = sign * fxr
                state["s_f"] += phi * de
                state["s_r"] += (1.0 - phi) * de
                state["x_f"], state["x_r"] = xf, xr
                state["k"] += 1
                state["exchanges"] += 1
                ext = de * state["k"] if sign > 0 else scene.stroke_m - de * state["k"]
                rows.append((state["exchanges"], state["cycle"], int(sign > 0), phi, ext, xf, xr, fxf, fxr,
                             *(math.degrees(a) for a in th), state["r_f"], state["r_r"]))
                _track(state, x_front0 + xf, x_rear0 + xr, l_m, h_m)
                if x_rear0 + xr - l_m < grain or x_front0 + xf > box_x - grain:
                    raise LiggghtsError(f"the burrower left its bed: front hinge at {x_front0 + xf:.4f} m, rear at "
                                        f"{x_rear0 + xr:.4f} m in a {box_x:g} m box", pairs.log)
                done_here += 1
                if state["exchanges"] in schedule:
                    if state["k"] == n_half:
                        _close_half(state, sign)
                    _checkpoint(pairs, state, ck, out, rows_so_far + _rows_csv(rows), job_path)
                    return False, done_here
            _close_half(state, sign)
        n_end, cpu, wall = pairs.finish()
    except BaseException:
        pairs.proc.kill()
        raise
    state["cpu_s"] += cpu or 0.0
    state["wall_s"] += wall
    if n_end != state["n_start"]:
        raise LiggghtsError(f"{state['n_start'] - n_end} spheres left the box during the burrower run", pairs.log)
    if state["checkpoints"] != sorted(schedule):
        raise RuntimeError(f"the run was checkpointed at exchanges {state['checkpoints']}, its schedule is "
                           f"{sorted(schedule)}")
    text = ",".join(COLUMNS) + "\n" + rows_so_far + _rows_csv(rows)
    (out / "burrower_table.csv").write_text(text)
    result = summarise(state, scene, n_half, de, pairs.dt_s, pairs.n)
    (out / "result.json").write_text(json.dumps(result, indent=1))
    return True, done_here


def _track(state: dict, x_front_abs: float, x_rear_abs: float, l_m: float, h_m: float):
    """Whether the rear pair reaches the grains the front pair moved: the front's track ends a foot length
    behind its rearmost hinge position; the rear's foot ends at its hinge; INFLUENCE_HEIGHTS plate heights of
    disturbed grains around each (spec.burrower)."""
    tail = x_front_abs - l_m
    state["front_tail_min_m"] = tail if state["front_tail_min_m"] is None else min(state["front_tail_min_m"], tail)
    gap = state["front_tail_min_m"] - x_rear_abs
    state["closest_approach_m"] = gap if state["closest_approach_m"] is None else min(state["closest_approach_m"], gap)
    if state["rear_in_front_track"] is None and gap < INFLUENCE_HEIGHTS * h_m:
        state["rear_in_front_track"] = {"cycle": state["cycle"], "exchange": state["exchanges"]}


def _close_half(state: dict, sign: int):
    state["half_strokes"].append({"cycle": state["cycle"], "extension": sign > 0, "front_travel_m": state["s_f"],
                                  "rear_travel_m": state["s_r"], "anchoring_pair": "rear" if sign > 0 else "front",
                                  "backslip_m": state["s_r"] if sign > 0 else state["s_f"]})
    state["k"] = 0
    if state["half"] == 0:
        state["half"] = 1
    else:
        state["half"] = 0
        state["cycle"] += 1
        state["body"].append(0.5 * (state["x_f"] + state["x_r"]))


def _checkpoint(pairs: DemPairs, state: dict, ck: Path, out: Path, rows_text: str, job_path: Path):
    """Write the restart, the table so far and the state (each compressed but the state), then end the
    sitting: the next one starts from them here or on another machine."""
    ck.mkdir(parents=True, exist_ok=True)
    state["checkpoints"].append(state["exchanges"])
    state["pending_overhead_t0"] = time.time()
    raw = out / "checkpoint.restart"
    pairs.checkpoint(raw)
    _gzip_file(raw, ck / RESTART_GZ)
    state["restart_bytes"] = {"raw": raw.stat().st_size, "gzip": (ck / RESTART_GZ).stat().st_size}
    raw.unlink()
    tmp = out / "table_so_far.csv"
    tmp.write_text(rows_text)
    _gzip_file(tmp, ck / TABLE_GZ)
    tmp.unlink()
    n_end, cpu, wall = pairs.finish()
    state["cpu_s"] += cpu or 0.0
    state["wall_s"] += wall
    if n_end != state["n_start"]:
        raise LiggghtsError(f"{state['n_start'] - n_end} spheres left the box during the burrower run", pairs.log)
    if not (ck / JOB).exists():
        shutil.copyfile(job_path, ck / JOB)
    (ck / (STATE + ".tmp")).write_text(json.dumps(state, indent=1))
    os.replace(ck / (STATE + ".tmp"), ck / STATE)


def summarise(state: dict, scene: BurrowerScene, n_half: int, de: float, dt_s: float, n: int) -> dict:
    """What a finished run measured: R_T per cycle, each half-stroke's backslip, the master's figures."""
    rts = cycle_translation_ratios(state["body"], scene.stroke_m)
    per_cycle = []
    for c, rt in enumerate(rts):
        ext, con = (h for h in state["half_strokes"] if h["cycle"] == c)
        per_cycle.append({"cycle": c + 1, "translation_ratio": rt, "backslip_extension_mm": ext["backslip_m"] * 1e3,
                          "backslip_contraction_mm": con["backslip_m"] * 1e3})
    return {"scene": scene.as_dict(), "cycles": per_cycle, "half_strokes": state["half_strokes"],
            "translation_ratio_window": (state["body"][-1] - state["body"][0]) / (len(rts) * scene.stroke_m),
            "window_cycles": len(rts), "exchanges": state["exchanges"], "exchanges_per_half": n_half,
            "step_m": de, "dt_s": dt_s, "steps_per_exchange": n, "sittings": state["sittings"],
            "wall_s": state["wall_s"], "cpu_s": state["cpu_s"], "n_spheres": state["n_start"],
            "rear_in_front_track": state["rear_in_front_track"], "closest_approach_m": state["closest_approach_m"],
            # the scheduled checkpoints every run of this scene restarts at, broken into sittings or not (a
            # restart is not bitwise: docs/burrower.md); the run checks it passed through exactly these
            "checkpoint_schedule": {"per_half_stroke": scene.checkpoints_per_half_stroke,
                                    "exchanges": state["checkpoints"]},
            "children": state["children"], "checkpoint_overhead_s": state["checkpoint_overhead_s"],
            "restart_bytes": state["restart_bytes"]}


def run_burrower(job_path: Path, checkpoint_dir: Path, max_sittings: int | None = None,
                 sitting_s: float | None = None) -> int:
    """Sittings one after another until the run finishes (0) or max_sittings were run (STOPPED)."""
    k = 0
    while True:
        rc = run_sitting(job_path, checkpoint_dir, sitting_s=sitting_s)
        k += 1
        if rc == 0 or (max_sittings is not None and k >= max_sittings):
            return rc


def read_table(path: Path) -> list[dict]:
    """A finished run's table as a list of rows (numbers)."""
    with open(path) as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]
