"""The DEM reference set: its plan (cases x seeds), the archive of finished runs with their provenance, the
per-case facts with mean and spread, and staleness (Kim et al. 2023, Sec. 3.1, 3.3.2, 4.1, 4.2).

Every finished run is written whole into ``validation/reference-data/dem/runs/<case>/<seed>/`` as soon as it
completes (table, facts, provenance), so that ``make dem-reference`` resumes an interrupted build.  A run's
provenance hash covers every file that shapes its table (the decks and the DEM runner code); an archived run
whose hash no longer matches is *stale*: reported as such, reused only when asked, rerun on request.  The
facts are recomputed from the archived tables each time the summary is built, so the analysis code can
change without rerunning LIGGGHTS (the summary records its hash).

Reference configuration (choice of this project, argued in liggghts_inputs/README.md from the gap study):
  * the joints' real widths as the DEM gap: the flexible joint's g = 5 mm, the regular joint's 1 mm
    (Sec. 2.1), instead of the paper-DEM's 2 mm / 0 emulation (Sec. 3.3.2);
  * 4 mm grains (the coarse resolution this machine affords; the grain-size study shows the trend);
  * buried at the single-foot experiments' depth to the foot's vertical centre (Sec. 3.1,
    rft_model.references "single_foot_depth_mm");
  * opening then closing over the paper's 10 cm at 20 mm/s (Sec. 3.3.2), from 10 deg;
  * grains more than three diameters outside the volume the foot sweeps frozen (the active zone);
  * four or more independent pours (seeds) per case; the seed scatter is the DEM's u_num (ASME V&V 20).
"""
from __future__ import annotations

import gzip
import hashlib
import io
import json
import math
import os
import platform
import shutil
import sys
import tempfile
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pandas as pd

from rft_model.designs import DEM_BED, design
from rft_model.references import value as ref_value

from . import analysis
from .runner import DECK_DIR, REPO, LiggghtsError, ensure_bed, packing_fraction, run_scene
from ..output import json_safe
from .scene import BedSpec, FootScene

ARCHIVE_DIR = REPO / "validation" / "reference-data" / "dem"
SCHEMA_VERSION = 1
#: Primes for the pours (in.bed's insertion seed: a prime > 10000, none of the deck's own template seeds).
SEEDS = (15485863, 49979687, 67867979, 86028121, 104395301, 122949829)
#: What shapes a run's table: the decks' text, the mesh writer, the -var values of the bed and the foot, and
#: the table's unit conversion.  A change to any of them makes an archived run stale (refactoring the Python
#: around them does not).
DECK_FILES = ("in.bed", "in.foot", "in.finish")
MESH_CODE = "validation/dem/meshes.py"
HINGE_CODE = "validation/dem/hinge.py"
#: The files that turn an archived table into facts (recorded in the summary; no rerun needed when they change).
ANALYSIS_FILES = ("validation/dem/analysis.py", "validation/dem/reference.py", "validation/compare.py")

#: Foot centroid depth of the single-foot experiments (Sec. 3.1).
EXPERIMENT_CENTROID_DEPTH_M = ref_value("single_foot_depth_mm")
DEPTHS = ("surface", "buried")
#: Grains more than this many diameters outside the swept volume are frozen in the reference set.
ACTIVE_MARGIN_GRAINS = 3.0
#: Time step of the buried beds, as a fraction of the Rayleigh time: the decks' upper limit (choice of this
#: project, to keep a paper-scale buried run near a quarter of an hour on one core; the surface gap study
#: keeps the default fraction).
REFERENCE_DT_FRACTION = DEM_BED.max_time_step_fraction_of_rayleigh
#: Bed depth under a buried foot's bottom edge, in grain diameters (choice of this project).
FLOOR_CLEARANCE_GRAINS = 3.0


def _sha256_files(paths) -> str:
    h = hashlib.sha256()
    for p in paths:
        p = Path(p)
        h.update(p.name.encode())
        h.update(p.read_bytes())
    return h.hexdigest()


