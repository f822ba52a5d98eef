"""Every path the harness reads or writes: the only place one is set.  Nothing here is computed from
user input; a user's folder (``--out``, ``--history``) is checked where it is used (records.output).

The same tree is a checkout or an installed package (``pip install .``: the data ships beside the packages,
in the checkout's layout, so every path below and every provenance hash is the same).  Build products and
caches go to the checkout's build/ folder, or, installed, to $BURROWER_BUILD or the user's cache folder."""
from __future__ import annotations

import os
from pathlib import Path

#: The checkout (or the installed tree) holding validation/, rft_model/, fmu/, liggghts_inputs/.
REPO = Path(__file__).resolve().parents[1]
#: A checkout has its pyproject.toml; an installed tree (site-packages) has none.
INSTALLED = not (REPO / "pyproject.toml").is_file()
_USER_CACHE = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "burrower-validation"
BUILD = (Path(os.environ["BURROWER_BUILD"]).resolve() if os.environ.get("BURROWER_BUILD")
         else _USER_CACHE if INSTALLED else REPO / "build")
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
#: The whole burrower in DEM (both foot pairs in one bed, validation.studies.dem_burrower)
DEM_BURROWER_ARCHIVE = REFERENCE_DATA / "dem-burrower"
#: Checkpoints of DEM runs longer than a sitting (validation.run.resumable): committed while the run is in
#: progress, one folder per run, removed once the run is archived
IN_PROGRESS = REFERENCE_DATA / "in-progress"
CALIBRATION_FILE = REPO / "rft_model" / "calibration" / "dem_calibrated.json"

# ---- build products and caches (never data: removable with make clean) ----------------------------------
FMU_DIR = BUILD / "fmu"
FMU_PATHS = {2: FMU_DIR / "OrigamiBurrower.fmu", 3: FMU_DIR / "OrigamiBurrower_fmi3.fmu"}
#: How to get the FMUs where FMU_DIR says (an installed tree has their sources, not the build's inputs).
FMU_HINT = ("build them in a checkout with `make fmu` and set BURROWER_BUILD to its build/ folder" if INSTALLED
            else "run `make fmu`")
DEM_CACHE = BUILD / "dem-cache"
DEM_RUN_CACHE = DEM_CACHE / "runs"
#: Results that depend only on their inputs, computed once per state of those inputs and of their code
#: (validation.records.cache): a cache, safe to delete.
RESULT_CACHE = BUILD / "result-cache"
HISTORY_DB = BUILD / "history.sqlite"
