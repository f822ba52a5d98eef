"""TODO docstring."""
from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass, replace

from rft_model.dem_law import CalibrationMissing, law_sets, load_calibration
from rft_model.designs import DEM_BED, design
from rft_model.locomotion import burrow, pair_motion
from rft_model.references import paper_period_s
from rft_model.references import value as ref_value
from validation.paths import PLAN_DIR, SCENE_DIR
from validation.spec.dem import (
    DRIVES,
    HINGES,
    MAX_LEGS,
    PACKING_ESTIMATE,
    TINY_BED,
    BedSpec,
    FootScene,
    dem_specs,
)
from validation.spec.scenes import load_scene

#: Primes for the pours (in.bed's insertion seed: a prime > 10000, none of the deck's own template seeds).
SEEDS = (15485863, 49979687, 67867979, 86028121, 104395301, 122949829)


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
    check of the calibrated law, validation.studies.dem_check, in none of the others), in the order they should be
    built."""
    if which == "tiny":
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


# ---- the DEM check of the calibrated law: the legs the calibrated model predicts

#: The predicted motion the check drives (issue 10, item 4): 45-FJ, 30 mm stroke, three cycles, front pair.
CHECK_DESIGN = "45-FJ"


CHECK_STROKE_MM = 30.0


CHECK_CYCLES = 3


CHECK_PAIR = "front"


CHECK_SEEDS = 4


#: Leg lengths (m) are rounded to this many decimals (1 um) before they become deck variables: the plan is
#: reproducible to the digit whatever the platform's last bits.
LEG_ROUND_DIGITS = 6


CASE_PREFIX = "check-calibrated"


#: The check's case at the reference grain (check_cases names it the same way for any grain).
CHECK_CASE = f"{CASE_PREFIX}-{CHECK_DESIGN}-{CHECK_STROKE_MM:g}mm-buried-d4"


def predicted_motion(calibration: dict | None = None, motion: dict | None = None) -> dict:
    """rft_model's pair_motion of the check (CHECK_*) with the central calibrated law, legs rounded."""
    mo = motion or {"design": CHECK_DESIGN, "stroke_mm": CHECK_STROKE_MM, "cycles": CHECK_CYCLES,
                    "pair": CHECK_PAIR, "leg_round_digits": LEG_ROUND_DIGITS}
    cal = calibration if calibration is not None else load_calibration()
    d = design(mo["design"])
    central, _ = law_sets(cal, d)
    r = burrow(d, mo["stroke_mm"] * 1e-3, paper_period_s(mo["stroke_mm"]), law=central)
    m = pair_motion(r, mo["pair"], mo["cycles"])
    m["legs_m"] = [round(x, mo["leg_round_digits"]) for x in m["legs_m"]]
    m["theta_start_deg"] = round(m["theta_start_deg"], 6)
    m["calibration_archive_digest"] = cal["archive_digest"]
    return m


def check_cases(ref_bed, grain_d_m: float = 0.004, calibration: dict | None = None) -> list:
    """The check's case (a list of one), in the calibration runs' configuration; ValueError in one line
    when the calibration is not fitted yet."""
    try:
        m = predicted_motion(calibration)
    except CalibrationMissing:
        raise ValueError("the DEM check drives the legs the DEM-calibrated law predicts, so it needs the "
                         "calibration first: rft_model/calibration/dem_calibrated.json is absent; archive the "
                         "calibration runs (`make dem-reference`) and fit them with `make dem-calibration`") from None
    drive = "closing" if m["first_dir"] > 0 else "opening"     # the foot points +x: +x penetrates
    sc = reference_scene(CHECK_DESIGN, grain_d_m, drive=drive, legs_m=tuple(m["legs_m"]),
                           theta_start_deg=m["theta_start_deg"], active=CALIBRATION_ACTIVE_ZONE)
    name = f"{CASE_PREFIX}-{CHECK_DESIGN}-{CHECK_STROKE_MM:g}mm-buried-d{grain_d_m * 1e3:g}"
    legs_txt = "/".join(f"{x * 1e3:.1f}" for x in m["legs_m"])
    return [Case(name, sc, ref_bed, "buried", "check", seeds=SEEDS[:CHECK_SEEDS],
                   note=f"the calibrated model's {CHECK_PAIR} pair at {CHECK_STROKE_MM:g} mm, {CHECK_CYCLES} "
                        f"cycles: legs {legs_txt} mm from {m['theta_start_deg']:.1f} deg "
                        f"(calibration {m['calibration_archive_digest']})")]


