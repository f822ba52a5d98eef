"""Resumable DEM foot runs (issue 22, item 5): a run longer than a sitting writes a checkpoint (its LIGGGHTS
restart file and its table so far, both gzip-compressed, and a small state file) into a folder the archive
can commit while the run is in progress, resumes from it in another process (another machine), and the
folder is removed once the run is archived.

    python -m validation.run.resumable job.json     (one sitting; started by run_resumable, never by hand)

exit 0: the run finished (its table in out_dir/foot_table.txt, in.finish passed); exit 3: the sitting ended
(stop_after_steps or sitting_s reached) with a checkpoint written.  The run is library-driven (in.foot with
external_hinge = 1, as validation.run.hinge drives it); a resumed sitting opens liggghts_inputs/in.resume
with the checkpoint's restart.  The default DEM runs (python -m validation dem, the archived 52) do not pass
here: their decks and runner are untouched.

The derivation and the choices behind it: docs/dem.md, section validation.run.resumable.
"""
from __future__ import annotations

import gzip
import json
import math
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

from validation.paths import DECK_DIR, IN_PROGRESS, REPO
from validation.run.hinge import Liggghts, OverdampedHinge, set_omega
from validation.run.liggghts import _fmt, ensure_bed
from validation.run.meshes import write_foot_meshes

STOPPED = 3
STATE = "state.json"
RESTART_GZ = "foot.restart.gz"
TABLE_GZ = "foot_table.txt.gz"
LAWS = ("locked", "overdamped")


def _gzip_file(src: Path, dst: Path):
    tmp = dst.with_name(dst.name + ".tmp")
    with open(src, "rb") as f, open(tmp, "wb") as raw:
        with gzip.GzipFile(fileobj=raw, mode="wb", mtime=0, filename="") as g:
            shutil.copyfileobj(f, g)
    os.replace(tmp, dst)


def _table_lines(path: Path) -> list[str]:
    """The rows of a fix-print table (its title line dropped)."""
    if not path.exists():
        return []
    return [ln for ln in path.read_text().splitlines(keepends=True) if ln.strip() and not ln.startswith("#")
            and not ln.startswith("time_s")]


def _sitting(job: dict) -> int:
    ck = Path(job["checkpoint_dir"])
    out = Path(job["paths"]["out_dir"])
    state_file = ck / STATE
    state = json.loads(state_file.read_text()) if state_file.exists() else None
    sitting_table = out / "sitting_table.txt"
    sitting_table.unlink(missing_ok=True)
    args = ["liggghts", "-log", job["log"], "-screen", job["screen"]]
    variables = dict(job["variables"])
    paths = dict(job["paths"], status_file=job["status_file"])
    if state is None:
        variables["external_hinge"] = "1"
        paths["table_file"] = str(sitting_table)
    else:
        restart = out / "resume.restart"
        with gzip.open(ck / RESTART_GZ, "rb") as g, open(restart, "wb") as f:
            shutil.copyfileobj(g, f)
        paths.update(resume_restart=str(restart), table_file=str(sitting_table))
        variables.update(step_drive_at=str(state["step_drive"]), n_start_at=str(state["n_start"]))
    for name, value in list(variables.items()) + list(paths.items()):
        args += ["-var", name, value]
    lmp = Liggghts(args)
    lmp.file(job["resume_deck"] if state is not None else job["deck"])
    dt = lmp.equal("dt")
    if state is None:
        state = {"step_drive": int(round(lmp.equal("step_drive"))), "n_start": int(round(lmp.equal("n_start"))),
                 "n_drive": int(round(lmp.equal("n_drive"))), "done": 0, "sittings": 0, "rows": 0}
    else:
        # forces at the checkpoint's step (the restart holds none): the hinge law reads the torques first
        lmp.command("run 0")
    state["sittings"] += 1
    v = {k: float(x) for k, x in job["variables"].items()}
    laws = None
    if job["law"] == "overdamped":
        th_max, th_closed = math.radians(v["theta_max_deg"]), math.radians(v["theta_closed_deg"])
        laws = [OverdampedHinge(v["hinge_damping"], v["omega_cap"], th_max, th_closed) for _ in range(2)]
    k = int(job["steps_per_call"])
    every = int(job["checkpoint_every_steps"])
    stop_after = job.get("stop_after_steps")
    t0 = time.perf_counter()
    first = True
    previous = _gzip_lines(ck / TABLE_GZ) if state["sittings"] > 1 else []    # rows of the sittings before

    def checkpoint():
        ck.mkdir(parents=True, exist_ok=True)
        lmp.command(f"write_restart {out / 'checkpoint.restart'}")
        _gzip_file(out / "checkpoint.restart", ck / RESTART_GZ)
        (out / "checkpoint.restart").unlink()
        rows = previous + _table_lines(sitting_table)
        tmp = out / "table_so_far.txt"
        tmp.write_text("".join(rows))
        _gzip_file(tmp, ck / TABLE_GZ)
        tmp.unlink()
        state["rows"] = len(rows)
        (ck / (STATE + ".tmp")).write_text(json.dumps(state, indent=1))
        os.replace(ck / (STATE + ".tmp"), ck / STATE)

    started_done = state["done"]
    while state["done"] < state["n_drive"]:
        if laws is not None:
            w_left = laws[0].step(lmp.equal("tauL"), lmp.equal("thL"), dt * k)
            w_right = laws[1].step(lmp.equal("tauR"), lmp.equal("thR"), dt * k)
            set_omega(lmp, "omega_z_left", -w_left)
            set_omega(lmp, "omega_z_right", w_right)
        n = min(k, state["n_drive"] - state["done"], every - state["done"] % every)
        lmp.command(f"run {n}" if first else f"run {n} pre no post no")
        first = False
        state["done"] += n
        sat = (stop_after is not None and state["done"] - started_done >= stop_after) or \
              (job.get("sitting_s") is not None and time.perf_counter() - t0 >= job["sitting_s"])
        if state["done"] < state["n_drive"] and (state["done"] % every == 0 or sat):
            # every checkpoint ends the sitting: the next one starts from the restart file whether it follows
            # at once or on another machine, so a run stopped there and one that was not pass through the
            # same states (docs/dem.md)
            checkpoint()
            lmp.close()
            return STOPPED
    if laws is not None:
        set_omega(lmp, "omega_z_left", 0.0)
        set_omega(lmp, "omega_z_right", 0.0)
    lmp.file(job["finish"])
    lmp.close()
    title = sitting_table.read_text().splitlines(keepends=True)[0]     # fix print's title line
    rows = previous + _table_lines(sitting_table)
    (out / "foot_table.txt").write_text(title + "".join(rows))
    (out / "resumable.json").write_text(json.dumps({**state, "rows": len(rows)}, indent=1))
    return 0


