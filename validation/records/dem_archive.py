"""The DEM archive (validation/reference-data/dem): its runs' provenance and freshness, its summary, and the
one reader of its archived runs (tables, run.json, the seeds archived per case, the digest of the files a
result was made from), which the calibration, its check, the cost study and the reports all use.
"""
from __future__ import annotations

import gzip
import hashlib
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd

from rft_model import dem_fit
from rft_model.dem_law import CalibrationMissing
from rft_model.dem_law import load_calibration as _load_calibration_file
from rft_model.prediction import calibration_status as _calibration_status
from rft_model.references import published
from validation.analysis.dem_facts import (
    FACT_KEYS,
    _stats,
    cost_study,
    experiment_comparison,
    gap_study,
    grain_study,
    run_facts,
)
from validation.analysis.dem_studies import closed_angle_causes, domain_study, fold_study, sensitivity_study
from validation.analysis.joint_change import joint_change
from validation.records.dem_tables import readme_tables
from validation.paths import (
    CALIBRATION_FILE,
    DECK_DIR,
    DEM_ARCHIVE,
    DEM_ARCHIVE_RUNS,
    REPO,
)
from validation.records.atomic import json_safe, write_json
from validation.records.provenance import FOLD_DECK, ZONE_DECK, files_digest, provenance, recipe_digest
from validation.records.rekey import matches
from validation.spec.dem import TABLE_COLUMNS
from validation.spec.plans import Case, summary_cases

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
    the ranks, the hinge coupling and the table's units; a closed fold's and a graded bed's own deck and values
    only where they are used (an open-slot run on an ungraded bed hashes as it did before they existed)."""
    bed = case.bed_for(seed)
    extra = {}
    if case.scene.fold != "open-slot":
        extra["fold"] = [case.scene.fold, repr(case.scene.fold_clearance_m),
                         files_digest([Path(root) / FOLD_DECK], Path(root))]
    if bed.graded:
        extra["zone"] = {**{k: repr(v) for k, v in bed.zone_deck_vars().items()},
                         "deck": files_digest([Path(root) / ZONE_DECK], Path(root))}
    blob = json.dumps({"code": recipe_digest(run_recipe(case), root),
                       "bed": {k: repr(v) for k, v in bed.deck_vars().items()},
                       "foot": {k: repr(v) for k, v in case.scene.deck_vars(bed, 0.0).items()},
                       "foot_top_depth_m": repr(case.scene.foot_top_depth_m), "ranks": case.ranks,
                       "table": repr(sorted(TABLE_COLUMNS.items())),
                       **({"hinge": [case.scene.hinge, case.scene.steps_per_call]} if case.scene.hinge != "deck"
                          else {}), **extra}, sort_keys=True)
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
    """One archived run's table (the columns of validation.run.liggghts.TABLE_COLUMNS)."""
    with gzip.open(Path(folder) / "table.csv.gz", "rt") as f:
        return pd.read_csv(f)


# --- the archived runs as the fits read them ------------------------------------------------------------
RUN_FILES = ("run.json", "table.csv.gz")


def archived_seeds(runs: Path, case: str) -> list[int]:
    """The seeds of ``case`` with a finished run (run.json and its table) under the archive's runs/ folder."""
    folder = Path(runs) / case
    if not folder.is_dir():
        return []
    return sorted(int(p.name) for p in folder.iterdir()
                  if p.name.isdigit() and all((p / name).exists() for name in RUN_FILES))


def seeds_by_case(runs: Path, cases) -> dict[str, list[int]]:
    """{case: its archived seeds} of the given cases."""
    return {c: archived_seeds(runs, c) for c in cases}


def read_run(folder: Path) -> dict:
    """One archived run as arrays: its scene, and per row the displacement s_m, the position x_m, the mean
    plate angle theta_rad, the x-force force_N and the leg (SI: m, rad, N)."""
    meta = json.loads((Path(folder) / "run.json").read_text())
    df = read_archived_table(folder)
    col = {h: df[h].to_numpy(dtype=float) for h in df.columns}
    return {"scene": meta["case_spec"]["scene"], "s_m": col["displacement_mm"] * 1e-3, "x_m": col["x_mm"] * 1e-3,
            "theta_rad": np.radians(0.5 * (col["theta_left_deg"] + col["theta_right_deg"])),
            "force_N": col["force_x_total_N"], "leg": col["leg"].astype(int)}