# ---- the plans as data: validation/plans/*.json, read and checked whole by one loader -------------------

STUDIES = ("reference", "gap", "cost", "grain", "ladder", "calibration", "check", "tiny")
#: The bed recipes a case may name: buried_bed at its grain, the paper's box with "2 mm" read as the radius,
#: the tests' tiny bed.
BEDS = ("buried", "paper-reading", "tiny")
_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,79}$")
_CASE_KEYS = {"name", "study", "reference", "design", "drive", "depth", "bed", "grain_d_mm", "gap_mm",
              "active_zone", "legs_mm", "seeds", "ranks", "scene_overrides", "bed_overrides", "scene_file",
              "overrides_why", "note"}
#: A scene override: its key in the plan, the FootScene field, its kind and range (in the plan's units).
_SCENE_OVERRIDES = {"stroke_mm": ("stroke_m", "mm", 1.0, 1000.0), "speed_mm_s": ("speed_m_s", "mm", 0.1, 500.0),
                    "theta_start_deg": ("theta_start_deg", "number", 0.0, 90.0),
                    "hinge": ("hinge", "choice", HINGES, None), "steps_per_call": ("steps_per_call", "int", 1, 1000),
                    "hinge_locked": ("hinge_locked", "bool", None, None)}
#: A bed override; a cut box keeps the bed's depth, so its sphere count follows the footprint.
_BED_OVERRIDES = {"dt_fraction": ("dt_fraction", "number", 0.01, DEM_BED.max_time_step_fraction_of_rayleigh),
                  "box_x_mm": ("box_x_m", "mm", 20.0, 1000.0), "box_y_mm": ("box_y_m", "mm", 20.0, 1000.0)}
_PLAN_KEYS = {"description", "cases", "include", "study_order", "build_first", "motion"}
_MOTION_KEYS = {"design": "text", "stroke_mm": "number", "cycles": "int", "pair": "text", "leg_round_digits": "int"}


def _fail(where: str, what: str):
    raise ValueError(f"{where} {what}")


def _keys(where: str, d, allowed) -> dict:
    if not isinstance(d, dict):
        _fail(where, "must be a JSON object")
    extra = sorted(set(d) - set(allowed))
    if extra:
        _fail(where, f"has unknown key {extra[0]!r}; allowed: {', '.join(sorted(allowed))}")
    return d


def _number(where: str, v, lo: float, hi: float, unit: str = "") -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or not lo <= v <= hi:
        _fail(where, f"must be a number in [{lo:g}, {hi:g}]{unit}, got {v!r}")
    return float(v)


def _int(where: str, v, lo: int, hi: int) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
        _fail(where, f"must be a whole number in [{lo}, {hi}], got {v!r}")
    return v


def _text(where: str, v, allowed=None) -> str:
    if not isinstance(v, str):
        _fail(where, f"must be a string, got {v!r}")
    if allowed is not None and v not in allowed:
        _fail(where, f"must be one of {', '.join(allowed)}, got {v!r}")
    return v


def _bool(where: str, v) -> bool:
    if not isinstance(v, bool):
        _fail(where, f"must be true or false, got {v!r}")
    return v


def _m(mm: float) -> float:
    """mm to m, correctly rounded (a whole number of mm gives the same double as its literal in m)."""
    return mm / 1000.0


def _overrides(where: str, d, table: dict) -> dict:
    """The dataclass changes of a scene or bed override object, each checked against its table row."""
    out = {}
    for key, v in _keys(where, d, table).items():
        field, kind, lo, hi = table[key]
        w = f"{where}.{key}"
        if kind == "mm":
            out[field] = _m(_number(w, v, lo, hi, " mm"))
        elif kind == "number":
            out[field] = _number(w, v, lo, hi)
        elif kind == "int":
            out[field] = _int(w, v, lo, hi)
        elif kind == "bool":
            out[field] = _bool(w, v)
        else:
            out[field] = _text(w, v, lo)
    return out


def shipped_dem_scene(name: str) -> tuple[FootScene, BedSpec]:
    """The DEM foot and bed of the shipped foot-drag scene validation/scenes/<name>.json (its one definition)."""
    sc = load_scene(SCENE_DIR / f"{name}.json")
    if "dem" not in sc.fidelities:
        raise ValueError(f"scene {name} has no DEM run")
    foot, bed = dem_specs(sc)
    if foot.theta_start_deg is not None:
        foot = replace(foot, theta_start_deg=float(foot.theta_start_deg))
    return foot, bed