def _gzip_lines(path: Path) -> list[str]:
    with gzip.open(path, "rt") as g:
        return g.read().splitlines(keepends=True)


def main(job_path: str) -> int:
    sys.stdout.flush()
    return _sitting(json.loads(Path(job_path).read_text()))


# ---- the parent side ----------------------------------------------------------------------------------
def write_job(scene, bed, out_dir: Path, checkpoint_dir: Path, checkpoint_every_steps: int,
              stop_after_steps: int | None = None, sitting_s: float | None = None,
              cache_dir: Path | None = None) -> Path:
    """The job of a resumable run of FootScene scene (a library hinge: "library-overdamped", or a locked
    foot) in bed; its folder out_dir, its checkpoint folder checkpoint_dir.  Returns the job file."""
    if scene.active_margin_m > 0:
        raise ValueError("a resumable run integrates every grain: active_margin_m must be 0 "
                         f"(got {scene.active_margin_m!r}); the frozen zone is not carried by in.resume")
    law = "locked" if scene.hinge_locked else scene.hinge.split("-", 1)[-1]
    if law not in LAWS:
        raise ValueError(f"a resumable run needs hinge library-overdamped or a locked foot, got {scene.hinge!r}")
    if not (isinstance(checkpoint_every_steps, int) and checkpoint_every_steps >= 1):
        raise ValueError(f"checkpoint_every_steps must be an integer >= 1, got {checkpoint_every_steps!r}")
    cached = ensure_bed(bed, cache_dir, progress=False)
    out_dir = Path(out_dir).resolve()
    out_dir.mkdir(parents=True, exist_ok=True)
    foot = scene.foot
    write_foot_meshes(out_dir / "meshes", foot.l_m, foot.h_m, foot.t_m, foot.w_c_m)
    variables = scene.deck_vars(bed, cached.surface_z_m - scene.foot_top_depth_m)
    variables["external_hinge"] = 1
    paths = {"bed_restart": cached.restart, "mesh_dir": out_dir / "meshes", "out_dir": out_dir,
             "deck_dir": DECK_DIR}
    job = {"deck": str(DECK_DIR / "in.foot"), "resume_deck": str(DECK_DIR / "in.resume"),
           "finish": str(DECK_DIR / "in.finish"), "log": str(out_dir / "log.foot"),
           "screen": str(out_dir / "screen.txt"), "variables": {k: _fmt(v) for k, v in variables.items()},
           "paths": {k: str(v) for k, v in paths.items()}, "law": law, "steps_per_call": scene.steps_per_call,
           "status_file": str(out_dir / "foot_status.txt"), "checkpoint_dir": str(Path(checkpoint_dir).resolve()),
           "checkpoint_every_steps": checkpoint_every_steps, "stop_after_steps": stop_after_steps,
           "sitting_s": sitting_s}
    path = out_dir / "resumable_job.json"
    path.write_text(json.dumps(job, indent=1))
    return path


def run_sitting(job_path: Path, timeout_s: float = 3600.0) -> int:
    """One sitting in a child process (a LIGGGHTS ERROR may only kill the child): 0 done, 3 stopped."""
    p = subprocess.run([sys.executable, "-m", "validation.run.resumable", str(job_path)], cwd=REPO,
                       stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, timeout=timeout_s)
    if p.returncode not in (0, STOPPED):
        tail = p.stderr.decode(errors="replace").strip().splitlines()[-1:]
        raise RuntimeError(f"the resumable sitting failed (exit {p.returncode})" + (f": {tail[0]}" if tail else ""))
    return p.returncode


def run_resumable(job_path: Path, max_sittings: int | None = None, timeout_s: float = 3600.0) -> int:
    """Sittings one after another until the run finishes (0) or max_sittings were run (3: stopped, its
    checkpoint written)."""
    n = 0
    while True:
        rc = run_sitting(job_path, timeout_s)
        n += 1
        if rc == 0 or (max_sittings is not None and n >= max_sittings):
            return rc


def checkpoint_dir(run_key: str) -> Path:
    """Where a run's checkpoint is kept while it is in progress (committed with the archive)."""
    if not run_key or "/" in run_key or run_key.startswith("."):
        raise ValueError(f"a run key is one folder name (no '/', not starting with '.'), got {run_key!r}")
    return IN_PROGRESS / run_key


def discard_checkpoint(checkpoint_dir: Path):
    """Remove a run's checkpoint folder once the run is archived."""
    shutil.rmtree(checkpoint_dir, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