def read_runs(runs: Path, cases_seeds: dict) -> dict[str, dict[int, dict]]:
    """{case: {seed: read_run}} of the given {case: [seed, ...]}."""
    return {c: {s: read_run(Path(runs) / c / str(s)) for s in seeds} for c, seeds in cases_seeds.items()}


def inputs_digest(runs: Path, cases_seeds: dict) -> tuple[str, list[dict]]:
    """(digest, listing) of the files of the given runs: the sha256 over each file's path (relative to the
    archive, runs/<case>/<seed>/<file>) and bytes, and per file its path and sha256, as a result made from
    them records."""
    h, listing = hashlib.sha256(), []
    for case in sorted(cases_seeds):
        for seed in sorted(cases_seeds[case]):
            for name in RUN_FILES:
                data = (Path(runs) / case / str(seed) / name).read_bytes()
                rel = f"runs/{case}/{seed}/{name}"
                h.update(rel.encode())
                h.update(data)
                listing.append({"path": rel, "sha256": hashlib.sha256(data).hexdigest()[:16]})
    return h.hexdigest()[:16], listing


def calibration_fit(runs: Path = DEM_ARCHIVE_RUNS, provisional: bool = False) -> dict:
    """The DEM-calibrated law fitted (rft_model.dem_fit) to the archived calibration runs; ValueError in one
    line when they do not suffice."""
    archived = seeds_by_case(runs, dem_fit.CALIBRATION_CASES + dem_fit.EXTRA_REVERSAL_CASES)
    used = dem_fit.select_seeds(archived, provisional)
    digest, listing = inputs_digest(runs, used)
    return dem_fit.calibrate(read_runs(runs, used), digest, listing, provisional=provisional)


def partial_reversal_fit(runs: Path = DEM_ARCHIVE_RUNS, case: str = dem_fit.EXTRA_REVERSAL_CASES[0]) -> dict:
    """rft_model.dem_fit.partial_reversal_fit of the archived runs of ``case``."""
    return dem_fit.partial_reversal_fit(read_runs(runs, {case: archived_seeds(runs, case)})[case], case)


def load_calibration(path: Path = CALIBRATION_FILE, runs: Path = DEM_ARCHIVE_RUNS) -> dict:
    """The generated calibration file; CalibrationMissing naming what the archive lacks when it is absent."""
    if Path(path).exists():
        return _load_calibration_file(path)
    missing = dem_fit.missing_cases(seeds_by_case(runs, dem_fit.CALIBRATION_CASES))
    if missing:
        raise CalibrationMissing(
            "the DEM calibration runs are not archived yet: missing "
            + ", ".join(f"{c} ({n} of {need} seeds)" for c, n, need in missing)
            + "; build them with `make dem-reference`, then fit with `make dem-calibration`")
    raise CalibrationMissing(f"the DEM calibration runs are archived but not fitted: {Path(path).name} is absent; "
                             "write it with `make dem-calibration`")


def calibration_status(path: Path = CALIBRATION_FILE, runs: Path = DEM_ARCHIVE_RUNS) -> tuple[dict | None, str]:
    """rft_model.prediction.calibration_status with the number of seeds the archive holds for every
    calibration case."""
    n = len(dem_fit.complete_seeds(seeds_by_case(runs, dem_fit.CALIBRATION_CASES)))
    return _calibration_status(path, archived_seeds=n)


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
           "provenance": provenance(run_code_hash=code_hash or run_code_hash(case, seed), deck_hash=deck_hash(),
                                    seed=seed, ranks=case.ranks, wall_s=wall_s, cpu_s=cpu_s),
           "case_spec": case.as_dict()}
    write_json(dest / FAILED_FILE, rec)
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


