"""The DEM reference set: its plan (cases x seeds), the archive of finished runs with their provenance, the
per-case facts with mean and spread, and staleness (Kim et al. 2023, Sec. 3.1, 3.3.2, 4.1, 4.2).

The derivation and the choices behind it: docs/dem.md, section validation.studies.dem_reference.
"""
from __future__ import annotations

import gzip
import io
import math
import os
import shutil
import sys
import tempfile
import threading
import time
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait
from pathlib import Path

from validation.analysis.compare import mean_theta_deg
from validation.analysis.dem_facts import FACT_KEYS, run_facts
from validation.paths import BUILD
from validation.records.atomic import json_bytes, write_folder
from validation.records.foot_views import VIEWS_FILE, build_views, read_views, views_bytes
from validation.records.dem_archive import (
    ARCHIVE_DIR,
    archived_state,
    deck_hash,
    liggghts_version,
    read_archived_table,
    record_failure,
    run_code_hash,
    run_dir,
    write_summary,
)
from validation.records.provenance import provenance
from validation.run.liggghts import (
    LiggghtsError,
    ensure_bed,
    packing_fraction,
    run_scene,
)
from validation.run.lifecycle import (
    Interrupted,
    install_signal_handlers,
    make_temp_dir,
    restore_signal_handlers,
    signals_blocked,
)
from validation.spec.plans import Case, plan, plan_runs, summary_cases
from validation.studies.stopping import stop_children_until


def run_one(case: Case, seed: int, work: Path, timeout_s: float | None = None, progress: bool = True) -> dict:
    """Run one (case, seed) in work (where it runs: locally or on a dask worker) and return what the archive
    keeps of it: {"record", "table_gz"} (the run.json record and the gzip of its table; with "views_gz", the top
    views of records.foot_views, when the case dumps frames: vtk_every_m > 0), or {"failure"} for a LIGGGHTS
    error ({"error_line", "wall_s", "code_hash", "reproducible"})."""
    bed = case.bed_for(seed)
    t_start = time.time()
    load0 = os.getloadavg()[0]
    # the provenance of what LIGGGHTS reads, taken before it reads it (an edit during the run is not its code)
    code_hash, decks = run_code_hash(case, seed), deck_hash()
    cached = ensure_bed(bed, ranks=case.ranks, timeout_s=timeout_s, progress=progress)
    out = work / f"{case.name}-{seed}"
    if out.exists():
        shutil.rmtree(out)
    t0 = time.monotonic()
    try:
        df = run_scene(case.scene, bed, out, ranks=case.ranks, timeout_s=timeout_s, progress=progress)
    except LiggghtsError as exc:
        return {"failure": {"error_line": exc.error_line, "log_path": str(exc.log_path) if exc.log_path else None,
                            "wall_s": time.monotonic() - t0,
                            "code_hash": code_hash, "reproducible": exc.reproducible}}
    wall = time.monotonic() - t0
    load1 = os.getloadavg()[0]
    packing = packing_fraction(cached.folder / "bed_atoms.txt", bed.box_x_m, bed.box_y_m, cached.surface_z_m)
    facts = run_facts(df, case.scene)
    facts["packing_fraction"] = packing
    record = {
        "case": case.name, "seed": seed, "facts": facts,
        "provenance": provenance(
            run_code_hash=code_hash, deck_hash=decks, seed=seed,
            liggghts_version=liggghts_version(out / "log.foot"), wall_s=wall,
            cpu_s=df.attrs.get("cpu_s"), peak_rss_mb=df.attrs.get("peak_rss_mb"),
            bed_build_wall_s=cached.manifest.get("build_wall_s"), bed_key=cached.folder.name,
            ranks=case.ranks, n_spheres=int(df.attrs["n_spheres"]), n_active=int(df.attrs["n_active"]),
            steps=int(df.attrs["steps"]), dt_s=df.attrs["dt_s"],
            drive_particle_steps_per_s=df.attrs["drive_particle_steps_per_s"],
            load_average_1min_start_end=[load0, load1],
            started_utc=time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(t_start))),
        "case_spec": case.as_dict(),
    }
    buf = io.StringIO()
    df.to_csv(buf, index=False, float_format="%.6g")
    views = views_bytes(build_views(out, df, case.scene)) if case.scene.vtk_every_m > 0 else None
    if views is not None:
        record["views"] = {"file": VIEWS_FILE, "bytes": len(views)}
    shutil.rmtree(out, ignore_errors=True)         # the dumps too: the archive keeps only the views' slabs
    # gzip with no name and mtime 0 (records.atomic.write_gzip's bytes): the same table, the same file
    return {"record": record, "table_gz": gzip.compress(buf.getvalue().encode(), mtime=0),
            **({"views_gz": views} if views is not None else {})}


