"""Run history in SQLite: every ``make validate`` appends its key figures, so that a nightly run shows
drift against the runs before it (docs/references.md, "How the data flows").  Standard library only."""
from __future__ import annotations

import math
import sqlite3
import subprocess
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
DEFAULT_DB = REPO / "build" / "history.sqlite"

_SCHEMA = """
CREATE TABLE IF NOT EXISTS runs (id INTEGER PRIMARY KEY, started_utc TEXT NOT NULL, commit_id TEXT, wall_s REAL);
CREATE TABLE IF NOT EXISTS figures (run_id INTEGER NOT NULL REFERENCES runs(id), scene TEXT NOT NULL,
    name TEXT NOT NULL, value REAL, PRIMARY KEY (run_id, scene, name));
"""


def _commit() -> str | None:
    try:
        p = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"], capture_output=True,
                           text=True, timeout=10)
        return p.stdout.strip() or None
    except (OSError, subprocess.SubprocessError):
        return None


def key_figures(summary: dict) -> dict[tuple[str, str], float]:
    """(scene, figure) -> value: the numbers worth watching from one validate run."""
    out = {("rft", "optimal_theta_max_at_60mm_deg"): summary["work_map"]["optimal_theta_max_at_60mm_deg"]}
    for row in summary.get("translation_ratios", []):
        if row["mobilisation_mm"] == 0:
            out[("rft", f"RT_{row['design']}_{row['stroke_mm']:.0f}mm")] = row["translation_ratio"]
    for s in summary.get("scenes", []):
        name, c = s["scene"], s.get("comparison", {})
        for fid, attrs in s["fidelities"].items():
            if "wall_s" in attrs:
                out[(name, f"wall_s_{fid}")] = attrs["wall_s"]
        if "worst" in c:
            out[(name, "fmu_vs_rft_max_rel_error")] = c["worst"]
        rev = c.get("reversal")
        if rev:
            out[(name, "E_at_reversal_N")] = rev["E_at_reversal"]
            out[(name, "mobilisation_length_dem_95pct_mm")] = rev["mobilisation_length_mm"]["dem"].get("95pct")
            out[(name, "mobilisation_fit_dem_d_m_mm")] = rev["dem_mobilisation_fit"].get("d_m_mm")
    return {k: float(v) for k, v in out.items() if isinstance(v, (int, float)) and math.isfinite(v)}


def record(summary: dict, db: Path = DEFAULT_DB) -> int:
    """Append one run; returns its id."""
    db.parent.mkdir(parents=True, exist_ok=True)
    with sqlite3.connect(db) as con:
        con.executescript(_SCHEMA)
        cur = con.execute("INSERT INTO runs (started_utc, commit_id, wall_s) VALUES (?, ?, ?)",
                          (time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), _commit(), summary.get("wall_s")))
        run_id = cur.lastrowid
        con.executemany("INSERT INTO figures VALUES (?, ?, ?, ?)",
                        [(run_id, s, n, v) for (s, n), v in key_figures(summary).items()])
    return run_id


def drift(db: Path = DEFAULT_DB, last: int = 2) -> list[dict]:
    """Each figure of the newest run beside the run before it."""
    if not db.exists():
        return []
    with sqlite3.connect(db) as con:
        ids = [r[0] for r in con.execute("SELECT id FROM runs ORDER BY id DESC LIMIT ?", (last,))]
        if len(ids) < 2:
            return []
        rows = con.execute("""SELECT a.scene, a.name, a.value, b.value FROM figures a JOIN figures b
                              ON a.scene = b.scene AND a.name = b.name WHERE a.run_id = ? AND b.run_id = ?
                              ORDER BY a.scene, a.name""", (ids[0], ids[1])).fetchall()
    return [{"scene": s, "figure": n, "now": v, "before": w, "change": v - w} for s, n, v, w in rows]
