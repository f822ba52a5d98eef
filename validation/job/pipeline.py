"""The job: scenes and suites by name, run (locally or on dask), gated, recorded in history and written
as DIR/summary.json with each scene's folder.  The report is rendered afterwards, from those files."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import threading
import time
from dataclasses import replace
from pathlib import Path

from rft_model.references import as_records
from validation.analysis.matrix import validation_matrix
from validation.job import execute
from validation.job.gates import exit_status
from validation.paths import DEM_CACHE, DEM_RUN_CACHE
from validation.records import history, hybrid_archive, output
from validation.records import junit as junit_xml
from validation.records.atomic import json_safe, write_json
from validation.records.dem_archive import archive_digest
from validation.records.hybrid_archive import code_hash
from validation.run import lifecycle
from validation.spec.gates import SceneError
from validation.spec.suites import select

SCHEMA_VERSION = 2


def render_report(folder: Path) -> str | None:
    """Render folder/index.html from folder/summary.json in a child process (python -m reports): the job
    never imports the report, and a failing figure leaves summary.json whole.  None, or its one error line."""
    child = lifecycle.Child([sys.executable, "-m", "reports", str(folder)], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)
    try:
        err = child.proc.stderr.read()
        rc = child.wait()
    finally:
        child.kill()
    if rc == 0:
        return None
    lines = [ln for ln in err.splitlines() if ln.strip()]
    return lines[-1] if lines else f"python -m reports ended with status {rc}"


def with_archive(scene):
    """The scene with the digest of the archive its results come from, if they come from one."""
    return replace(scene, archive_digest=archive_digest()) if scene.reads_dem_archive else scene


def validate(targets: list[str], out="build/validate", jobs: int | None = None, dask: str | None = None,
             history_db=None, compare_history: bool | None = None, progress: bool = True, fresh: bool = False,
             junit=None) -> dict:
    """Run the named scenes and suites (or scene files), hold each to its gates, record the run in history
    and write DIR/summary.json with each scene's folder (the report, DIR/index.html, is rendered from them
    afterwards: python -m reports DIR).  Returns the summary (its "exit_status": 0 every gate
    passed or is a known failure, 1 a gate failed or a figure regressed, 3 a simulation failed).

    Bad input (scenes.SceneError, output.OutputError, both ValueErrors) is raised before anything runs or
    is written.  A SIGINT, SIGTERM or SIGHUP raises lifecycle.Interrupted after every child was stopped and
    the temporary folders removed; nothing is written then.

    fresh: a DEM run the DEM run cache holds is made again (and replaces the entry).  junit: a file to write
    the run's JUnit XML to (validation.records.junit), after the output folder.
    """
    history_db = Path(history_db) if history_db is not None else history.DEFAULT_DB
    sel = select(list(targets))
    sel = replace(sel, scenes=tuple(with_archive(s) for s in sel.scenes))
    out = output.check_out(Path(out))
    history.check_db(history_db)
    if junit is not None:
        junit = junit_xml.check_target(Path(junit))
    if jobs is None:
        jobs = os.cpu_count() or 1
    if isinstance(jobs, bool) or not isinstance(jobs, int) or not 1 <= jobs <= 1024:
        raise SceneError(f"--jobs must be an integer in [1, 1024], got {jobs!r}")
    too_wide = [s.name for s in sel.scenes if s.dem_ranks > jobs]
    if too_wide and dask is None:
        raise SceneError(f"scene {too_wide[0]} runs on more MPI ranks than --jobs {jobs} allows")
    compare = sel.compare_history if compare_history is None else compare_history
    lifecycle.sweep_stale(out.parent, DEM_RUN_CACHE, DEM_CACHE)
    main_thread = threading.current_thread() is threading.main_thread()
    previous = lifecycle.install_signal_handlers() if main_thread else {}
    started = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
    # the code that computes the figures is the code at the start: a commit made while a long run goes on
    # must not be written into its record
    prov_start = history.provenance()
    hybrid_hash = None
    if any(s.kind == "hybrid-burrow" for s in sel.scenes):
        hybrid_hash = code_hash()
    t0 = time.perf_counter()
    tmp = lifecycle.make_temp_dir(out.parent, "validate")
    try:
        scenes = {s.name: s for s in sel.scenes}
        if dask:
            entries = execute.run_dask(list(sel.scenes), tmp, dask, progress=progress, fresh=fresh,
                                       history_db=history_db)
        else:
            entries = execute.run_local(list(sel.scenes), tmp, jobs, progress=progress, fresh=fresh,
                                        history_db=history_db)
        summary = {"schema_version": SCHEMA_VERSION, "exit_status": None, "suite": sel.label,
                   "started_utc": started, "compare_history": compare, "fresh": fresh, "scenes": entries,
                   "published_references": as_records()}
        if hybrid_hash is not None:
            summary["hybrid_code_hash_at_start"] = hybrid_hash
        # what the run validates, quantity by quantity and fidelity by fidelity (the report opens with it)
        summary["validation_matrix"] = validation_matrix(entries, hybrid_archive.load())
        # from here to the folder's swap, a signal waits: the run is recorded and written whole or not at all
        with lifecycle.signals_blocked(collect=True) as held:
            rec = history.record_run(history_db, sel.label, started, time.perf_counter() - t0, entries, scenes,
                                     compare, exit_status, prov_start)
            summary["exit_status"] = rec["exit_status"]
            summary["wall_s"] = time.perf_counter() - t0
            summary["history"] = {"db": str(history_db), "run_id": rec["run_id"], "drift": rec["drift"],
                                  "trend": rec["trend"], "provenance": rec["provenance"],
                                  "regressions": {n: e["regressions"] for n, e in entries.items()
                                                  if e.get("regressions")}}
            summary = json_safe(summary)
            write_json(tmp / "summary.json", summary)
            report_error = render_report(tmp)
            output.publish(tmp, out)
        summary["out"] = str(out)
        if junit is not None:
            junit_xml.write(junit, summary)
            summary["junit"] = str(junit)
        if report_error:
            summary["report_error"] = report_error
        if held.caught:            # the signal came while the finished run was being written: it stands
            summary["interrupted_after_writing"] = held.caught[0]
        return summary
    finally:
        with lifecycle.signals_blocked():
            if tmp.exists():
                shutil.rmtree(tmp, ignore_errors=True)
        if main_thread:
            lifecycle.restore_signal_handlers(previous)
