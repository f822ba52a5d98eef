"""TODO docstring."""
from __future__ import annotations

import gzip
import hashlib
import json
import os
import platform
import time
from pathlib import Path

import pandas as pd

from validation.analysis.dem_facts import (
    FACT_KEYS,
    _stats,
    cost_study,
    experiment_comparison,
    gap_study,
    grain_study,
    run_facts,
)
from validation.paths import DECK_DIR, DEM_ARCHIVE, REPO
from validation.records.atomic import json_safe
from validation.records.provenance import files_digest, recipe_digest
from validation.records.rekey import matches
from validation.spec.dem import TABLE_COLUMNS
from validation.spec.plans import Case, plan

ARCHIVE_DIR = DEM_ARCHIVE


SCHEMA_VERSION = 1


#: What shapes a run's table: the recipe "dem-run" (or "dem-run-library" when the hinge law is stepped from
#: Python) of validation.records.provenance, the -var values of the bed and the foot, the ranks and the
#: table's unit conversion.  A change to any of them makes an archived run stale.
DECK_FILES = ("in.bed", "in.foot", "in.finish")


def run_recipe(case: "Case") -> str:
    return "dem-run" if case.scene.hinge == "deck" else "dem-run-library"


def run_code_hash(case: "Case", seed: int, root: Path = REPO) -> str:
    """Provenance hash of one (case, seed): the files its recipe derives, every -var value of bed and foot,
    the ranks, the hinge coupling and the table's units."""
    bed = case.bed_for(seed)
    blob = json.dumps({"code": recipe_digest(run_recipe(case), root),
                       "bed": {k: repr(v) for k, v in bed.deck_vars().items()},
                       "foot": {k: repr(v) for k, v in case.scene.deck_vars(bed, 0.0).items()},
                       "foot_top_depth_m": repr(case.scene.foot_top_depth_m), "ranks": case.ranks,
                       "table": repr(sorted(TABLE_COLUMNS.items())),
                       **({"hinge": [case.scene.hinge, case.scene.steps_per_call]} if case.scene.hinge != "deck"
                          else {})}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def deck_hash() -> str:
    """The decks alone (recorded beside the run hash, for a reader who runs the decks by hand)."""
    return files_digest([DECK_DIR / f for f in DECK_FILES])


def analysis_hash() -> str:
    return recipe_digest("dem-facts")


def liggghts_version(log: Path) -> str:
    try:
        with open(log, errors="replace") as f:
            first = f.readline().strip()
    except OSError:
        return "unknown"
    return first or "unknown"


def run_dir(archive: Path, case: Case, seed: int) -> Path:
    return Path(archive) / "runs" / case.name / str(seed)


def read_archived_table(folder: Path) -> pd.DataFrame:
    with gzip.open(folder / "table.csv.gz", "rt") as f:
        return pd.read_csv(f)


FAILED_FILE = "failed.json"


def archived_failure(folder: Path, case: "Case", seed: int, root: Path = REPO) -> dict | None:
    """The archived failure of (case, seed) when it was made with today's decks and code (its provenance
    hash matches), else None: a failure recorded for other inputs says nothing about these."""
    try:
        rec = json.loads((folder / FAILED_FILE).read_text())
    except (OSError, ValueError):
        return None
    return rec if matches(f"dem/{case.name}/{seed}", rec.get("provenance", {}).get("run_code_hash"),
                          run_code_hash(case, seed, root)) else None


def record_failure(archive: Path, case: "Case", seed: int, error_line: str, wall_s: float | None,
                   cpu_s: float | None = None, code_hash: str | None = None) -> Path:
    """Archive a reproducible failure of (case, seed) as data (failed.json beside where its run would be):
    the build skips it while its provenance matches (``--retry-failed`` reruns it) and the summary lists it.
    Never over a finished run."""
    dest = run_dir(archive, case, seed)
    if (dest / "run.json").exists():
        raise ValueError(f"{dest} holds a finished run; a failure is not recorded over it")
    dest.mkdir(parents=True, exist_ok=True)
    rec = {"case": case.name, "seed": seed, "error": error_line,
           "provenance": {"run_code_hash": code_hash or run_code_hash(case, seed), "deck_hash": deck_hash(), "seed": seed,
                          "ranks": case.ranks, "wall_s": wall_s, "cpu_s": cpu_s,
                          "recorded_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
                          "host_cpus": os.cpu_count(), "machine": platform.machine()},
           "case_spec": case.as_dict()}
    tmp = dest / (FAILED_FILE + ".tmp")
    tmp.write_text(json.dumps(json_safe(rec), indent=1))
    tmp.replace(dest / FAILED_FILE)
    return dest / FAILED_FILE


def archived_state(folder: Path, case: "Case", seed: int, root: Path = REPO) -> tuple[str, dict | None]:
    """(status, record) of (case, seed), each file read and the provenance hash computed once. status is
    "missing", "fresh", "stale" (its provenance hash differs from the current decks and code) or "failed" (no
    run, but a reproducible failure archived with today's provenance); record is the run's run.json for fresh
    and stale, the failure's failed.json for failed, None for missing."""
    meta = folder / "run.json"
    if not (meta.exists() and (folder / "table.csv.gz").exists()):
        failure = archived_failure(folder, case, seed, root)
        return ("failed", failure) if failure else ("missing", None)
    try:
        rec = json.loads(meta.read_text())
        prov = rec["provenance"]
    except (OSError, ValueError, KeyError):
        return "missing", None
    fresh = matches(f"dem/{case.name}/{seed}", prov.get("run_code_hash"), run_code_hash(case, seed, root))
    return ("fresh" if fresh else "stale"), rec


def archived_status(folder: Path, case: "Case", seed: int, root: Path = REPO) -> str:
    """The status of ``archived_state``."""
    return archived_state(folder, case, seed, root)[0]


def summarise(archive: Path, cases: list[Case] | None = None, root: Path = REPO) -> dict:
    """The contract summary of the archive: per case the facts (mean, sd, se over seeds) recomputed from the
    archived tables, with each run's provenance and freshness."""
    archive = Path(archive)
    cases = cases if cases is not None else plan("all")
    out_cases, failed = [], []
    for case in cases:
        runs = []
        for seed in case.seeds:
            folder = run_dir(archive, case, seed)
            status, rec = archived_state(folder, case, seed, root)
            if status == "failed":
                failed.append({"case": case.name, "seed": seed, "error": rec["error"],
                               "wall_s": rec["provenance"].get("wall_s"), "study": case.study})
            if status in ("missing", "failed"):
                continue
            df = read_archived_table(folder)
            facts = run_facts(df, case.scene)
            facts["packing_fraction"] = rec["facts"].get("packing_fraction")
            runs.append({"seed": seed, "status": status, "facts": json_safe(facts), "provenance": rec["provenance"]})
        if not runs:
            continue
        facts = {k: _stats([r["facts"].get(k) for r in runs]) for k in FACT_KEYS
                 if any(r["facts"].get(k) is not None for r in runs)}
        walls = [r["provenance"]["wall_s"] for r in runs]
        out_cases.append({
            "name": case.name, "design": case.scene.design_name, "drag": case.scene.drive, "depth": case.depth,
            "grain_d_mm": case.bed.grain_d_m * 1e3, "gap_mm": case.scene.gap * 1e3,
            "gap_to_grain": case.scene.gap / case.bed.grain_d_m, "study": case.study,
            "reference": case.reference, "n_seeds": len(runs), "n_seeds_planned": len(case.seeds),
            "stale_runs": sum(r["status"] == "stale" for r in runs), "note": case.note,
            "facts": facts, "wall_s": _stats(walls), "runs": runs, "ranks": case.ranks,
            "n_spheres": runs[0]["provenance"]["n_spheres"], "n_active": runs[0]["provenance"]["n_active"],
        })
    summary = {"schema_version": SCHEMA_VERSION, "deck_hash": deck_hash(),
               "analysis_hash": analysis_hash(), "cases": out_cases, "failed_runs": failed}
    summary["gap_study"] = gap_study(summary)
    summary["grain_study"] = grain_study(summary)
    summary["experiment_comparison"] = experiment_comparison(summary)     # reads the grain study's GCI
    summary["cost_study"] = cost_study(summary)
    return json_safe(summary)


def write_summary(archive: Path, cases: list[Case] | None = None) -> dict:
    summary = summarise(archive, cases)
    path = Path(archive) / "summary.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(summary, indent=1))
    tmp.replace(path)
    return summary


def archive_digest(archive: Path | None = None) -> str:
    """Hash of the archived runs' records (every runs/<case>/<seed>/run.json): what the dem-reference scene's
    results depend on."""
    folder = Path(archive or ARCHIVE_DIR) / "runs"
    h = hashlib.sha256()
    for path in sorted(folder.glob("*/*/run.json")):
        h.update(str(path.relative_to(folder)).encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]
