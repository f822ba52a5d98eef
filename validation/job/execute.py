"""Where scenes run: local worker processes (``--jobs N``) or a dask.distributed scheduler (``--dask``).

Local: each scene runs in a child ``python -m validation.job.worker`` (validation.run.lifecycle.Child: its own
process group, killed with the harness even by SIGKILL), up to N at once, a DEM scene counting its MPI
ranks.  Dask: each scene runs as a task on the scheduler's workers in a temporary folder there, and its
files come back with its entry, so the workers need no shared file system.  Progress (scenes done of
total, time left) goes to stderr.
"""
from __future__ import annotations

import json
import os
import pickle
import shutil
import signal
import sys
import tempfile
import time
from pathlib import Path

from validation.job.estimate import rough_cost_s
from validation.job.scene import scene_entry
from validation.run.lifecycle import Child, make_temp_dir, signals_blocked
from validation.spec.scenes import Scene


class _Progress:
    def __init__(self, scenes, enabled: bool):
        self.total = len(scenes)
        self.done = 0
        self.left_s = sum(rough_cost_s(s) for s in scenes)
        self.t0 = time.monotonic()
        self.enabled = enabled

    def finished(self, scene: Scene, entry: dict, jobs: int):
        self.done += 1
        self.left_s = max(0.0, self.left_s - rough_cost_s(scene))
        if self.enabled:
            wall = entry.get("wall_s")
            print(f"validation: [{self.done}/{self.total}] {scene.name}: {entry['status']}"
                  + (f" ({wall:.1f} s{', cached' if entry.get('cached') else ''})" if wall is not None else "")
                  + (f", reused {', '.join(entry['reused'])} (records.cache)" if entry.get("reused") else "")
                  + (f", about {self.left_s / max(1, jobs):.0f} s left" if self.done < self.total else "")
                  + f", {time.monotonic() - self.t0:.0f} s elapsed", file=sys.stderr, flush=True)


def _crashed(scene: Scene, why: str) -> dict:
    return {"status": "error", "kind": scene.kind, "fidelities": list(scene.fidelities), "gates": [], "metrics": {},
            "wall_s": None, "cached": False, "effects_simulated": scene.effects_simulated,
            "effects_skipped": scene.effects_skipped, "scene_hash": scene.content_hash, "error": why,
            "description": scene.description, "heavy": scene.heavy}


def run_local(scenes: list[Scene], root: Path, jobs: int, progress: bool = True) -> dict:
    """Every scene in a worker process, at most ``jobs`` cores busy; returns name -> entry."""
    prog = _Progress(scenes, progress)
    pending = sorted(scenes, key=rough_cost_s, reverse=True)     # the longest first: the shortest total time
    running: dict[str, tuple[Child, Scene, int]] = {}
    entries = {}
    jobdir = make_temp_dir(root.parent, "jobs")
    try:
        while pending or running:
            busy = sum(c for _, _, c in running.values())
            while pending:
                sc = pending[0]
                need = max(1, sc.dem_ranks)
                if running and busy + need > jobs:
                    break
                pending.pop(0)
                folder = root / "scenes" / sc.name
                folder.mkdir(parents=True, exist_ok=True)
                job = jobdir / f"{sc.name}.pickle"
                job.write_bytes(pickle.dumps({"scene": sc, "folder": str(folder), "progress": progress}))
                child = Child([sys.executable, "-m", "validation.job.worker", str(job)], cwd=str(Path.cwd()))
                running[sc.name] = (child, sc, need)
                busy += need
            time.sleep(0.1)
            for name, (child, sc, _) in list(running.items()):
                rc = child.poll()
                if rc is None:
                    continue
                child.wait()
                del running[name]
                entry_file = root / "scenes" / name / "entry.json"
                if rc == 0 and entry_file.exists():
                    entries[name] = json.loads(entry_file.read_text())
                else:
                    entries[name] = _crashed(sc, f"the scene's worker process ended with status {rc}")
                prog.finished(sc, entries[name], jobs)
    finally:
        # on an interruption (or any error here): stop every worker and what it started; a second signal
        # waits until that is done
        with signals_blocked():
            for child, _, _ in running.values():
                child.signal_group(signal.SIGTERM)      # each worker kills its LIGGGHTS and removes its folders
            for child, _, _ in running.values():
                child.kill(grace_s=3.0)
            shutil.rmtree(jobdir, ignore_errors=True)
    return {sc.name: entries[sc.name] for sc in scenes}


def _dask_task(scene: Scene, progress: bool) -> tuple[dict, dict]:
    """On a dask worker: run the scene in a temporary folder and return its entry and files."""
    base = make_temp_dir(Path(tempfile.gettempdir()), "dask")
    try:
        folder = base / "scenes" / scene.name
        entry = scene_entry(scene, folder, progress=progress)
        files = {}
        for p in folder.rglob("*"):
            if p.is_file():
                files[str(p.relative_to(folder))] = p.read_bytes()
        return entry, files
    finally:
        shutil.rmtree(base, ignore_errors=True)


def run_dask(scenes: list[Scene], root: Path, address: str, progress: bool = True) -> dict:
    """Every scene as a task on the dask.distributed scheduler at address; returns name -> entry."""
    from distributed import (  # optional: only a --dask run needs a scheduler's client
        Client,
        as_completed,
    )
    prog = _Progress(scenes, progress)
    entries = {}
    with Client(address, timeout=30) as client:
        futures = {client.submit(_dask_task, sc, progress, pure=False, key=f"scene-{sc.name}-{os.getpid()}"): sc
                   for sc in scenes}
        try:
            for fut in as_completed(futures):
                sc = futures[fut]
                try:
                    entry, files = fut.result()
                except Exception as e:           # the task itself failed on the worker
                    entry, files = _crashed(sc, f"dask task failed: {type(e).__name__}: {e}".splitlines()[0]), {}
                folder = root / "scenes" / sc.name
                for rel, data in files.items():
                    (folder / rel).parent.mkdir(parents=True, exist_ok=True)
                    (folder / rel).write_bytes(data)
                entries[sc.name] = entry
                prog.finished(sc, entry, len(scenes))
        except BaseException:
            client.cancel(list(futures))
            raise
    return {sc.name: entries[sc.name] for sc in scenes}
