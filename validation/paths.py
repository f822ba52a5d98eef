"""Every path the harness reads or writes: the only place one is set.  Nothing here is computed from
user input; a user's folder (``--out``, ``--history``) is checked where it is used (records.output)."""
from __future__ import annotations

from pathlib import Path

#: The checkout (or the installed tree) holding validation/, rft_model/, fmu/, liggghts_inputs/.
REPO = Path(__file__).resolve().parents[1]
BUILD = REPO / "build"
README = REPO / "README.md"

# ---- inputs shipped with the project (data) -----------------------------------------------------------
VALIDATION = REPO / "validation"
SCENE_DIR = VALIDATION / "scenes"
SUITES_FILE = VALIDATION / "suites.json"
PLAN_DIR = VALIDATION / "plans"
METRIC_SCHEMA_FILE = VALIDATION / "spec" / "metric_schema.json"
DECK_DIR = REPO / "liggghts_inputs"

# ---- archives: expensive results kept in the repository with their provenance ----------------------------
REFERENCE_DATA = VALIDATION / "reference-data"
DEM_ARCHIVE = REFERENCE_DATA / "dem"
DEM_ARCHIVE_RUNS = DEM_ARCHIVE / "runs"
HYBRID_ARCHIVE = REFERENCE_DATA / "hybrid" / "runs"
HYBRID_STUDY = REFERENCE_DATA / "hybrid" / "study.json"
MASTER_STUDY = REFERENCE_DATA / "master" / "study.json"
#: Checkpoints of DEM runs longer than a sitting (validation.run.resumable): committed while the run is in
#: progress, one folder per run, removed once the run is archived
IN_PROGRESS = REFERENCE_DATA / "in-progress"
CALIBRATION_FILE = REPO / "rft_model" / "calibration" / "dem_calibrated.json"

# ---- build products and caches (never data: removable with make clean) ----------------------------------
FMU_DIR = BUILD / "fmu"
FMU_PATHS = {2: FMU_DIR / "OrigamiBurrower.fmu", 3: FMU_DIR / "OrigamiBurrower_fmi3.fmu"}
DEM_CACHE = BUILD / "dem-cache"
DEM_RUN_CACHE = DEM_CACHE / "runs"
#: Results that depend only on their inputs, computed once per state of those inputs and of their code
#: (validation.records.cache): a cache, safe to delete.
RESULT_CACHE = BUILD / "result-cache"
HISTORY_DB = BUILD / "history.sqlite"
