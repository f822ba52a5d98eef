"""The whole burrower in DEM as a campaign (both foot pairs in one bed, resumable runs): a plan's (case, seed) runs, each resumable
across sittings (its checkpoint committed under validation/reference-data/in-progress while it is in
progress, removed once it is archived), archived with provenance under validation/reference-data/dem-burrower,
the summary rewritten after every finished run.

    python -m validation dem burrower --plan burrower [--max-runs N] [--sitting-s S] [--status] [--dask ADDRESS]

The derivation and the choices behind it: docs/burrower.md.
"""
from __future__ import annotations

import gzip
import json
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

from validation.paths import BUILD
from validation.records import burrower_archive as archive_mod
from validation.records.atomic import json_bytes, write_folder
from validation.records.dem_archive import liggghts_version
from validation.records.provenance import provenance
from validation.run.burrower import STOPPED, job_for, run_sitting
from validation.run.liggghts import LiggghtsError
from validation.run.resumable import checkpoint_dir, discard_checkpoint
from validation.spec.burrower_plans import BurrowerCase, cost_scale, load_plan, plan_path

WORK = BUILD / "dem-burrower-work"


def run_one(case: BurrowerCase, seed: int, work: Path, ck: Path | None, sitting_s: float | None = None) -> dict:
    """One sitting of (case, seed) in work: {"stopped": True} at a scheduled checkpoint in ck (the first
    after sitting_s seconds), or {"record", "table_gz"} once the run is done (what the archive keeps of it)."""
    bed = case.bed_for(seed)
    code_hash = archive_mod.run_code_hash(case, seed)
    out = work / f"{case.name}-{seed}"
    if out.exists():
        shutil.rmtree(out)
    ck = ck or (out / "checkpoint")
    load0, t_start = os.getloadavg()[0], time.time()
    job = job_for(case.scene, bed, out, ck)
    rc = run_sitting(job, ck, sitting_s=sitting_s)
    if rc == STOPPED:
        return {"stopped": True}
    result = json.loads((out / "result.json").read_text())
    jobd = json.loads(job.read_text())
    record = {"case": case.name, "seed": seed, "result": result, "case_spec": case.as_dict(),
              "provenance": provenance(run_code_hash=code_hash, seed=seed, wall_s=result["wall_s"],
                                       cpu_s=result["cpu_s"], n_spheres=result["n_spheres"],
                                       sittings=result["sittings"], bed_key=jobd.get("bed_key"),
                                       bed_packing_fraction=jobd.get("bed_packing_fraction"),
                                       liggghts_version=liggghts_version(out / "log.burrower"),
                                       load_average_1min_start_end=[load0, os.getloadavg()[0]],
                                       last_sitting_started_utc=time.strftime("%Y-%m-%dT%H:%M:%SZ",
                                                                              time.gmtime(t_start)))}
    table = (out / "burrower_table.csv").read_bytes()
    shutil.rmtree(out, ignore_errors=True)
    return {"record": record, "table_gz": gzip.compress(table, mtime=0)}


def archive_one(result: dict, case: BurrowerCase, seed: int, archive: Path) -> dict:
    """Write a run_one result whole into the archive (records.atomic.write_folder)."""
    write_folder(archive_mod.run_dir(archive, case, seed), {"table.csv.gz": result["table_gz"],
                                                            "run.json": json_bytes(result["record"])})
    return result["record"]


def _dask_run(case: BurrowerCase, seed: int) -> dict:
    """On a dask worker: the whole run in one sitting, in a temporary folder of the worker's."""
    base = Path(tempfile.mkdtemp(prefix="dem-burrower-dask-"))
    try:
        return run_one(case, seed, base, None)
    finally:
        shutil.rmtree(base, ignore_errors=True)


