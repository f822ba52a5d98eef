"""The DEM burrower's archive (validation/reference-data/dem-burrower): each finished (case, seed) run as
runs/<case>/<seed>/{run.json, table.csv.gz}, its provenance hash from the recipe "dem-burrower-run"
(records.provenance: in.burrower, in.bed, in.zone, the master and its child, and what they import) and the
run's scene and bed; its freshness; and summary.json in this contract:

    {"schema_version": 1, "cases": [{"name", "design", "stroke_mm", "foot", "n_seeds", "seeds", "cycles",
      "backslip_mm": {"mean", "sd", "per_seed"}, "translation_ratio": {"mean", "sd", "per_seed", "paper_window"},
      "wall_s", "cpu_s", "fresh", "per_cycle": [...], ...}]}

backslip_mm per seed: the mean over the run's half-strokes of the anchoring pair's travel; translation_ratio
per seed: R_T over the cycles run from rest (Eq. 1; the paper's window of PAPER_WINDOW_CYCLES cycles from
rest, truncated to the cycles run, which "paper_window" says); per_cycle: each seed's R_T and both
half-strokes' backslip in every cycle.  Checkpoints of runs in progress are under reference-data/in-progress
(validation.run.resumable.checkpoint_dir), removed once a run is archived.
"""
from __future__ import annotations

import hashlib
import json
import math
import statistics
from pathlib import Path

from rft_model.locomotion import PAPER_WINDOW_CYCLES
from validation.paths import DEM_BURROWER_ARCHIVE, REPO
from validation.records.atomic import write_json
from validation.records.provenance import recipe_digest
from validation.spec.burrower_plans import BurrowerCase

SCHEMA_VERSION = 1
RECIPE = "dem-burrower-run"


def run_dir(archive: Path, case: BurrowerCase, seed: int) -> Path:
    return Path(archive) / "runs" / case.name / str(seed)


def run_code_hash(case: BurrowerCase, seed: int, root: Path = REPO) -> str:
    """The provenance hash of one (case, seed): the recipe's files, the scene and the bed with its seed."""
    blob = json.dumps({"code": recipe_digest(RECIPE, Path(root)), "scene": case.scene.as_dict(),
                       "bed": case.bed_for(seed).as_dict()}, sort_keys=True, default=repr)
    return hashlib.sha256(blob.encode()).hexdigest()[:20]


def run_key(case: BurrowerCase, seed: int) -> str:
    """The in-progress checkpoint's folder name of (case, seed)."""
    return f"dem-burrower-{case.name}-{seed}"


def status(archive: Path, case: BurrowerCase, seed: int, root: Path = REPO) -> tuple[str, dict | None]:
    """("missing" | "fresh" | "stale", run.json) of (case, seed)."""
    folder = run_dir(archive, case, seed)
    try:
        rec = json.loads((folder / "run.json").read_text())
    except (OSError, ValueError):
        return "missing", None
    if not (folder / "table.csv.gz").exists():
        return "missing", None
    fresh = rec.get("provenance", {}).get("run_code_hash") == run_code_hash(case, seed, root)
    return ("fresh" if fresh else "stale"), rec


def _stats(values: list) -> dict:
    vals = [v for v in values if v is not None and math.isfinite(v)]
    return {"mean": statistics.fmean(vals) if vals else None,
            "sd": statistics.stdev(vals) if len(vals) > 1 else None, "per_seed": values}


def case_summary(archive: Path, case: BurrowerCase, root: Path = REPO) -> dict:
    """One case of summary.json from its archived runs (fresh and stale; "fresh" says whether all are)."""
    seeds, backslip, rt, per_cycle, walls, cpus, states = [], [], [], [], [], [], []
    for seed in case.seeds:
        st, rec = status(archive, case, seed, root)
        if rec is None:
            continue
        res = rec["result"]
        halves = res["half_strokes"]
        seeds.append(seed)
        states.append(st)
        backslip.append(statistics.fmean(h["backslip_m"] * 1e3 for h in halves) if halves else None)
        rt.append(res["translation_ratio_window"])
        per_cycle.append({"seed": seed, "translation_ratio": [c["translation_ratio"] for c in res["cycles"]],
                          "backslip_extension_mm": [c["backslip_extension_mm"] for c in res["cycles"]],
                          "backslip_contraction_mm": [c["backslip_contraction_mm"] for c in res["cycles"]],
                          "rear_in_front_track": res.get("rear_in_front_track")})
        walls.append(res["wall_s"])
        cpus.append(res["cpu_s"])
    s = case.scene
    rt_stats = _stats(rt)
    rt_stats["paper_window"] = {"cycles": min(s.n_cycles, PAPER_WINDOW_CYCLES),
                                "what": f"R_T over cycles 1..{min(s.n_cycles, PAPER_WINDOW_CYCLES)} from rest (the "
                                        f"paper's {PAPER_WINDOW_CYCLES}-cycle window, Sec. 4.3, truncated to the "
                                        "cycles run)", "mean": rt_stats["mean"]}
    return {"name": case.name, "design": s.design_name, "stroke_mm": s.stroke_m * 1e3, "foot": s.foot,
            "n_seeds": len(seeds), "n_seeds_planned": len(case.seeds), "seeds": seeds, "cycles": s.n_cycles,
            "backslip_mm": _stats(backslip), "translation_ratio": rt_stats, "per_cycle": per_cycle,
            "wall_s": walls, "cpu_s": cpus, "fresh": bool(states) and all(x == "fresh" for x in states),
            "body_length_mm": s.body_length * 1e3, "n_spheres": case.bed.n_spheres,
            "grain_d_mm": case.bed.grain_d_m * 1e3, "note": case.note}


def write_summary(archive: Path, description: str, cases: list, root: Path = REPO) -> dict:
    summary = {"schema_version": SCHEMA_VERSION, "description": description,
               "cases": [case_summary(archive, c, root) for c in cases]}
    write_json(Path(archive) / "summary.json", summary)
    return summary


ARCHIVE_DIR = DEM_BURROWER_ARCHIVE
