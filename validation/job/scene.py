"""One scene run into its folder: its entry of summary.json (status, gates with verdicts, metrics, wall time,
cache use, effects).  Run in a worker process (validation.job.worker) or on a dask worker."""
from __future__ import annotations

import time
from pathlib import Path

from validation.job.gates import scene_status, verdict
from validation.job.kinds import run
from validation.records.atomic import json_safe, write_json
from validation.run.liggghts import LiggghtsError
from validation.spec.scenes import Scene


def scene_entry(scene: Scene, folder: Path, progress: bool = True, fresh: bool = False) -> dict:
    """Run one scene into folder and return its entry of summary.json (status, gates with verdicts,
    metrics, wall time, cache use and where each reused result came from, effects; fresh: rerun what the DEM
    run cache holds).  A failed simulation does not raise: its entry has status
    "error", the error line and the log (kept inside folder)."""
    folder.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    entry = {"status": "error", "kind": scene.kind, "fidelities": list(scene.fidelities), "gates": [],
             "metrics": {}, "wall_s": None, "cached": False, "effects_simulated": scene.effects_simulated,
             "effects_skipped": scene.effects_skipped, "scene_hash": scene.content_hash,
             "description": scene.description, "heavy": scene.heavy}
    try:
        metrics = run(scene, folder, progress=progress, fresh=fresh)
    except LiggghtsError as e:
        entry["error"] = e.error_line
        if e.log_path is not None and Path(e.log_path).exists():
            log = Path(e.log_path).resolve()
            try:
                entry["log"] = str(log.relative_to(folder.resolve().parent.parent))
            except ValueError:
                entry["log"] = str(log)
    except (ValueError, RuntimeError, OSError) as e:
        entry["error"] = f"{type(e).__name__}: {e}".splitlines()[0][:500]
    else:
        runs = metrics.get("per_fidelity", {})
        cached = {f: r for f, r in runs.items() if r.get("cached")}
        entry.update(metrics=json_safe(metrics), cached=bool(cached), reused_results=list(metrics.get("reused", [])))
        if cached:
            entry["cached_fidelities"] = sorted(cached)
            entry["cached_run_wall_s"] = {f: r.get("run_wall_s") for f, r in cached.items()}
            entry["reused"] = {f: {"date": r.get("run_utc"), "commit": r.get("run_commit"), "engine": r.get("engine"),
                                   **({"runs": r["archived_runs"]} if r.get("archived_runs") else {})}
                               for f, r in cached.items()}
        entry["gates"] = [verdict(g, entry["metrics"]) for g in scene.gates]
        entry["status"] = scene_status(entry["gates"])
        missing = [g["metric"] for g in entry["gates"] if g["verdict"] == "error"]
        if missing:
            entry["error"] = (f"gate {missing[0]}: no finite figure at this path"
                              + (f" (and {len(missing) - 1} more gates)" if len(missing) > 1 else ""))
    entry["wall_s"] = time.perf_counter() - t0
    entry = json_safe(entry)
    write_json(folder / "entry.json", entry)
    return entry
