"""Run history in SQLite (default build/history.sqlite; ``--history`` for another file): a row per run
(commit, dirty flag, versions, suite, start and end time, exit status) and a row per key figure, keyed by
scene name and scene content hash.  Drift compares each figure with the recent runs of the same scene hash
(the median of the last DRIFT_RUNS), within the figure's tolerance (its gate's, or the default of
validation.job.gates); the trend is the last TREND_RUNS values.  Each run is one transaction (BEGIN IMMEDIATE:
two runs at once queue, and a killed run leaves nothing).  Wall times are recorded as costs, and only for
fresh runs (a cached DEM run costs nothing now); the median of a scene's last ones is its time estimate.  Standard library only.
"""
from __future__ import annotations

import json
import math
import os
import sqlite3
import statistics
import time
from pathlib import Path

from validation.analysis.metrics import lookup, tolerance
from validation.paths import HISTORY_DB
from validation.records.folders import unwritable_ancestor
from validation.records.provenance import provenance

DEFAULT_DB = HISTORY_DB
SCHEMA_VERSION = 2
DRIFT_RUNS = 5
TREND_RUNS = 20
#: The cost row of a scene's whole wall time (recorded for fresh runs only; the estimates read it).
SCENE_WALL = "wall_s.scene"

_SCHEMA = """
CREATE TABLE IF NOT EXISTS run (id INTEGER PRIMARY KEY, started_utc TEXT NOT NULL, ended_utc TEXT NOT NULL,
    commit_id TEXT, dirty INTEGER, versions TEXT, suite TEXT NOT NULL, exit_status INTEGER NOT NULL,
    wall_s REAL);
CREATE TABLE IF NOT EXISTS figure (run_id INTEGER NOT NULL REFERENCES run(id), scene TEXT NOT NULL,
    scene_hash TEXT NOT NULL, name TEXT NOT NULL, kind TEXT NOT NULL, value REAL NOT NULL,
    PRIMARY KEY (run_id, scene, name));
CREATE INDEX IF NOT EXISTS figure_by_hash ON figure (scene_hash, name, run_id);
"""

#: Key figures of each kind of scene (dotted paths into its metrics), besides its gates' metrics.
KEY_FIGURES = {
    "rft-predictions": ("work_map.optimal_theta_max_at_60mm_deg", "work_map.stroke_where_60_beats_45_mm",
                        "translation_ratio.45-FJ_100mm_dm0mm", "translation_ratio.45-FJ_30mm_dm0mm",
                        "mobilisation_mm_reproducing_published.100mm", "mobilisation_mm_reproducing_published.30mm"),
    "dem-reference": ("stale_runs", "experiment.opening_distance_45FJ.S", "experiment.closing_distance_45FJ.S",
                      "experiment.theta_min_45FJ.S", "experiment.theta_min_45noFJ.S"),
    "burrow": ("translation_ratio_rft", "comparison.translation_ratio.fmu", "comparison.worst"),
    "cost": ("n_points", "stale_points"),
    "hybrid-burrow": ("translation_ratio", "force_balance.residual_max_N", "energy.residual",
                      "lost_travel.max_fraction_of_stroke"),
    "foot-drag": ("comparison.reversal.E_at_reversal", "comparison.reversal.mean_E_in_window",
                  "comparison.reversal.mobilisation_length_mm.dem.95pct",
                  "comparison.reversal.dem_mobilisation_fit.d_m_mm", "comparison.opening_distance_mm.dem",
                  "comparison.closed_angle_deg.dem_end"),
}


def figures_of(scene_name: str, entry: dict, gates) -> list[tuple[str, str, float, object]]:
    """(name, kind, value, gate) for the key figures of one scene entry: its gates' metrics and KEY_FIGURES
    (kind "figure"), and its wall times when the run was fresh (kind "cost")."""
    if entry["status"] == "error":
        return []
    by_metric = {g.metric: g for g in gates}
    names = list(dict.fromkeys([g.metric for g in gates] + list(KEY_FIGURES.get(entry["kind"], ()))))
    out = []
    for n in names:
        v = lookup(entry["metrics"], n)
        if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v):
            out.append((n, "figure", float(v), by_metric.get(n)))
    for fid, r in entry["metrics"].get("per_fidelity", {}).items():
        if not r.get("cached") and isinstance(r.get("wall_s"), (int, float)):
            out.append((f"wall_s.{fid}", "cost", float(r["wall_s"]), None))
    if not entry.get("cached") and isinstance(entry.get("wall_s"), (int, float)):
        out.append((SCENE_WALL, "cost", float(entry["wall_s"]), None))
    return out


def median_wall_s(db: Path, scene_hash: str, runs: int = DRIFT_RUNS) -> float | None:
    """The median wall time of the scene over its last ``runs`` fresh runs of this scene hash (nothing
    reused from a cache), or None when the history holds none; the file is only read, never created."""
    db = Path(db)
    if not db.is_file():
        return None
    try:
        con = sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=5)
    except sqlite3.Error:
        return None
    try:
        past = [r[0] for r in con.execute(
            "SELECT value FROM figure WHERE scene_hash = ? AND name = ? AND kind = 'cost' ORDER BY run_id DESC "
            "LIMIT ?", (scene_hash, SCENE_WALL, runs))]
    except sqlite3.Error:                  # an older schema, or a file being written: no estimate from it
        return None
    finally:
        con.close()
    return statistics.median(past) if past else None