def plan_status(plan: str, archive: Path | None = None) -> list[tuple[str, str, int]]:
    """(status, case, seed) of every planned run: missing, in-progress, fresh or stale."""
    archive = Path(archive or archive_mod.ARCHIVE_DIR)
    _, cases = load_plan(plan_path(plan))
    out = []
    for case in cases:
        for seed in case.seeds:
            st, _ = archive_mod.status(archive, case, seed)
            if st == "missing" and (checkpoint_dir(archive_mod.run_key(case, seed)) / "state.json").exists():
                st = "in-progress"
            out.append((st, case.name, seed))
    return out


def build(plan: str, archive: Path | None = None, max_runs: int | None = None, sitting_s: float | None = None,
          dask: str | None = None, rerun_stale: bool = False,
          in_progress_root: Path | None = None, log=sys.stderr) -> dict:
    """Run (or resume) every planned (case, seed) the archive lacks, at most max_runs of them, one at a time
    here (each sitting ended at the first of the run's scheduled checkpoints after sitting_s seconds, its
    checkpoint kept for the next sitting) or each as
    a whole run on the dask.distributed scheduler at dask (archived on this client as each finishes)."""
    archive = Path(archive or archive_mod.ARCHIVE_DIR)
    description, cases = load_plan(plan_path(plan))
    todo = []
    for case in cases:
        for seed in case.seeds:
            st, _ = archive_mod.status(archive, case, seed)
            if st == "missing" or (st == "stale" and rerun_stale):
                todo.append((case, seed))
            elif st == "stale":
                print(f"dem-burrower: {case.name} seed {seed} is STALE; kept (--rerun-stale reruns it)", file=log)
    if max_runs is not None:
        todo = todo[:max_runs]
    print(f"dem-burrower: {len(todo)} run(s) to do, archive {archive}", file=log, flush=True)
    for case, _ in todo[:1]:
        c = cost_scale(case)
        print(f"dem-burrower: {case.name}: about {c['n_spheres_est']} spheres x {c['steps']} steps", file=log)

    def ck_of(case, seed):
        key = archive_mod.run_key(case, seed)
        return (Path(in_progress_root) / key) if in_progress_root else checkpoint_dir(key)

    done, stopped, errors = 0, 0, []

    def finished(case, seed, result):
        nonlocal done
        rec = archive_one(result, case, seed, archive)
        discard_checkpoint(ck_of(case, seed))
        done += 1
        r = rec["result"]
        print(f"dem-burrower: done {case.name} seed {seed}: R_T {r['translation_ratio_window']:.3f}, "
              f"{r['wall_s']:.0f} s wall, {r['cpu_s']:.0f} s CPU", file=log, flush=True)
        write_summary(archive, description, cases)

    if dask is not None:
        from distributed import Client, as_completed  # optional: only a --dask run needs a scheduler's client
        with Client(dask, timeout=30) as client:
            futures = {client.submit(_dask_run, case, seed, pure=False,
                                     key=f"dem-burrower-{case.name}-{seed}-{os.getpid()}"): (case, seed)
                       for case, seed in todo}
            for fut in as_completed(futures):
                case, seed = futures[fut]
                try:
                    finished(case, seed, fut.result())
                except Exception as exc:      # a LIGGGHTS error or the task itself on the worker
                    errors.append(f"{case.name} seed {seed}: {exc}".splitlines()[0])
    else:
        WORK.mkdir(parents=True, exist_ok=True)
        for case, seed in todo:
            try:
                result = run_one(case, seed, WORK, ck_of(case, seed), sitting_s)
            except LiggghtsError as exc:
                errors.append(f"{case.name} seed {seed}: {exc}")
                print(f"dem-burrower: FAILED {case.name} seed {seed}: {exc}", file=log, flush=True)
                continue
            if result.get("stopped"):
                stopped += 1
                print(f"dem-burrower: {case.name} seed {seed} stopped at a checkpoint "
                      f"({ck_of(case, seed)}); the next sitting resumes it", file=log, flush=True)
                continue
            finished(case, seed, result)
    summary = write_summary(archive, description, cases)
    summary.update(errors=errors, stopped=stopped, done=done)
    return summary


def write_summary(archive: Path, description: str, cases: list) -> dict:
    return archive_mod.write_summary(archive, description, cases)
