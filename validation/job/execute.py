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
import threading
import time
from pathlib import Path

from validation.job.estimate import rough_cost_s
from validation.job.scene import scene_entry
from validation.run.lifecycle import Child, make_temp_dir, signals_blocked
from validation.spec.scenes import Scene


class _Progress:
    """Progress on stderr: a line per finished scene, and while scenes run a line at least every HEARTBEAT_S
    (a thread, so that a long scene, a blocked dask wait or a silent child never leaves the log quiet)."""
    HEARTBEAT_S = 8.0

    def __init__(self, scenes, enabled: bool, jobs: int, history_db=None):
        self.total = len(scenes)
        self.done = 0
        self.cost = {s.name: rough_cost_s(s, history_db) for s in scenes}
        self.running: dict[str, float] = {}
        self.finished_names: set[str] = set()
        self.jobs = max(1, jobs)
        self.t0 = time.monotonic()
        self.enabled = enabled
        self._lock = threading.RLock()
        self._stop = threading.Event()
        self._last = time.monotonic()
        self._thread = threading.Thread(target=self._beat, daemon=True) if enabled else None

    def __enter__(self):
        if self.enabled:
            self._say(f"validation: [0/{self.total}] starting {self.total} scene{'s' if self.total != 1 else ''} "
                      f"on {self.jobs} worker{'s' if self.jobs != 1 else ''}, about {self.left_s(time.monotonic()):.0f} s")
        if self._thread is not None:
            self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=2.0)

    def left_s(self, now: float) -> float:
        """The estimates of the scenes not finished, less what the running ones have had, over the workers
        they can keep busy."""
        left, n = 0.0, 0
        for name, cost in self.cost.items():
            if name in self.finished_names:
                continue
            ran = now - self.running[name] if name in self.running else 0.0
            left += max(0.0, cost - ran)
            n += 1
        return left / max(1, min(self.jobs, n))

    def _say(self, line: str):
        with self._lock:
            print(line, file=sys.stderr, flush=True)
            self._last = time.monotonic()

    def _beat(self):
        while not self._stop.wait(0.5):
            now = time.monotonic()
            with self._lock:                  # the main thread changes what it reads: read it held
                if now - self._last < self.HEARTBEAT_S or not self.running:
                    continue
                what = ", ".join(f"{n} ({now - t:.0f} s of about {self.cost[n]:.0f} s)" for n, t in self.running.items())
                self._say(f"validation: [{self.done}/{self.total}] running {what}; about {self.left_s(now):.0f} s "
                          f"left, {now - self.t0:.0f} s elapsed")

    def started(self, scene: Scene):
        with self._lock:
            self.running[scene.name] = time.monotonic()

    def finished(self, scene: Scene, entry: dict):
        with self._lock:
            self.done += 1
            self.running.pop(scene.name, None)
            self.finished_names.add(scene.name)
        if self.enabled:
            now = time.monotonic()
            wall = entry.get("wall_s")
            self._say(f"validation: [{self.done}/{self.total}] {scene.name}: {entry['status']}"
                      + (f" ({wall:.1f} s{', cached' if entry.get('cached') else ''})" if wall is not None else "")
                      + (f", reused {', '.join(entry['reused_results'])} (records.cache)" if entry.get("reused_results") else "")
                      + (f", about {self.left_s(now):.0f} s left" if self.done < self.total else "")
                      + f", {now - self.t0:.0f} s elapsed")


def _crashed(scene: Scene, why: str) -> dict:
    return {"status": "error", "kind": scene.kind, "fidelities": list(scene.fidelities), "gates": [], "metrics": {},
            "wall_s": None, "cached": False, "effects_simulated": scene.effects_simulated,
            "effects_skipped": scene.effects_skipped, "scene_hash": scene.content_hash, "error": why,
            "description": scene.description, "heavy": scene.heavy}


def run_local(scenes: list[Scene], root: Path, jobs: int, progress: bool = True, fresh: bool = False,
              history_db=None) -> dict:
    """Every scene in a worker process, at most ``jobs`` cores busy; returns name -> entry.  fresh: the DEM
    run cache is not read (its entries are made again); history_db: where the time estimates come from."""
    with _Progress(scenes, progress, jobs, history_db) as prog:
        return _run_local(scenes, root, jobs, progress, fresh, prog)


def _run_local(scenes, root: Path, jobs: int, progress: bool, fresh: bool, prog: _Progress) -> dict:
    pending = sorted(scenes, key=lambda s: prog.cost[s.name], reverse=True)   # the longest first: the shortest total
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
                job.write_bytes(pickle.dumps({"scene": sc, "folder": str(folder), "progress": progress,
                                             "fresh": fresh}))
                child = Child([sys.executable, "-m", "validation.job.worker", str(job)], cwd=str(Path.cwd()))
                running[sc.name] = (child, sc, need)
                prog.started(sc)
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
                prog.finished(sc, entries[name])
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


def _dask_task(scene: Scene, progress: bool, fresh: bool = False) -> tuple[dict, dict]:
    """On a dask worker: run the scene in a temporary folder and return its entry and files."""
    base = make_temp_dir(Path(tempfile.gettempdir()), "dask")
    try:
        folder = base / "scenes" / scene.name
        entry = scene_entry(scene, folder, progress=progress, fresh=fresh)
        files = {}
        for p in folder.rglob("*"):
            if p.is_file():
                files[str(p.relative_to(folder))] = p.read_bytes()
        return entry, files
    finally:
        shutil.rmtree(base, ignore_errors=True)


def run_dask(scenes: list[Scene], root: Path, address: str, progress: bool = True, fresh: bool = False,
             history_db=None) -> dict:
    """Every scene as a task on the dask.distributed scheduler at address; returns name -> entry."""
    from distributed import Client  # optional: only a --dask run needs a scheduler's client
    with _Progress(scenes, progress, len(scenes), history_db) as prog, Client(address, timeout=30) as client:
        return _run_dask(scenes, root, progress, fresh, prog, client)


def _run_dask(scenes, root: Path, progress: bool, fresh: bool, prog: _Progress, client) -> dict:
    from distributed import as_completed  # optional, as in run_dask
    entries = {}
    futures = {client.submit(_dask_task, sc, progress, fresh, pure=False, key=f"scene-{sc.name}-{os.getpid()}"): sc
               for sc in scenes}
    for sc in scenes:                     # submitted: from here each counts as running (dask says no more)
        prog.started(sc)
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
            prog.finished(sc, entry)
    except BaseException:
        client.cancel(list(futures))
        raise
    return {sc.name: entries[sc.name] for sc in scenes}