def check_db(db: Path) -> Path:
    """The history file if it can be used (a ValueError naming the reason otherwise); nothing is created."""
    db = Path(db)
    if db.exists():
        if not db.is_file():
            raise ValueError(f"--history {str(db)!r} is not a file")
        with open(db, "rb") as f:
            head = f.read(16)
        if head and head != b"SQLite format 3\x00":
            raise ValueError(f"--history {str(db)!r} is not an SQLite file")
        if not os.access(db, os.R_OK | os.W_OK):
            raise ValueError(f"--history {str(db)!r} is not readable and writable")
        return db
    ancestor = unwritable_ancestor(db)
    if ancestor is not None:
        raise ValueError(f"--history {str(db)!r}: cannot write in {str(ancestor)!r}")
    return db


def _connect(db: Path) -> sqlite3.Connection:
    db.parent.mkdir(parents=True, exist_ok=True)
    con = sqlite3.connect(db, timeout=120, isolation_level=None)
    con.execute("PRAGMA busy_timeout = 120000")
    return con


def _migrate(con: sqlite3.Connection):
    """Schema 1 (tables runs / figures, no scene hash) is kept aside as runs_v1 / figures_v1."""
    if con.execute("PRAGMA user_version").fetchone()[0] >= SCHEMA_VERSION:
        return
    tables = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
    if "runs" in tables:
        con.execute("ALTER TABLE runs RENAME TO runs_v1")
    if "figures" in tables:
        con.execute("ALTER TABLE figures RENAME TO figures_v1")
    for statement in _SCHEMA.split(";"):         # not executescript: it would commit the open transaction
        if statement.strip():
            con.execute(statement)
    con.execute(f"PRAGMA user_version = {SCHEMA_VERSION}")


def record_run(db: Path, suite: str, started_utc: str, wall_s: float, entries: dict, scenes: dict,
               compare: bool, exit_status_of, prov: dict | None = None) -> dict:
    """Drift, trend and the run's rows, in one transaction.  entries: scene name -> summary entry (its
    status is set to "fail" on a regression when compare); scenes: name -> Scene (for gates and hash);
    exit_status_of(entries) gives the run's exit status once regressions are known; prov: provenance() taken
    when the run started (the code that computed the figures, not the code at the end; default: now).
    Returns {"run_id", "exit_status", "drift": {scene: [...]}, "trend": {scene: {figure: [...]}}}."""
    prov = provenance() if prov is None else prov
    con = _connect(Path(db))
    try:
        con.execute("BEGIN IMMEDIATE")
        _migrate(con)
        drift, trend, rows = {}, {}, []
        for name, entry in entries.items():
            sc = scenes[name]
            figs = figures_of(name, entry, sc.gates)
            regressions = []
            for fig, kind, value, gate in figs:
                rows.append((name, sc.content_hash, fig, kind, value))
                if kind != "figure":
                    continue
                past = [r[0] for r in con.execute(
                    "SELECT value FROM figure WHERE scene_hash = ? AND name = ? AND kind = 'figure' "
                    "ORDER BY run_id DESC LIMIT ?", (sc.content_hash, fig, DRIFT_RUNS))]
                if not past:
                    continue
                base = statistics.median(past)
                tol = tolerance(gate, base)
                row = {"figure": fig, "now": value, "baseline": base, "runs": len(past), "change": value - base,
                       "tolerance": tol, "regressed": abs(value - base) > tol}
                drift.setdefault(name, []).append(row)
                if row["regressed"]:
                    regressions.append(fig)
            if regressions:
                entry["regressions"] = regressions
                if compare:
                    entry["status"] = "fail"
        status = exit_status_of(entries)
        ended = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
        cur = con.execute("INSERT INTO run (started_utc, ended_utc, commit_id, dirty, versions, suite, exit_status, "
                          "wall_s) VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
                          (started_utc, ended, prov["commit"], None if prov["dirty"] is None else int(prov["dirty"]),
                           json.dumps(prov["versions"], sort_keys=True), suite, status, wall_s))
        run_id = cur.lastrowid
        con.executemany("INSERT INTO figure (run_id, scene, scene_hash, name, kind, value) VALUES (?, ?, ?, ?, ?, ?)",
                        [(run_id, *r) for r in rows])
        for name, entry in entries.items():
            sc = scenes[name]
            for fig, kind, _value, _gate in figures_of(name, entry, sc.gates):
                if kind != "figure":
                    continue
                pts = con.execute("SELECT f.run_id, r.started_utc, f.value FROM figure f JOIN run r ON r.id = f.run_id "
                                  "WHERE f.scene_hash = ? AND f.name = ? AND f.kind = 'figure' "
                                  "ORDER BY f.run_id DESC LIMIT ?", (sc.content_hash, fig, TREND_RUNS)).fetchall()
                trend.setdefault(name, {})[fig] = [{"run": r, "started_utc": t, "value": v} for r, t, v in reversed(pts)]
        con.execute("COMMIT")
    except BaseException:
        if con.in_transaction:
            con.execute("ROLLBACK")
        raise
    finally:
        con.close()
    return {"run_id": run_id, "exit_status": status, "drift": drift, "trend": trend, "provenance": prov}


def runs(db: Path) -> list[dict]:
    """Every run row (for tests and tools)."""
    if not Path(db).exists():
        return []
    con = sqlite3.connect(db)
    try:
        con.row_factory = sqlite3.Row
        return [dict(r) for r in con.execute("SELECT * FROM run ORDER BY id")]
    except sqlite3.OperationalError:
        return []
    finally:
        con.close()