def _case(where: str, d: dict, motion: dict | None, calibration: dict | None) -> Case:
    """One case of a plan file, checked whole, as the Case the runs are built from."""
    _keys(where, d, _CASE_KEYS)
    for key in ("name", "study", "depth") + (() if "scene_file" in d else ("design", "drive", "bed")):
        if key not in d:
            _fail(where, f"needs {key!r}")
    name = _text(f"{where}.name", d["name"])
    if not _NAME.match(name):
        _fail(f"{where}.name", f"must be letters, digits, '.', '_' or '-' (at most 80), got {name!r}")
    where = f"{where} ({name})"
    study = _text(f"{where}.study", d["study"], STUDIES)
    depth = _text(f"{where}.depth", d["depth"], DEPTHS)
    seeds = _int(f"{where}.seeds", d.get("seeds", 1), 1, len(SEEDS))
    ranks = _int(f"{where}.ranks", d.get("ranks", 1), 1, 64)
    reference = _bool(f"{where}.reference", d.get("reference", False))
    note = _text(f"{where}.note", d.get("note", ""))
    changes = _overrides(f"{where}.scene_overrides", d.get("scene_overrides", {}), _SCENE_OVERRIDES)
    bed_changes = _overrides(f"{where}.bed_overrides", d.get("bed_overrides", {}), _BED_OVERRIDES)
    if "scene_file" in d:
        for key in ("design", "drive", "bed", "grain_d_mm", "gap_mm", "active_zone", "legs_mm"):
            if key in d:
                _fail(where, f"takes {key!r} from its scene_file; set a difference in scene_overrides")
        if changes and not _text(f"{where}.overrides_why", d.get("overrides_why", "")):
            _fail(where, "needs 'overrides_why': why it differs from its scene_file")
        try:
            sc, bed = shipped_dem_scene(_text(f"{where}.scene_file", d["scene_file"]))
        except ValueError as e:
            _fail(f"{where}.scene_file", str(e))
        return Case(name, replace(sc, **changes), replace(bed, **bed_changes), depth, study, reference=reference,
                    seeds=SEEDS[:seeds], ranks=ranks, note=note)
    if "overrides_why" in d:
        _fail(where, "has 'overrides_why' but no scene_file")
    base = _text(f"{where}.bed", d["bed"], BEDS)
    if base == "buried":
        if "grain_d_mm" not in d:
            _fail(where, "needs 'grain_d_mm' for the buried bed")
        grain_d_m = _m(_number(f"{where}.grain_d_mm", d["grain_d_mm"], 0.5, 10.0, " mm"))
        bed = buried_bed(grain_d_m)
    else:
        if "grain_d_mm" in d:
            _fail(f"{where}.grain_d_mm", f"is fixed by the {base} bed; only the buried bed takes one")
        bed = BedSpec.paper_reading() if base == "paper-reading" else TINY_BED
        grain_d_m = bed.grain_d_m
    if {"box_x_m", "box_y_m"} & set(bed_changes):
        x, y = bed_changes.get("box_x_m", bed.box_x_m), bed_changes.get("box_y_m", bed.box_y_m)
        bed_changes["n_spheres"] = int(round(bed.n_spheres * x * y / (bed.box_x_m * bed.box_y_m), -2))
    bed = replace(bed, **bed_changes)
    design_name = _text(f"{where}.design", d["design"])
    try:
        design(design_name)
    except ValueError as e:
        _fail(f"{where}.design", str(e))
    drive = _text(f"{where}.drive", d["drive"], DRIVES + (("predicted",) if motion else ()))
    legs = d.get("legs_mm")
    if legs == "predicted" or drive == "predicted":
        if not motion or legs != "predicted" or drive != "predicted":
            _fail(where, "takes drive and legs_mm 'predicted' together, in a plan with a 'motion'")
        try:
            m = predicted_motion(calibration, motion)
        except CalibrationMissing:
            _fail(where, "drives the legs the DEM-calibrated law predicts, so it needs the calibration first: "
                  "rft_model/calibration/dem_calibrated.json is absent; archive the calibration runs "
                  "(`make dem-reference`) and fit them with `make dem-calibration`")
        drive = "closing" if m["first_dir"] > 0 else "opening"     # the foot points +x: +x penetrates
        changes.update(legs_m=tuple(m["legs_m"]), theta_start_deg=m["theta_start_deg"])
        if not note:
            legs_txt = "/".join(f"{x * 1e3:.1f}" for x in m["legs_m"])
            note = (f"the calibrated model's {motion['pair']} pair at {motion['stroke_mm']:g} mm, {motion['cycles']} "
                    f"cycles: legs {legs_txt} mm from {m['theta_start_deg']:.1f} deg "
                    f"(calibration {m['calibration_archive_digest']})")
    elif legs is not None:
        if not isinstance(legs, list) or not 1 <= len(legs) <= MAX_LEGS:
            _fail(f"{where}.legs_mm", f"must be a list of 1 to {MAX_LEGS} leg lengths in mm, got {legs!r}")
        changes["legs_m"] = tuple(_m(_number(f"{where}.legs_mm[{k}]", x, 1.0, 1000.0, " mm"))
                                  for k, x in enumerate(legs))
    active = _bool(f"{where}.active_zone", d.get("active_zone", False))
    gap = d.get("gap_mm")
    if gap == "design":
        sc = reference_scene(design_name, grain_d_m, depth=depth, drive=drive, active=active, **changes)
    else:
        if gap is not None:
            changes["gap_m"] = _m(_number(f"{where}.gap_mm", gap, 0.0, 20.0, " mm (or \"design\")"))
        if active:
            changes["active_margin_m"] = ACTIVE_MARGIN_GRAINS * grain_d_m
        sc = FootScene(design_name=design_name, drive=drive, foot_top_depth_m=_top_depth(depth, design(design_name).h_m),
                       **changes)
    try:
        sc.validate(bed)
    except ValueError as e:
        _fail(where, f"does not make a DEM run: {e}")
    return Case(name, sc, bed, depth, study, reference=reference, seeds=SEEDS[:seeds], ranks=ranks, note=note)