def archive_one(result: dict, case: Case, seed: int, archive: Path) -> dict:
    """Write a run_one result whole into the archive (temporary folder, then rename); a reproducible
    failure is recorded, and every failure raised as LiggghtsError."""
    if "failure" in result:
        f = result["failure"]
        if f["reproducible"]:
            record_failure(archive, case, seed, f["error_line"], f["wall_s"], code_hash=f["code_hash"])
        raise LiggghtsError(f["error_line"], f["log_path"], reproducible=f["reproducible"])
    record = result["record"]
    views = {VIEWS_FILE: result["views_gz"]} if result.get("views_gz") is not None else {}
    write_folder(run_dir(archive, case, seed), {"table.csv.gz": result["table_gz"], **views,
                                                "run.json": json_bytes(record)})
    return record


def build_one(case: Case, seed: int, archive: Path, work: Path, timeout_s: float | None = None,
              progress: bool = True) -> dict:
    """Run one (case, seed) and write it whole into the archive."""
    return archive_one(run_one(case, seed, work, timeout_s, progress), case, seed, archive)


def _dask_run(case: Case, seed: int, timeout_s: float | None, progress: bool) -> dict:
    """On a dask worker: run_one in a temporary folder of the worker's."""
    base = Path(tempfile.mkdtemp(prefix="dem-dask-"))
    try:
        return run_one(case, seed, base, timeout_s, progress)
    finally:
        shutil.rmtree(base, ignore_errors=True)


def pick_cases(cases: list[Case], only: tuple[str, ...] | None, which: str) -> list[Case]:
    """The cases named in ``only`` (each a case of the plan ``which``, once), in that order; all of them when
    ``only`` is None.  A name the plan lacks is refused with the names it has."""
    if only is None:
        return cases
    by_name = {c.name: c for c in cases}
    for name in only:
        if name not in by_name:
            raise ValueError(f"--case {name!r} is not a case of plan {which!r}; its cases: " + ", ".join(by_name))
    if len(set(only)) != len(only):
        raise ValueError(f"--case names a case twice: {', '.join(only)}")
    return [by_name[n] for n in only]


def build(which: str = "all", archive: Path | None = None, jobs: int = 2, max_runs: int | None = None,
          rerun_stale: bool = False, timeout_s: float | None = None, progress: bool = True,
          log=sys.stderr, retry_failed: bool = False, dask: str | None = None,
          only: tuple[str, ...] | None = None) -> dict:
    """Build (or resume) the set ``which``: run every planned (case, seed) that the archive lacks (or holds
    stale, with ``rerun_stale``; or as a reproducible failure, with ``retry_failed``), at most ``max_runs`` of
    them, ``jobs`` runs at a time (a run on 2 MPI ranks counts twice), or each as a task on the
    dask.distributed scheduler at address ``dask`` (its workers decide how many run at once; each run is
    archived here, on the client, as it finishes); the summary is rewritten after every finished run.
    ``only``: run just these cases of the plan (``pick_cases``; pour by pour, each pour's in this order)."""
    archive = Path(archive or ARCHIVE_DIR)
    cases = plan(which)
    summarised = cases if which == "tiny" else summary_cases()     # the summary always covers the whole plan
    cases = pick_cases(cases, only, which)
    todo, stale = [], []
    for case, seed in plan_runs(cases):
        st, rec = archived_state(run_dir(archive, case, seed), case, seed)
        if st == "missing" or (st == "stale" and rerun_stale) or (st == "failed" and retry_failed):
            todo.append((case, seed))
        elif st == "stale":
            stale.append((case, seed))
        elif st == "failed":
            print(f"dem-reference: {case.name} seed {seed} FAILED before with today's decks ("
                  f"{rec['error']}); not rerun "
                  f"(--retry-failed reruns it)", file=log)
    for case, seed in stale:
        print(f"dem-reference: {case.name} seed {seed} is STALE (decks or runner changed); kept, not rerun "
              f"(--rerun-stale reruns it)", file=log)
    if max_runs is not None:
        todo = todo[:max_runs]
    print(f"dem-reference: {len(todo)} run(s) to do, archive {archive}", file=log, flush=True)
    work = BUILD / "dem-reference-work"
    work.mkdir(parents=True, exist_ok=True)
    done, errors = 0, []
    t0 = time.monotonic()

    def finished(case, seed, record_of):
        """One run came back: its record (record_of() archives it, or raises its LiggghtsError)."""
        nonlocal done
        try:
            rec = record_of()
            done += 1
            f = rec["facts"]
            print(f"dem-reference: done {case.name} seed {seed} in {rec['provenance']['wall_s']:.0f} s "
                  f"({done}/{len(todo)}, {time.monotonic() - t0:.0f} s so far): "
                  + ", ".join(f"{k} {v:.3g}" for k, v in f.items()
                              if isinstance(v, float) and math.isfinite(v) and k in FACT_KEYS[:6]),
                  file=log, flush=True)
        except LiggghtsError as exc:
            errors.append(f"{case.name} seed {seed}: {exc}")
            print(f"dem-reference: FAILED {case.name} seed {seed}: {exc}", file=log, flush=True)
        write_summary(archive, summarised)

    if dask is not None:
        _build_dask(todo, archive, dask, timeout_s, progress, finished)
    else:
        _build_local(todo, archive, work, jobs, timeout_s, progress, finished)
    summary = write_summary(archive, summarised)
    summary["errors"] = errors
    return summary


