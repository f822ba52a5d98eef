"""A scene's wall time on one core, for ``list`` and the progress line's time left: the median of its last
fresh runs of the same scene hash in history (validation.records.history), else a measured default."""
from __future__ import annotations

from pathlib import Path

from validation.records import history
from validation.spec.scenes import Scene

#: Wall times measured, s, on one core of a 2-core machine shared with other DEM jobs: the quick suite's scenes
#: from ``run quick --jobs 1`` on 2026-12-19 from a fresh checkout with an empty DEM cache (each scene's own
#: wall time); the paper-scale DEM scenes from the README's table (make dem-paper); the coupled heavy runs from
#: their archived records (validation/reference-data/hybrid/runs, provenance.wall_s).
MEASURED_S = {"rft_predictions": 61.2, "45FJ_burrow_100mm": 0.4, "45FJ_burrow_30mm": 0.2,
              "45FJ_burrow_100mm_mobilised": 0.5, "45FJ_reversal_tiny": 121.1, "45FJ_lab_synthetic": 0.1,
              "dem_reference": 2.5,
              "45FJ_opening_paper": 909.0, "45FJ_closing_paper": 917.0, "45noFJ_opening_paper": 589.0,
              "45noFJ_closing_paper": 606.0, "45FJ_reversal_paper": 1098.0,
              "hybrid-45fj-100mm": 1382.7, "hybrid-45fj-30mm": 1604.4, "hybrid-45fj-30mm-step12": 1573.5}
#: A scene never measured takes the largest measured figure of its kind (a cost ladder or the coupled test
#: scene: the kind's nearest measured scene; their own first run puts their figure in history).
MEASURED_KIND_S = {"rft-predictions": 61.2, "burrow": 0.5, "foot-drag": 1098.0, "dem-reference": 2.5,
                   "cost": 61.2, "hybrid-burrow": 1604.4}
#: The coupled scene in the tiny bed (hybrid-test): the README's "under a minute", its make target's stated figure,
#: until its first run is in history.
HYBRID_TINY_S = 60.0
#: The start of a scene's worker process (Python and its imports), measured as the 3 s between the ends of the
#: quick suite's sub-second scenes on one core: added to every figure above and from history.
WORKER_START_S = 2.5


def measured_default_s(sc: Scene) -> float:
    if sc.name in MEASURED_S:
        return MEASURED_S[sc.name]
    if sc.kind == "foot-drag" and "dem" not in sc.fidelities:
        return MEASURED_S["45FJ_lab_synthetic"]
    if sc.kind == "foot-drag" and not sc.heavy:
        return MEASURED_S["45FJ_reversal_tiny"]
    if sc.kind == "hybrid-burrow" and not sc.heavy:
        return HYBRID_TINY_S
    return MEASURED_KIND_S[sc.kind]


def estimate(sc: Scene, db: Path | None = None) -> tuple[float, str]:
    """(seconds, where the figure comes from: "history" or "measured default")."""
    past = history.median_wall_s(history.DEFAULT_DB if db is None else Path(db), sc.content_hash)
    if past is not None:
        return WORKER_START_S + past, "history"
    return WORKER_START_S + measured_default_s(sc), "measured default"


def rough_cost_s(sc: Scene, db: Path | None = None) -> float:
    """The scene's wall time on one core: its history's median, else the measured default."""
    return estimate(sc, db)[0]
