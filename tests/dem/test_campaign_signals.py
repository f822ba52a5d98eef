"""A DEM campaign stops cleanly on a signal: `dem reference` on the tiny plan, sent SIGINT (to the harness only,
as a terminal's Ctrl-C reaches it: its LIGGGHTS children run in sessions of their own) while a LIGGGHTS child
runs, exits with 130 and one line within seconds, leaves no LIGGGHTS process behind, archives nothing for the
stopped run and removes its work folder (the campaign's own, named by its pid).  Real LIGGGHTS: the tiny bed's pour or the tiny foot run, whichever is
running when the signal comes.
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from validation.run.lifecycle import _alive
from validation.studies.stopping import children

REPO = Path(__file__).resolve().parents[2]


def test_sigint_stops_the_campaigns_liggghts_and_archives_nothing(tmp_path):
    archive = tmp_path / "archive"
    proc = subprocess.Popen([sys.executable, "-m", "validation", "dem", "reference", "--plan", "tiny", "--jobs", "1",
                             "--max-runs", "1", "--archive", str(archive)], cwd=REPO, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        kids, t_end = [], time.monotonic() + 300
        while not kids and proc.poll() is None and time.monotonic() < t_end:
            kids = [k for k in children(proc.pid) if b"liggghts" in Path(f"/proc/{k}/cmdline").read_bytes()]
            time.sleep(0.2)
        assert kids, "no LIGGGHTS child started"
        time.sleep(1.0)
        t0 = time.monotonic()
        os.kill(proc.pid, signal.SIGINT)
        _out, err = proc.communicate(timeout=60)
        took = time.monotonic() - t0
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == 130, err
    last = err.strip().splitlines()[-1]
    assert last.startswith("python -m validation dem reference: interrupted by SIGINT") and "Traceback" not in err
    assert took < 30, took                          # stopped, not run to its end
    assert not any(_alive(k) for k in kids)
    runs = archive / "runs"
    assert not runs.exists() or not any(p.name == "run.json" or p.name == "failed.json" for p in runs.rglob("*"))
    work = REPO / "build" / "dem-reference-work"
    assert not any(p.name.startswith(f".tmp-{proc.pid}-") for p in (work.iterdir() if work.exists() else []))