def run_code_hash(case: "Case", seed: int, deck_dir: Path | None = None) -> str:
    """Provenance hash of one (case, seed): decks, mesh code, every -var value of bed and foot, table units."""
    from .runner import TABLE_COLUMNS
    deck_dir = Path(deck_dir or DECK_DIR)
    bed = case.bed_for(seed)
    code = [deck_dir / f for f in DECK_FILES] + [REPO / MESH_CODE]
    if case.scene.hinge != "deck":                   # the hinge law is stepped from Python
        code.append(REPO / HINGE_CODE)
    blob = json.dumps({"decks": _sha256_files(code),
                       "bed": {k: repr(v) for k, v in bed.deck_vars().items()},
                       "foot": {k: repr(v) for k, v in case.scene.deck_vars(bed, 0.0).items()},
                       "foot_top_depth_m": repr(case.scene.foot_top_depth_m), "ranks": case.ranks,
                       "table": repr(sorted(TABLE_COLUMNS.items())),
                       **({"hinge": [case.scene.hinge, case.scene.steps_per_call]} if case.scene.hinge != "deck"
                          else {})}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def deck_hash(deck_dir: Path | None = None) -> str:
    deck_dir = Path(deck_dir or DECK_DIR)
    return _sha256_files([deck_dir / f for f in DECK_FILES])[:16]


def analysis_hash() -> str:
    return _sha256_files([REPO / f for f in ANALYSIS_FILES])[:16]


def liggghts_version(log: Path) -> str:
    try:
        with open(log, errors="replace") as f:
            first = f.readline().strip()
    except OSError:
        return "unknown"
    return first or "unknown"


# ---------------------------------------------------------------------------------------------------------
# the plan

@dataclass(frozen=True)
class Case:
    """One DEM case of the reference set or of a study: a foot scene on a bed recipe, run for several seeds.

    ``study``: "reference", "gap" (theta_min against the gap-to-grain ratio), "grain" (resolution), "cost"
    (each cost-cutting effect against the full bed), "ladder" (the cost ladder's settings), "calibration" (the reversal physics of issue 10) or
    "tiny" (the test configuration)."""

    name: str
    scene: FootScene
    bed: BedSpec
    depth: str
    study: str
    reference: bool = False
    seeds: tuple = SEEDS[:1]
    ranks: int = 1
    note: str = ""

    def bed_for(self, seed: int) -> BedSpec:
        return replace(self.bed, seed=seed)

    def as_dict(self) -> dict:
        return {"name": self.name, "design": self.scene.design_name, "drive": self.scene.drive,
                "depth": self.depth, "study": self.study, "reference": self.reference, "ranks": self.ranks,
                "grain_d_mm": self.bed.grain_d_m * 1e3, "gap_mm": self.scene.gap * 1e3,
                "gap_to_grain": self.scene.gap / self.bed.grain_d_m, "note": self.note,
                "scene": self.scene.as_dict(), "bed": {k: v for k, v in self.bed.as_dict().items() if k != "seed"}}


def buried_bed(grain_d_m: float, foot_h_m: float = 0.020, **changes) -> BedSpec:
    """The paper's DEM box (Sec. 3.3.2) filled deep enough to bury the foot at the experiments' centroid depth
    with FLOOR_CLEARANCE_GRAINS below it."""
    from .scene import PACKING_ESTIMATE
    base = BedSpec.paper_reading(grain_d_m=grain_d_m)
    depth = EXPERIMENT_CENTROID_DEPTH_M + 0.5 * foot_h_m + FLOOR_CLEARANCE_GRAINS * grain_d_m
    n = math.ceil(depth * base.box_x_m * base.box_y_m * PACKING_ESTIMATE / (math.pi / 6 * grain_d_m ** 3) / 100) * 100
    box_z = max(base.box_z_m, n * math.pi / 6 * grain_d_m ** 3 / (0.20 * base.box_x_m * base.box_y_m))  # insert/pack fails near 28 %
    changes.setdefault("dt_fraction", REFERENCE_DT_FRACTION)
    return replace(base, n_spheres=n, box_z_m=round(box_z, 3), **changes)


def _top_depth(depth: str, foot_h_m: float) -> float:
    return 0.0 if depth == "surface" else EXPERIMENT_CENTROID_DEPTH_M - 0.5 * foot_h_m


#: The reference drag's legs: opening, then closing (m).  The opening leg is half as long again as the
#: experiment's opening distance plus its band, the closing leg longer than its closing distance plus its band
#: (Sec. 4.2), so that both saturate inside their legs; the speed is the paper DEM's (Sec. 3.3.2).
REFERENCE_LEGS_M = (0.070, 0.110)


def reference_scene(name: str, grain_d_m: float, depth: str = "buried", drive: str = "reversal",
                    active: bool = True, **changes) -> FootScene:
    """The reference drag of a design: the joint's real width as the gap (Sec. 2.1), opening then closing
    over REFERENCE_LEGS_M at 20 mm/s."""
    foot = design(name)
    if drive == "reversal":
        changes.setdefault("legs_m", REFERENCE_LEGS_M)
    return FootScene(design_name=name, drive=drive, gap_m=foot.g_m, foot_top_depth_m=_top_depth(depth, foot.h_m),
                     active_margin_m=ACTIVE_MARGIN_GRAINS * grain_d_m if active else 0.0, **changes)


def plan(which: str = "all") -> list[Case]:
    """The cases of ``which`` ("reference", "studies", "calibration", "all", "tiny" or "check": issue 10's DEM
    check of the calibrated law, validation.dem.check, in none of the others), in the order they should be
    built."""
    if which == "tiny":
        from .scene import TINY_BED
        sc = FootScene(design_name="45-FJ", drive="reversal", stroke_m=0.030, speed_m_s=0.040,
                       theta_start_deg=25.0)
        return [Case("tiny-45-FJ-reversal", sc, TINY_BED, "surface", "tiny", seeds=SEEDS[:2])]
    d4 = 0.004
    ref_bed = buried_bed(d4)
    surface_bed = BedSpec.paper_reading()
    ref = [Case(f"ref-{n}-reversal-buried-d4", reference_scene(n, d4), ref_bed, "buried", "reference",
                reference=True, seeds=SEEDS[:4]) for n in ("45-FJ", "45-noFJ")]
    gap = [Case(f"gap-{g_mm:g}mm-45-closing-surface-d4",
                FootScene(design_name="45-FJ", drive="closing", stroke_m=0.080, gap_m=g_mm * 1e-3),
                surface_bed, "surface", "gap", note="gap-to-grain study: closing from 45 deg at the surface")
           for g_mm in (0.0, 1.0, 2.0, 5.0, 8.0)]
    cost_scene = reference_scene("45-FJ", d4, drive="closing", active=False, stroke_m=0.080)
    cost = [
        Case("cost-full-45-FJ-closing-buried-d4", cost_scene, ref_bed, "buried", "cost", note="full bed"),
        Case("cost-active-45-FJ-closing-buried-d4", replace(cost_scene, active_margin_m=ACTIVE_MARGIN_GRAINS * d4),
             ref_bed, "buried", "cost", note="active zone: grains 3 d outside the swept volume frozen"),
        Case("cost-cut-45-FJ-closing-buried-d4", cost_scene,
             replace(ref_bed, box_x_m=0.16, box_y_m=0.086, n_spheres=int(round(ref_bed.n_spheres * 0.16 * 0.086 / 0.02, -2))),
             "buried", "cost", note="domain cut to 16 x 8.6 cm (walls 3 d from the swept volume)"),
        Case("cost-mpi2-45-FJ-closing-buried-d4", cost_scene, ref_bed, "buried", "cost", ranks=2,
             note="full bed on 2 MPI ranks"),
    ]
    grain = [Case(f"grain-45-FJ-reversal-buried-d{d * 1e3:g}", reference_scene("45-FJ", d), buried_bed(d),
                  "buried", "grain", note="grain-size study, reference drag") for d in (0.006, 0.005)]
    ladder = ladder_cases()
    groups = {"reference": ref, "studies": gap + cost + grain + ladder, "calibration": calibration_cases(ref_bed)}
    if which == "check":
        from .check import check_cases
        return check_cases(ref_bed)
    if which == "all":
        # the gap study first (it argues the reference configuration), then the reference seeds
        return gap + ref + cost + grain + ladder + groups["calibration"]
    if which not in groups:
        raise ValueError(f"plan must be one of all, {', '.join(groups)}, tiny, check; got {which!r}")
    return groups[which]


#: Coupling intervals of the library-loop hinge on the cost ladder (LIGGGHTS steps between hinge updates); 30
#: brackets the stability limit between the stable 1 and the unstable 100 (the 10-step run stopped itself: two
#: grains pinched and thrown out of the box at the closing foot, some two thirds into the closing leg, where the
#: 2-rank run lost one: most likely a contact artefact, not the hinge).
LADDER_LIBRARY_STEPS = (1, 10, 30, 100)


def ladder_cases(grain_d_m: float = 0.006) -> list[Case]:
    """The cost ladder's DEM settings on the reference drag at the coarse grain of the grain study (issue 13):
    each beside that grain case (time step 0.2 t_R, active zone on, deck hinge, one rank): a halved time
    step, the active zone off, 2 MPI ranks, and the library-loop hinge at LADDER_LIBRARY_STEPS coupling
    intervals (its stability).  The domain cut is not on it: the reversal's 110 mm excursion needs nearly
    the whole box (it is measured on the closing drag of the cost study)."""
    tag = f"45-FJ-reversal-buried-d{grain_d_m * 1e3:g}"
    bed = buried_bed(grain_d_m)
    sc = reference_scene("45-FJ", grain_d_m)
    out = [Case(f"ladder-dt0.1-{tag}", sc, buried_bed(grain_d_m, dt_fraction=0.1), "buried", "ladder",
                note="time step 0.1 t_R (half the reference's)"),
           Case(f"ladder-full-{tag}", replace(sc, active_margin_m=0.0), bed, "buried", "ladder",
                note="active zone off: every grain integrated"),
           Case(f"ladder-mpi2-{tag}", sc, bed, "buried", "ladder", ranks=2, note="2 MPI ranks")]
    out += [Case(f"ladder-lib{k}-{tag}", replace(sc, hinge="library-overdamped", steps_per_call=k), bed, "buried",
                 "ladder", note=f"library-loop hinge, updated every {k} step(s)") for k in LADDER_LIBRARY_STEPS]
    return out


#: Angles of the locked-foot calibration runs, deg (issue: at least 10, 20, 30 and 45).
CALIBRATION_LOCKED_DEG = (10.0, 20.0, 30.0, 45.0)
#: Locked-foot legs (m): anchoring in -x over a fresh bed, then penetrating in +x back through the wake and on
#: over as much fresh bed again: a steady anchoring branch, a reversal at a fixed angle, a steady penetrating
#: branch (the paper's forces converge within about 20 mm, Sec. 4.2).
CALIBRATION_LOCKED_LEGS_M = (0.040, 0.080)
#: The reversal matrix's legs (m), for a run that starts anchoring and one that starts penetrating.  Each
#: reversal's pre-travel is the leg before it and its window the leg after it (every window at least 20 mm).
#: The legs alternate direction, so the run that starts anchoring reverses from anchoring to penetrating
#: after legs 0 and 2 and the other way after legs 1 and 3; the run that starts penetrating gives the other
#: kind after each.  Together: both kinds after each of the four pre-travels, each in the wake the foot made,
#: as a reciprocating robot's feet reverse (choice of this project, a quarter of the cost of one fresh bed
#: per reversal).
CALIBRATION_MATRIX_LEGS_M = (0.010, 0.070, 0.040, 0.020, 0.040)


#: The calibration runs integrate every grain: in the cost study (summary.json, "cost_study") the active
#: zone's frozen grains three diameters out nearly double the steady penetrating force of the closing drag,
#: many times the reference set's seed scatter of that force, while its angle facts stay near that
#: scatter; forces are what the calibration measures (choice of this project, at a third more CPU time).
CALIBRATION_ACTIVE_ZONE = False


def calibration_cases(ref_bed: BedSpec, grain_d_m: float = 0.004) -> list[Case]:
    """The reversal-physics calibration runs (issue 10) in the reference configuration (its bed, gap, depth,
    speed and pours), four seeds each, on the full bed (CALIBRATION_ACTIVE_ZONE)."""
    tag = f"45-FJ-buried-d{grain_d_m * 1e3:g}"
    legs_txt = "/".join(f"{x * 1e3:g}" for x in CALIBRATION_MATRIX_LEGS_M)
    locked = [Case(f"cal-locked-{a:g}deg-{tag}",
                   reference_scene("45-FJ", grain_d_m, drive="opening", legs_m=CALIBRATION_LOCKED_LEGS_M,
                                   hinge_locked=True, theta_start_deg=a, active=CALIBRATION_ACTIVE_ZONE),
                   ref_bed, "buried", "calibration", seeds=SEEDS[:4],
                   note=f"hinge locked at {a:g} deg: anchoring, then penetrating "
                        f"({', '.join(f'{x * 1e3:g}' for x in CALIBRATION_LOCKED_LEGS_M)} mm)")
              for a in CALIBRATION_LOCKED_DEG]
    matrix = [Case(f"cal-matrix-anchor-first-{tag}",
                   reference_scene("45-FJ", grain_d_m, drive="opening", legs_m=CALIBRATION_MATRIX_LEGS_M,
                                   active=CALIBRATION_ACTIVE_ZONE),
                   ref_bed, "buried", "calibration", seeds=SEEDS[:4],
                   note=f"free hinge, anchoring first; legs {legs_txt} mm"),
              Case(f"cal-matrix-penetrate-first-{tag}",
                   reference_scene("45-FJ", grain_d_m, drive="closing", legs_m=CALIBRATION_MATRIX_LEGS_M,
                                   active=CALIBRATION_ACTIVE_ZONE),
                   ref_bed, "buried", "calibration", seeds=SEEDS[:4],
                   note=f"free hinge, penetrating first (from theta_max); legs {legs_txt} mm")]
    return locked + matrix


#: The build order of the whole plan (name prefix, seed index): a partial build (a session's worth) should
#: hold the reference pair and the gap study's extremes before the further seeds and the studies.
BUILD_ORDER = (("gap-0mm", 0), ("gap-1mm", 0), ("ref-45-FJ-", 0), ("ref-45-noFJ-", 0), ("gap-5mm", 0),
               ("gap-8mm", 0), ("ref-45-FJ-", 1), ("ref-45-noFJ-", 1), ("gap-2mm", 0))


def plan_runs(cases: list[Case]) -> list[tuple[Case, int]]:
    """(case, seed) pairs: first those BUILD_ORDER names, then seed-major within each study so that partial
    builds cover every case early."""
    first = []
    for prefix, i in BUILD_ORDER:
        first += [(c, c.seeds[i]) for c in cases if c.name.startswith(prefix) and i < len(c.seeds)]
    return first + [r for r in _seed_major(cases) if r not in first]


def _seed_major(cases: list[Case]) -> list[tuple[Case, int]]:
    out = []
    by_study: dict[str, list[Case]] = {}
    for c in cases:
        by_study.setdefault(c.study, []).append(c)
    for study_cases in by_study.values():
        n = max(len(c.seeds) for c in study_cases)
        for i in range(n):
            out += [(c, c.seeds[i]) for c in study_cases if i < len(c.seeds)]
    return out


# ---------------------------------------------------------------------------------------------------------
# facts of one run

def _fit_o1(x_mm: np.ndarray, theta_deg: np.ndarray) -> float:
    """O1 of the paper's quadratic opening fit theta = O1 x^2 + O2 x + O3 (Sec. 3.3.1), per mm^2."""
    if len(x_mm) < 5:
        return float("nan")
    return float(np.polyfit(x_mm, theta_deg, 2)[0])


def run_facts(df: pd.DataFrame, scene: FootScene) -> dict:
    """The single-foot facts of one run (Sec. 4.1, 4.2): opening distance (both plates within 1 deg of
    theta_max), closing distance (the mean plate angle within 1 deg of its steady closed angle), theta_min (the
    steady closed angle), the sign of the opening fit's O1, the force change of sign at the reversal."""
    theta_max = scene.foot.theta_max_deg
    out: dict = {}
    legs = sorted(df["leg"].unique())
    if scene.hinge_locked:
        return locked_facts(df, scene)
    open_leg = close_leg = None
    if scene.drive == "closing":
        close_leg = df[df["leg"] == legs[0]]
    else:
        open_leg = df[df["leg"] == legs[0]]
        if len(legs) > 1:
            close_leg = df[df["leg"] == legs[1]]
    if open_leg is not None:
        x0 = float(open_leg["displacement_mm"].iloc[0])
        leg = open_leg.assign(displacement_mm=open_leg["displacement_mm"] - x0)
        d_open = analysis.opening_distance_mm(leg, theta_max)
        out["opening_distance_mm"] = d_open
        out["theta_end_of_opening_deg"] = float(analysis.mean_theta_deg(leg).iloc[-max(1, len(leg) // 10):].mean())
        upto = leg[leg["displacement_mm"] <= (d_open if math.isfinite(d_open) else leg["displacement_mm"].max())]
        o1 = _fit_o1(upto["displacement_mm"].to_numpy(), analysis.mean_theta_deg(upto).to_numpy())
        out["opening_O1_deg_per_mm2"] = o1
        out["opening_O1_sign"] = float(np.sign(o1)) if math.isfinite(o1) else float("nan")
    if close_leg is not None:
        x0 = float(close_leg["displacement_mm"].iloc[0])
        leg = close_leg.assign(displacement_mm=close_leg["displacement_mm"] - x0)
        out["theta_min_deg"] = analysis.closed_angle_deg(leg)
        out["closing_distance_mm"] = analysis.closing_distance_mm(leg)
        out["theta_start_of_closing_deg"] = float(analysis.mean_theta_deg(leg).iloc[0])
    if open_leg is not None and close_leg is not None:
        rev = analysis.reversal_figures(df)
        out["force_sign_change_at_reversal"] = float(rev["force_sign_change_at_reversal"])
        out["force_before_reversal_N"] = rev["force_before_reversal_N"]
        out["force_steady_after_reversal_N"] = rev["force_steady_after_reversal_N"]
    steady = df[df["leg"] == legs[-1]]
    out["force_x_total_end_N"] = float(steady["force_x_total_N"].iloc[-max(1, len(steady) // 5):].mean())
    return out


#: Where a locked foot's branch counts as steady: past this much travel into fresh grains, mm (the paper's
#: forces converge within about 20 mm of the start of a drag, Sec. 4.2; choice of this project).
STEADY_AFTER_MM = 20.0


def locked_facts(df: pd.DataFrame, scene: FootScene, steady_after_mm: float = STEADY_AFTER_MM) -> dict:
    """A locked foot's steady resistance (N, opposing the motion, so positive) in fresh grains: anchoring over
    the legs in -x, penetrating over those in +x, each counted only where the hinge is more than
    ``steady_after_mm`` beyond every point the foot reached before in that direction (behind it lies its own
    wake)."""
    out: dict = {"theta_locked_deg": float(analysis.mean_theta_deg(df).mean())}
    reach = {-1: 0.0, +1: 0.0}                   # furthest hinge travel so far in each direction, mm
    picked: dict = {-1: [], +1: []}
    for k, leg in enumerate(scene.legs):
        d = scene.first_dir * (1 if k % 2 == 0 else -1)
        rows = df[df["leg"] == k]
        ahead = d * rows["x_mm"] - reach[d]
        picked[d].append(-d * rows.loc[ahead >= steady_after_mm, "force_x_total_N"])
        if len(rows):
            reach[d] = max(reach[d], float((d * rows["x_mm"]).max()))
            reach[-d] = max(reach[-d], float((-d * rows["x_mm"]).max()))
    for d, key in ((-1, "force_anchoring_steady_N"), (+1, "force_penetrating_steady_N")):
        vals = pd.concat(picked[d]) if picked[d] else pd.Series(dtype=float)
        out[key] = float(vals.mean()) if len(vals) else float("nan")
    return out


# ---------------------------------------------------------------------------------------------------------
# the archive

def run_dir(archive: Path, case: Case, seed: int) -> Path:
    return Path(archive) / "runs" / case.name / str(seed)


def read_archived_table(folder: Path) -> pd.DataFrame:
    with gzip.open(folder / "table.csv.gz", "rt") as f:
        return pd.read_csv(f)


FAILED_FILE = "failed.json"


def archived_failure(folder: Path, case: "Case", seed: int, deck_dir: Path | None = None) -> dict | None:
    """The archived failure of (case, seed) when it was made with today's decks and code (its provenance
    hash matches), else None: a failure recorded for other inputs says nothing about these."""
    try:
        rec = json.loads((folder / FAILED_FILE).read_text())
    except (OSError, ValueError):
        return None
    return rec if rec.get("provenance", {}).get("run_code_hash") == run_code_hash(case, seed, deck_dir) else None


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


def archived_state(folder: Path, case: "Case", seed: int, deck_dir: Path | None = None) -> tuple[str, dict | None]:
    """(status, record) of (case, seed), each file read and the provenance hash computed once. status is
    "missing", "fresh", "stale" (its provenance hash differs from the current decks and code) or "failed" (no
    run, but a reproducible failure archived with today's provenance); record is the run's run.json for fresh
    and stale, the failure's failed.json for failed, None for missing."""
    meta = folder / "run.json"
    if not (meta.exists() and (folder / "table.csv.gz").exists()):
        failure = archived_failure(folder, case, seed, deck_dir)
        return ("failed", failure) if failure else ("missing", None)
    try:
        rec = json.loads(meta.read_text())
        prov = rec["provenance"]
    except (OSError, ValueError, KeyError):
        return "missing", None
    return ("fresh" if prov.get("run_code_hash") == run_code_hash(case, seed, deck_dir) else "stale"), rec


def archived_status(folder: Path, case: "Case", seed: int, deck_dir: Path | None = None) -> str:
    """The status of ``archived_state``."""
    return archived_state(folder, case, seed, deck_dir)[0]


def build_one(case: Case, seed: int, archive: Path, work: Path, timeout_s: float | None = None,
              progress: bool = True) -> dict:
    """Run one (case, seed) and write it whole into the archive (temporary folder, then rename)."""
    bed = case.bed_for(seed)
    t_start = time.time()
    load0 = os.getloadavg()[0]
    # the provenance of what LIGGGHTS reads, taken before it reads it (an edit during the run is not its code)
    code_hash, decks = run_code_hash(case, seed), deck_hash()
    cached = ensure_bed(bed, ranks=case.ranks, timeout_s=timeout_s, progress=progress)
    out = work / f"{case.name}-{seed}"
    if out.exists():
        shutil.rmtree(out)
    t0 = time.monotonic()
    try:
        df = run_scene(case.scene, bed, out, ranks=case.ranks, timeout_s=timeout_s, progress=progress)
    except LiggghtsError as exc:
        if exc.reproducible:
            record_failure(archive, case, seed, exc.error_line, time.monotonic() - t0, code_hash=code_hash)
        raise
    wall = time.monotonic() - t0
    load1 = os.getloadavg()[0]
    packing = packing_fraction(cached.folder / "bed_atoms.txt", bed.box_x_m, bed.box_y_m, cached.surface_z_m)
    facts = run_facts(df, case.scene)
    facts["packing_fraction"] = packing
    record = {
        "case": case.name, "seed": seed, "facts": facts,
        "provenance": {
            "run_code_hash": code_hash, "deck_hash": decks, "seed": seed,
            "liggghts_version": liggghts_version(out / "log.foot"), "wall_s": wall,
            "cpu_s": df.attrs.get("cpu_s"), "peak_rss_mb": df.attrs.get("peak_rss_mb"),
            "bed_build_wall_s": cached.manifest.get("build_wall_s"), "bed_key": cached.folder.name,
            "ranks": case.ranks, "n_spheres": int(df.attrs["n_spheres"]), "n_active": int(df.attrs["n_active"]),
            "steps": int(df.attrs["steps"]), "dt_s": df.attrs["dt_s"],
            "drive_particle_steps_per_s": df.attrs["drive_particle_steps_per_s"],
            "load_average_1min_start_end": [load0, load1], "started_utc": time.strftime(
                "%Y-%m-%dT%H:%M:%SZ", time.gmtime(t_start)), "host_cpus": os.cpu_count(),
            "python": platform.python_version(), "machine": platform.machine(),
        },
        "case_spec": case.as_dict(),
    }
    dest = run_dir(archive, case, seed)
    dest.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".tmp-{seed}-", dir=dest.parent))
    try:
        buf = io.StringIO()
        df.to_csv(buf, index=False, float_format="%.6g")
        with gzip.open(tmp / "table.csv.gz", "wt", compresslevel=9) as f:
            f.write(buf.getvalue())
        (tmp / "run.json").write_text(json.dumps(json_safe(record), indent=1))
        if dest.exists():
            old = Path(tempfile.mkdtemp(prefix=".old-", dir=dest.parent))
            os.replace(dest, old / "entry")
            shutil.rmtree(old, ignore_errors=True)
        os.replace(tmp, dest)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    shutil.rmtree(out, ignore_errors=True)
    return record


def _stats(values: list[float]) -> dict:
    v = np.array([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    n = int(len(v))
    if n == 0:
        return {"mean": None, "sd": None, "se": None, "n": 0, "values": [None if x is None else x for x in values]}
    sd = float(np.std(v, ddof=1)) if n > 1 else None
    return {"mean": float(v.mean()), "sd": sd, "se": sd / math.sqrt(n) if sd is not None else None, "n": n,
            "values": [None if (x is None or not math.isfinite(x)) else float(x) for x in values]}


FACT_KEYS = ("opening_distance_mm", "closing_distance_mm", "theta_min_deg", "opening_O1_deg_per_mm2",
             "opening_O1_sign", "packing_fraction", "force_sign_change_at_reversal", "theta_end_of_opening_deg",
             "force_before_reversal_N", "force_steady_after_reversal_N", "force_x_total_end_N",
             "theta_locked_deg", "force_anchoring_steady_N", "force_penetrating_steady_N")


def summarise(archive: Path, cases: list[Case] | None = None, deck_dir: Path | None = None) -> dict:
    """The contract summary of the archive: per case the facts (mean, sd, se over seeds) recomputed from the
    archived tables, with each run's provenance and freshness."""
    archive = Path(archive)
    cases = cases if cases is not None else plan("all")
    out_cases, failed = [], []
    for case in cases:
        runs = []
        for seed in case.seeds:
            folder = run_dir(archive, case, seed)
            status, rec = archived_state(folder, case, seed, deck_dir)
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
    summary = {"schema_version": SCHEMA_VERSION, "deck_hash": deck_hash(deck_dir),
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


def build(which: str = "all", archive: Path | None = None, jobs: int = 2, max_runs: int | None = None,
          rerun_stale: bool = False, timeout_s: float | None = None, progress: bool = True,
          log=sys.stderr, retry_failed: bool = False) -> dict:
    """Build (or resume) the set ``which``: run every planned (case, seed) that the archive lacks (or holds
    stale, with ``rerun_stale``; or as a reproducible failure, with ``retry_failed``), at most ``max_runs`` of
    them, ``jobs`` runs at a time (a run on 2 MPI ranks counts twice); the summary is rewritten after every
    finished run."""
    from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait
    archive = Path(archive or ARCHIVE_DIR)
    cases = plan(which)
    summary_cases = cases if which == "tiny" else plan("all")     # the summary always covers the whole plan
    todo, stale = [], []
    for case, seed in plan_runs(cases):
        st, rec = archived_state(run_dir(archive, case, seed), case, seed)
        if st == "missing" or (st == "stale" and rerun_stale) or (st == "failed" and retry_failed):
            todo.append((case, seed))
        elif st == "stale":
            stale.append((case, seed))
        elif st == "failed":
            print(f"dem-reference: {case.name} seed {seed} FAILED before with today's decks ("
                  f"{rec['error']}); not rerun "
                  f"(--retry-failed reruns it)", file=log)
    for case, seed in stale:
        print(f"dem-reference: {case.name} seed {seed} is STALE (decks or runner changed); kept, not rerun "
              f"(--rerun-stale reruns it)", file=log)
    if max_runs is not None:
        todo = todo[:max_runs]
    print(f"dem-reference: {len(todo)} run(s) to do, archive {archive}", file=log, flush=True)
    work = REPO / "build" / "dem-reference-work"
    work.mkdir(parents=True, exist_ok=True)
    done, errors = 0, []
    t0 = time.monotonic()
    with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        running = {}
        queue = list(todo)
        busy = 0
        while queue or running:
            while queue and (busy == 0 or busy + queue[0][0].ranks <= jobs):
                case, seed = queue.pop(0)
                fut = pool.submit(build_one, case, seed, archive, work, timeout_s, progress)
                running[fut] = (case, seed)
                busy += case.ranks
            finished, _ = wait(list(running), return_when=FIRST_COMPLETED)
            for fut in finished:
                case, seed = running.pop(fut)
                busy -= case.ranks
                try:
                    rec = fut.result()
                    done += 1
                    f = rec["facts"]
                    print(f"dem-reference: done {case.name} seed {seed} in {rec['provenance']['wall_s']:.0f} s "
                          f"({done}/{len(todo)}, {time.monotonic() - t0:.0f} s so far): "
                          + ", ".join(f"{k} {v:.3g}" for k, v in f.items()
                                      if isinstance(v, float) and math.isfinite(v) and k in FACT_KEYS[:6]),
                          file=log, flush=True)
                except LiggghtsError as exc:
                    errors.append(f"{case.name} seed {seed}: {exc}")
                    print(f"dem-reference: FAILED {case.name} seed {seed}: {exc}", file=log, flush=True)
                write_summary(archive, summary_cases)
    summary = write_summary(archive, summary_cases)
    summary["errors"] = errors
    return summary


# ---------------------------------------------------------------------------------------------------------
# the reference set against the experiment (Sec. 4.1, 4.2) and the studies

def _case(summary: dict, name: str) -> dict | None:
    return next((c for c in summary["cases"] if c["name"] == name), None)


def _row(check: str, fact: dict | None, ref_id: str | None, published: float | None, tol: float | None,
         kind: str = "band", unit: str = "", u_grid: float | None = None) -> dict:
    """One comparison: E = S - D (ASME V&V 20) with u_num the DEM's numerical uncertainty, the seed scatter
    of its mean (its standard error) combined with the resolution's (u_grid, from the grain-size study's GCI
    where its trend is monotone), and u_D the published point's tolerance; "within" when
    |E| <= sqrt(u_num^2 + u_D^2)."""
    row = {"check": check, "reference_id": ref_id, "D": published, "u_D": tol, "unit": unit, "kind": kind}
    if not fact or fact.get("mean") is None:
        row.update(S=None, verdict="no data", reason="no finished run of this case (or the fact was not reached)")
        return row
    S, se, sd = fact["mean"], fact.get("se"), fact.get("sd")
    u_num = math.hypot(se or 0.0, u_grid or 0.0) if (se is not None or u_grid is not None) else None
    row.update(S=S, sd=sd, u_num=u_num, u_num_seed=se, u_num_grid=u_grid, n=fact.get("n"))
    if kind == "band":
        E = S - published
        u_val = math.hypot(u_num or 0.0, tol or 0.0)
        row.update(E=E, u_val=u_val, verdict="within" if abs(E) <= u_val else "missed",
                   missed_by=max(0.0, abs(E) - u_val))
    elif kind == "at-least":
        row.update(E=S - published, verdict="within" if S >= published else "missed",
                   missed_by=max(0.0, published - S))
    elif kind == "negative":
        row.update(verdict="within" if S < 0 else "missed", missed_by=None)
    return row


def grid_uncertainty(summary: dict, key: str) -> float | None:
    """The resolution's standard uncertainty of a 45-FJ reference fact: the grain-size study's GCI_fine over
    its safety factor (ASME V&V 20 turns the GCI, a 95 % band, into a standard uncertainty so), None where
    the study has no monotone trend."""
    from validation.convergence import SAFETY_FACTOR
    cv = (((summary.get("grain_study") or {}).get("facts") or {}).get(key) or {}).get("convergence") or {}
    return cv["gci_fine_abs"] / SAFETY_FACTOR if cv.get("gci_fine_abs") is not None else None


def experiment_comparison(summary: dict) -> list[dict]:
    """The acceptance facts of the reference configuration beside the experiment: 45-FJ opening distance,
    closing distance, theta_min and the sign of O1; 45-noFJ theta_min at 20 deg or more (the smallest no-FJ
    closed angle the paper reports, theta_max 30) and above the joint's by more than the seed scatter."""
    from rft_model.references import published
    fj = _case(summary, "ref-45-FJ-reversal-buried-d4")
    nofj = _case(summary, "ref-45-noFJ-reversal-buried-d4")
    ff = fj["facts"] if fj else {}
    nf = nofj["facts"] if nofj else {}
    rows = []
    for key_id, check, key, rid in (
            ("opening_distance_45FJ", "45-FJ opening distance", "opening_distance_mm", "open_distance_45FJ_mm"),
            ("closing_distance_45FJ", "45-FJ closing distance", "closing_distance_mm", "close_distance_45FJ_mm"),
            ("theta_min_45FJ", "45-FJ theta_min", "theta_min_deg", "theta_min_FJ_deg"),
            ("theta_min_45noFJ", "45-noFJ theta_min", "theta_min_deg", "theta_min_45noFJ_deg")):
        ref = published(rid)
        facts = nf if "noFJ" in check else ff
        rows.append({"id": key_id, **_row(check, facts.get(key), rid, ref.value, ref.tolerance, unit=ref.unit,
                                          u_grid=None if "noFJ" in check else grid_uncertainty(summary, key))})
    floor = published("theta_min_30noFJ_deg")
    rows.append({"id": "theta_min_45noFJ_floor", **_row("45-noFJ theta_min at least the smallest no-FJ closed "
                 "angle", nf.get("theta_min_deg"), floor.id, floor.value, None, kind="at-least", unit="deg")})
    rows.append({"id": "opening_O1_45FJ", **_row("45-FJ opening fit O1 < 0 (rapid start)",
                 ff.get("opening_O1_deg_per_mm2"), "shape_opening_rapid_start", None, None, kind="negative",
                 unit="deg/mm2")})
    a, b = ff.get("theta_min_deg"), nf.get("theta_min_deg")
    row = {"id": "theta_min_joint_effect",
           "check": "theta_min without the joint above with it by more than the seed scatter",
           "reference_id": "theta_min_45noFJ_deg", "unit": "deg", "kind": "difference"}
    if a and b and (a.get("sd") is None or b.get("sd") is None) and a.get("mean") is not None \
            and b.get("mean") is not None:
        row.update(S=b["mean"] - a["mean"], verdict="no data",
                   reason="one pour of a case: no seed scatter to hold the difference against yet")
    elif a and b and a.get("mean") is not None and b.get("mean") is not None:
        diff = b["mean"] - a["mean"]
        scatter = math.hypot(a.get("sd") or 0.0, b.get("sd") or 0.0)
        row.update(S=diff, u_num=scatter, verdict="within" if diff > scatter else "missed",
                   missed_by=max(0.0, scatter - diff))
    else:
        row.update(S=None, verdict="no data", reason="both reference cases are needed")
    rows.append(row)
    return rows


def gap_study(summary: dict) -> list[dict]:
    """theta_min and the closing distance against the ratio of joint gap to grain size (one pour each)."""
    rows = [c for c in summary["cases"] if c["study"] == "gap"]
    return sorted(({"gap_mm": c["gap_mm"], "grain_d_mm": c["grain_d_mm"], "gap_to_grain": c["gap_to_grain"],
                    "n_seeds": c["n_seeds"],
                    **{k: c["facts"].get(k, {}).get("mean") for k in ("theta_min_deg", "closing_distance_mm")}}
                   for c in rows), key=lambda r: r["gap_to_grain"])


def grain_study(summary: dict) -> dict:
    """The reference 45-FJ drag at three or more grain sizes: the angle facts and the steady forces of both
    branches (the anchoring force before the reversal, the penetrating force at the end); observed order and
    GCI where the trend is monotone (validation.convergence)."""
    from validation.convergence import convergence
    cases = [c for c in summary["cases"] if c["design"] == "45-FJ" and c["drag"] == "reversal"
             and c["depth"] == "buried" and c["study"] in ("grain", "reference")]
    cases.sort(key=lambda c: c["grain_d_mm"])
    out = {"sizes_mm": [c["grain_d_mm"] for c in cases], "facts": {}}
    for key in ("opening_distance_mm", "closing_distance_mm", "theta_min_deg", "force_before_reversal_N",
                "force_x_total_end_N"):
        vals = [c["facts"].get(key, {}).get("mean") for c in cases]
        entry = {"values": vals, "sd": [c["facts"].get(key, {}).get("sd") for c in cases]}
        if len(cases) >= 3 and all(v is not None for v in vals[:3]):
            entry["convergence"] = convergence(tuple(out["sizes_mm"][:3]), tuple(vals[:3]))
        out["facts"][key] = entry
    return out


def _mean_prov(case: dict, key: str) -> float | None:
    vals = [r["provenance"].get(key) for r in case["runs"]]
    return float(np.mean(vals)) if vals and all(v is not None for v in vals) else None


def cost_study(summary: dict) -> list[dict]:
    """Each cost-cutting effect beside the full bed, on one seed, in one build: wall time and CPU time (the
    LIGGGHTS child's, all ranks; the machine's load shares the cores, so CPU time is the figure that does not
    depend on it) as ratios to the full bed, and its theta_min / closing-distance error against the full bed beside the reference set's
    seed scatter (the sd over its pours; the end force is the steady penetrating force after the closing in
    both)."""
    full = _case(summary, "cost-full-45-FJ-closing-buried-d4")
    ref = _case(summary, "ref-45-FJ-reversal-buried-d4")
    if not full:
        return []
    rows = []
    for c in summary["cases"]:
        if c["study"] != "cost":
            continue
        cpu, cpu_full = _mean_prov(c, "cpu_s"), _mean_prov(full, "cpu_s")
        row = {"name": c["name"], "note": c["note"], "ranks": c["ranks"], "n_spheres": c["n_spheres"],
               "n_active": c["n_active"], "wall_s": c["wall_s"]["mean"],
               "wall_ratio_to_full": c["wall_s"]["mean"] / full["wall_s"]["mean"],
               "core_s_ratio_to_full": c["wall_s"]["mean"] * c["ranks"] / full["wall_s"]["mean"],
               "cpu_s": cpu, "cpu_ratio_to_full": cpu / cpu_full if cpu and cpu_full else None,
               "load_average_1min_start_end": [r["provenance"].get("load_average_1min_start_end") for r in c["runs"]]}
        for key in ("theta_min_deg", "closing_distance_mm", "force_x_total_end_N"):
            a, b = c["facts"].get(key, {}).get("mean"), full["facts"].get(key, {}).get("mean")
            row[f"{key}_error_vs_full"] = (a - b) if a is not None and b is not None else None
            row[f"{key}_seed_sd"] = ref["facts"].get(key, {}).get("sd") if ref else None
        rows.append(row)
    return rows


def harness_metrics(summary: dict) -> dict:
    """What the harness's dem-reference scene reads (no rerun): run counts, stale runs, each case's fact
    means, and the comparison with the experiment by check id (its S, E, verdict)."""
    cases = {c["name"]: {"n_seeds": c["n_seeds"], "stale_runs": c["stale_runs"],
                         **{k: v.get("mean") for k, v in c["facts"].items()}} for c in summary["cases"]}
    within = {r["id"]: (1.0 if r["verdict"] == "within" else 0.0 if r["verdict"] == "missed" else None)
              for r in summary.get("experiment_comparison", [])}
    return {"n_runs": sum(c["n_seeds"] for c in summary["cases"]),
            "stale_runs": sum(c["stale_runs"] for c in summary["cases"]), "cases": cases,
            "experiment": {r["id"]: {k: r.get(k) for k in ("S", "E", "u_num", "u_D", "D", "n", "missed_by")}
                           for r in summary.get("experiment_comparison", [])},
            "within_band": within, "cost_within_scatter": cost_within_scatter(summary)}


#: A cost-cutting effect's error against the full bed counts as inside the seed scatter when it is at most
#: this many seed standard deviations (the full bed is one run of its own: about a 95 % band of one run
#: about the mean; choice of this project).
COST_SCATTER_FACTOR = 2.0
_COST_TRICKS = {"cost-active-45-FJ-closing-buried-d4": "active_zone", "cost-cut-45-FJ-closing-buried-d4": "domain_cut",
                "cost-mpi2-45-FJ-closing-buried-d4": "mpi2"}


def cost_within_scatter(summary: dict) -> dict:
    """Per cost-cutting effect: 1 when each fact's error against the full bed is inside COST_SCATTER_FACTOR
    seed sd, else 0, with the worst ratio |error| / sd (None until its run is archived)."""
    out = {}
    for r in summary.get("cost_study", []):
        trick = _COST_TRICKS.get(r["name"])
        if trick is None:
            continue
        ratios = {k: abs(r[f"{k}_error_vs_full"]) / r[f"{k}_seed_sd"]
                  for k in ("theta_min_deg", "closing_distance_mm", "force_x_total_end_N")
                  if r.get(f"{k}_error_vs_full") is not None and r.get(f"{k}_seed_sd")}
        if ratios:
            worst = max(ratios, key=ratios.get)
            out[trick] = {"within": 1.0 if ratios[worst] <= COST_SCATTER_FACTOR else 0.0,
                          "worst_fact": worst, "worst_error_over_sd": ratios[worst], "error_over_sd": ratios}
    return out


def archive_digest(archive: Path | None = None) -> str:
    """Hash of the archived runs' records (every runs/<case>/<seed>/run.json): what the dem-reference scene's
    results depend on."""
    folder = Path(archive or ARCHIVE_DIR) / "runs"
    h = hashlib.sha256()
    for path in sorted(folder.glob("*/*/run.json")):
        h.update(str(path.relative_to(folder)).encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]