def _read(name: str) -> tuple[str, dict]:
    path = PLAN_DIR / f"{name}.json"
    where = f"validation/plans/{name}.json"
    try:
        data = json.loads(path.read_text())
    except OSError:
        raise ValueError(f"plan must be one of {', '.join(plan_names())}; got {name!r}") from None
    except json.JSONDecodeError as e:
        raise ValueError(f"{where} is not valid JSON: {e.msg} at line {e.lineno}") from None
    return where, _keys(where, data, _PLAN_KEYS)


def plan_names() -> list[str]:
    return sorted(p.stem for p in PLAN_DIR.glob("*.json"))


def _motion(where: str, data: dict) -> dict | None:
    if "motion" not in data:
        return None
    m = _keys(f"{where}: motion", data["motion"], _MOTION_KEYS)
    for key, kind in _MOTION_KEYS.items():
        if key not in m:
            _fail(f"{where}: motion", f"needs {key!r}")
        w = f"{where}: motion.{key}"
        {"text": lambda: _text(w, m[key]), "number": lambda: _number(w, m[key], 1.0, 500.0, " mm"),
         "int": lambda: _int(w, m[key], 1, 20)}[kind]()
    return m


def load_plan(name: str, calibration: dict | None = None, _seen: tuple = ()) -> list[Case]:
    """The cases of validation/plans/<name>.json, checked whole: ValueError naming the file, the field and
    what is allowed."""
    where, data = _read(name)
    if _text(f"{where}: description", data.get("description", "")) == "":
        _fail(f"{where}:", "needs a 'description'")
    if ("cases" in data) == ("include" in data):
        _fail(f"{where}:", "needs either 'cases' or 'include'")
    if "include" in data:
        names = data["include"]
        if not isinstance(names, list) or not names:
            _fail(f"{where}: include", f"must be a list of plan names, got {names!r}")
        cases = []
        for k, n in enumerate(names):
            if _text(f"{where}: include[{k}]", n, [p for p in plan_names() if p not in _seen + (name,)]):
                cases += load_plan(n, calibration, _seen + (name,))
        order = data.get("study_order", [])
        if not isinstance(order, list):
            _fail(f"{where}: study_order", f"must be a list of studies, got {order!r}")
        for k, s in enumerate(order):
            _text(f"{where}: study_order[{k}]", s, STUDIES)
        rank = {s: k for k, s in enumerate(order)}
        missing = sorted({c.study for c in cases} - set(rank))
        if missing:
            _fail(f"{where}: study_order", f"must name every study it includes; {missing[0]!r} is missing")
        cases = sorted(cases, key=lambda c: rank[c.study])
    else:
        if not isinstance(data["cases"], list) or not data["cases"]:
            _fail(f"{where}: cases", "must be a non-empty list")
        motion = _motion(where, data)
        cases = [_case(f"{where}: cases[{k}]", d, motion, calibration) for k, d in enumerate(data["cases"])]
    seen = set()
    for c in cases:
        if c.name in seen:
            _fail(f"{where}:", f"names case {c.name!r} twice")
        seen.add(c.name)
    return cases
