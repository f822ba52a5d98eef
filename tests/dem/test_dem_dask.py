"""A DEM campaign on a dask.distributed scheduler: studies.dem_reference.build with
dask=ADDRESS runs its (case, seed) runs as tasks and archives each on the client as it finishes.  Tested with
a LocalCluster (one worker: one LIGGGHTS at a time) on the tiny plan, against the same run built locally (the
session's tiny build, tests/conftest.py tiny_archive: its first run, --jobs 1): the same facts and the same
table, byte for byte (real LIGGGHTS)."""
from __future__ import annotations

import io
import json
import shutil

import pytest

from validation.records.dem_archive import archived_state, run_dir
from validation.spec.plans import plan, plan_runs
from validation.studies.dem_reference import build

pytestmark = pytest.mark.skipif(shutil.which("liggghts") is None, reason="LIGGGHTS is not installed")


def test_dask_campaign_archives_on_the_client(tmp_path, tiny_archive):
    from distributed import LocalCluster
    case, seed = next(iter(plan_runs(plan("tiny"))))
    log = io.StringIO()
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        s = build("tiny", tmp_path / "dask", max_runs=1, dask=cluster.scheduler_address, progress=False, log=log)
    assert s["errors"] == [], log.getvalue()
    assert "done tiny-45-FJ-reversal" in log.getvalue()
    local = tiny_archive[0]                  # the same plan built locally, this run first (--max-runs 1)
    a, b = run_dir(tmp_path / "dask", case, seed), run_dir(local, case, seed)
    assert archived_state(a, case, seed)[0] == "fresh" and archived_state(b, case, seed)[0] == "fresh"
    assert (a / "table.csv.gz").read_bytes() == (b / "table.csv.gz").read_bytes()
    ra, rb = json.loads((a / "run.json").read_text()), json.loads((b / "run.json").read_text())
    assert ra["facts"] == rb["facts"] and ra["provenance"]["run_code_hash"] == rb["provenance"]["run_code_hash"]
    assert (tmp_path / "dask" / "summary.json").exists()