def bed_extent(case: Case) -> dict:
    """The bed's extent (the domain study's settings): the box's length and width, and the floor under the
    foot's bottom edge as the plan estimates it (BedSpec.estimated_depth_m, to 0.1 mm: the settled depth of a
    run is its own)."""
    return {"box_x_mm": case.bed.box_x_m * 1e3, "box_y_mm": case.bed.box_y_m * 1e3,
            "floor_estimate_mm": round((case.bed.estimated_depth_m() - case.scene.foot_top_depth_m
                                        - case.scene.foot.h_m) * 1e3, 1)}


def summarise(archive: Path, cases: list[Case] | None = None, root: Path = REPO) -> dict:
    """The contract summary of the archive: per case the facts (mean, sd, se over seeds) recomputed from the
    archived tables, with each run's provenance and freshness."""
    archive = Path(archive)
    cases = cases if cases is not None else summary_cases()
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
            lost = int(df["n_spheres"].iloc[0] - df["n_spheres"].min()) if len(df) else None
            runs.append({"seed": seed, "status": status, "facts": json_safe(facts), "provenance": rec["provenance"],
                         "spheres_lost": lost})
        if not runs:
            continue
        facts = {k: _stats([r["facts"].get(k) for r in runs]) for k in FACT_KEYS
                 if any(r["facts"].get(k) is not None for r in runs)}
        walls = [r["provenance"]["wall_s"] for r in runs]
        out_cases.append({
            "name": case.name, "design": case.scene.design_name, "drag": case.scene.drive, "depth": case.depth,
            "grain_d_mm": case.bed.grain_d_m * 1e3, "gap_mm": case.scene.gap * 1e3,
            "gap_to_grain": case.scene.gap / case.bed.grain_d_m, "study": case.study,
            "fold": case.scene.fold, "d_min_mm": case.bed.d_min_m * 1e3,
            "hinge_damping_Nms": case.scene.hinge_damping_Nms, "omega_cap_rad_s": case.scene.omega_cap_rad_s,
            "friction_foot": case.bed.friction_foot,
            **bed_extent(case),
            "reference": case.reference, "n_seeds": len(runs), "n_seeds_planned": len(case.seeds),
            "stale_runs": sum(r["status"] == "stale" for r in runs), "note": case.note,
            "facts": facts, "wall_s": _stats(walls), "runs": runs, "ranks": case.ranks,
            "n_spheres": runs[0]["provenance"]["n_spheres"], "n_active": runs[0]["provenance"]["n_active"],
        })
    summary = {"schema_version": SCHEMA_VERSION, "deck_hash": deck_hash(),
               "analysis_hash": analysis_hash(), "cases": out_cases, "failed_runs": failed}
    summary["gap_study"] = gap_study(summary)
    summary["fold_study"] = fold_study(summary)
    summary["sensitivity_study"] = sensitivity_study(summary)
    summary["domain_study"] = domain_study(summary)
    summary["joint_change"] = joint_change(summary, [
        {"name": c.name, "design": c.scene.design_name, "fold": c.scene.fold, "seeds": list(c.seeds),
         "legs": len(c.scene.legs), "reference": c.reference} for c in cases if c.study == "reference"])
    band = published("theta_min_FJ_deg")
    summary["closed_angle_causes"] = {"band_lo_deg": band.value - band.tolerance,
                                      "rows": closed_angle_causes(summary, band.value - band.tolerance)}
    summary["grain_study"] = grain_study(summary)
    summary["experiment_comparison"] = experiment_comparison(summary)     # reads the grain study's GCI
    summary["cost_study"] = cost_study(summary)
    return json_safe(summary)


def write_summary(archive: Path, cases: list[Case] | None = None) -> dict:
    summary = summarise(archive, cases)
    write_json(Path(archive) / "summary.json", summary)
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


def readme_text(archive: Path = ARCHIVE_DIR) -> str:
    """README.md's generated block (validation.records.dem_tables) of the archive's committed summary.json."""
    return readme_tables(json.loads((Path(archive) / "summary.json").read_text()))