def _build_local(todo: list, archive: Path, work: Path, jobs: int, timeout_s, progress: bool, finished):
    """Every (case, seed) of todo in this process's threads, ``jobs`` at a time (a run on 2 MPI ranks counts
    twice), each archived as it finishes.  A SIGINT, SIGTERM or SIGHUP (in the main thread) stops the running
    runs' LIGGGHTS children (studies.stopping), removes their work folders and raises lifecycle.Interrupted;
    the runs archived before it stand, the stopped ones leave nothing in the archive.  The runs run in a
    folder of this campaign's own under ``work`` (lifecycle.make_temp_dir), removed at the end unless a failed
    run kept its folder there."""
    main_thread = threading.current_thread() is threading.main_thread()
    previous = install_signal_handlers() if main_thread else {}
    running = {}
    # this campaign's own folder: two campaigns in one checkout never share a run's folder; a finished run
    # removes its own, a failed one keeps it (its log) and so the campaign's
    work = make_temp_dir(work, "campaign")
    try:
        with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
            queue = list(todo)
            busy = 0
            try:
                while queue or running:
                    while queue and (busy == 0 or busy + queue[0][0].ranks <= jobs):
                        case, seed = queue.pop(0)
                        fut = pool.submit(build_one, case, seed, archive, work, timeout_s, progress)
                        running[fut] = (case, seed)
                        busy += case.ranks
                    done_now, _ = wait(list(running), return_when=FIRST_COMPLETED)
                    for fut in done_now:
                        case, seed = running.pop(fut)
                        busy -= case.ranks
                        finished(case, seed, fut.result)
            except Interrupted:
                with signals_blocked():
                    stop_children_until(lambda: all(f.done() for f in running))
                    for case, seed in running.values():
                        shutil.rmtree(work / f"{case.name}-{seed}", ignore_errors=True)
                raise
    finally:
        try:
            work.rmdir()                    # empty unless a failed run kept its folder
        except OSError:
            pass
        if main_thread:
            restore_signal_handlers(previous)


def _build_dask(todo: list, archive: Path, address: str, timeout_s, progress: bool, finished):
    """Every (case, seed) of todo as a task (_dask_run) on the scheduler at address; each result archived
    on this client as it comes back (archive_one)."""
    from distributed import (  # optional: only a --dask run needs a scheduler's client
        Client,
        as_completed,
    )
    with Client(address, timeout=30) as client:
        futures = {client.submit(_dask_run, case, seed, timeout_s, progress, pure=False,
                                 key=f"dem-{case.name}-{seed}-{os.getpid()}"): (case, seed) for case, seed in todo}
        try:
            for fut in as_completed(futures):
                case, seed = futures[fut]
                try:
                    result = fut.result()
                except Exception as e:           # the task itself failed on the worker (not LIGGGHTS)
                    msg = f"dask task failed: {type(e).__name__}: {e}".splitlines()[0]
                    result = {"failure": {"error_line": msg, "log_path": None, "wall_s": 0.0, "code_hash": None,
                                          "reproducible": False}}
                finished(case, seed, lambda: archive_one(result, case, seed, archive))
        except BaseException:
            client.cancel(list(futures))
            raise


def theta_histories(summary: dict, archive: Path | None = None) -> list[dict]:
    """The mean plate angle (analysis.compare.mean_theta_deg) of every archived pour of the reference cases,
    per leg against the displacement within that leg (mm): what the report's theta(x) figure plots.
    [{"name", "design", "runs": [{"seed", "legs": {"0": {"x_mm", "theta_deg"}, "1": ...}}]}]; a leg the
    run's table lacks is left out."""
    archive = Path(archive or ARCHIVE_DIR)
    planned = {c.name: c for c in plan("all")}
    out = []
    for c in (c for c in summary["cases"] if c["reference"]):
        runs = []
        for run in c["runs"]:
            df = read_archived_table(run_dir(archive, planned[c["name"]], run["seed"]))
            legs = {}
            for leg in (0, 1):
                part = df[df["leg"] == leg]
                if not part.empty:
                    legs[str(leg)] = {"x_mm": (part["displacement_mm"] - part["displacement_mm"].iloc[0]).tolist(),
                                      "theta_deg": mean_theta_deg(part).tolist()}
            runs.append({"seed": run["seed"], "legs": legs})
        out.append({"name": c["name"], "design": c["design"], "runs": runs})
    return out


def foot_views(summary: dict, archive: Path | None = None) -> list[dict]:
    """The archived top views (records.foot_views) of every run of the summary: [{"case", "seed", "study",
    "reference", "views"}], views None for a run that kept none (what the report's top views show)."""
    archive = Path(archive or ARCHIVE_DIR)
    return [{"case": c["name"], "seed": r["seed"], "study": c["study"], "reference": c["reference"],
             "views": read_views(archive / "runs" / c["name"] / str(r["seed"]))}
            for c in summary["cases"] for r in c["runs"]]
