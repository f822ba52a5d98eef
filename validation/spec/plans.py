"""The DEM runs to archive, as data: each plan is a JSON file of validation/plans/ (its cases in mm, grain
diameters, depths, seeds and overrides), read by one loader that checks it whole and builds the Case objects;
the helpers here (buried_bed, reference_scene) turn a case's recipe into the bed and foot specs.  The DEM
check's legs are computed from the calibration (predicted_motion); its fixed settings are its plan's."""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, replace

from rft_model.dem_law import CalibrationMissing, law_sets, load_calibration
from rft_model.designs import DEM_BED, design
from rft_model.locomotion import burrow, pair_motion
from rft_model.references import paper_period_s
from rft_model.references import value as ref_value
from validation.paths import PLAN_DIR, SCENE_DIR
from validation.spec.dem import (
    DRIVES,
    FOLDS,
    HINGES,
    MAX_LEGS,
    PACKING_ESTIMATE,
    TINY_BED,
    BedSpec,
    FootScene,
    dem_specs,
)
from validation.spec.plan_fields import (
    _bool,
    _fail,
    _int,
    _keys,
    _m,
    _number,
    _overrides,
    _required,
    _text,
    case_head,
    unique_names,
)
from validation.spec.scenes import load_scene

#: Primes for the pours (in.bed's insertion seed: a prime > 10000, none of the deck's own template seeds).
SEEDS = (15485863, 49979687, 67867979, 86028121, 104395301, 122949829)

#: Foot centroid depth of the single-foot experiments (Sec. 3.1).
EXPERIMENT_CENTROID_DEPTH_M = ref_value("single_foot_depth_mm")

#: Where a case's foot is: top edges level with the surface, or at the experiments' depth (_top_depth).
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

    ``study``: "reference", "gap" (theta_min against the gap-to-grain ratio), "fold" (theta_min against the
    margin-to-grain ratio with the fold closed, beside its open-slot control), "sensitivity" (the closed fold's
    facts against the hinge's damping and rate cap and the grain-foot friction), "domain" (the closed fold's facts
    against the bed's floor depth and its side and end clearances), "grain" (resolution), "cost"
    (each cost-cutting effect against the full bed), "ladder" (the cost ladder's settings), "calibration" (the
    reversal physics the calibrated law is fitted to), "check" (the calibrated law's DEM check) or "tiny" (the
    test configuration)."""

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
    box_z = max(base.box_z_m, n * math.pi / 6 * grain_d_m ** 3 / (POUR_FILL * base.box_x_m * base.box_y_m))
    changes.setdefault("dt_fraction", REFERENCE_DT_FRACTION)
    return replace(base, n_spheres=n, box_z_m=round(box_z, 3), **changes)


#: The solid fraction of the box a pour is given at most (in.bed's insert/pack fails near 28 %; choice of this
#: project): the box is made taller when the spheres need it.
POUR_FILL = 0.20


def floor_bed(bed: BedSpec, floor_m: float, top_depth_m: float, foot_h_m: float) -> BedSpec:
    """``bed`` with as many spheres as fill its footprint deep enough (at PACKING_ESTIMATE) to leave ``floor_m``
    of bed under the bottom edge of a foot whose top edges are ``top_depth_m`` below the surface, the box made
    taller for the pour where they need it (a plan's bed_overrides.floor_mm; the settled depth is measured)."""
    v = math.pi / 6 * bed.grain_d_m ** 3
    depth = top_depth_m + foot_h_m + floor_m
    n = math.ceil(depth * bed.box_x_m * bed.box_y_m * PACKING_ESTIMATE / v / 100) * 100
    box_z = max(bed.box_z_m, n * v / (POUR_FILL * bed.box_x_m * bed.box_y_m))
    return replace(bed, n_spheres=n, box_z_m=round(box_z, 3))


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


def graded_bed(bed: BedSpec, scene: FootScene, zone_grain_d_m: float, margin_m: float,
               theta_zone_deg: float | None = None) -> BedSpec:
    """``bed`` with grains of ``zone_grain_d_m`` in a zone around the volume ``scene``'s foot sweeps over its
    whole path, as wide as the foot open at ``theta_zone_deg`` (None: theta_max), grown by ``margin_m``, from
    margin_m below the foot's bottom (the bed's estimated depth) up; the same bed when the zone's grain is the
    bed's own."""
    if zone_grain_d_m >= bed.grain_d_m:
        return bed
    foot = scene.foot
    x_h0 = scene.hinge_start_x_m(bed)
    lo, hi = scene.excursion_m
    theta = foot.theta_max_rad if theta_zone_deg is None else math.radians(theta_zone_deg)
    half_y = 0.5 * foot.w_c_m + scene.gap + foot.l_m * math.sin(theta) + foot.t_m + margin_m
    z_lo = max(0.0, bed.estimated_depth_m() - scene.foot_top_depth_m - foot.h_m - margin_m)
    return replace(bed, zone_grain_d_m=zone_grain_d_m, zone_x_lo_m=round(x_h0 + lo - foot.l_m - margin_m, 9),
                   zone_x_hi_m=round(x_h0 + hi + margin_m, 9), zone_y_half_m=round(half_y, 9),
                   zone_z_lo_m=round(z_lo, 9))


# ---- the plans as data: validation/plans/*.json, read and checked whole by one loader -------------------

#: The studies a case may belong to (Case says what each is); validation/plans/README.md describes the keys.
STUDIES = ("reference", "gap", "fold", "sensitivity", "domain", "cost", "grain", "ladder", "calibration", "check",
           "tiny")
#: The bed recipes of a case: buried_bed at its grain, the paper's box ("2 mm" read as the radius), the tiny bed.
BEDS = ("buried", "paper-reading", "tiny")
_CASE_KEYS = {"name", "study", "reference", "design", "drive", "depth", "bed", "grain_d_mm", "gap_mm",
              "active_zone", "legs_mm", "seeds", "ranks", "scene_overrides", "bed_overrides", "scene_file",
              "overrides_why", "note", "zone"}
#: A graded bed's zone (graded_bed): its grain, the angle the foot is open at for its width, its margin.
_ZONE_KEYS = {"grain_d_mm": (0.5, 10.0, " mm"), "open_deg": (0.0, 90.0, " deg"), "margin_mm": (0.0, 50.0, " mm")}
#: A scene override: its key in the plan, the FootScene field, its kind and range (in the plan's units).
_SCENE_OVERRIDES = {"stroke_mm": ("stroke_m", "mm", 1.0, 1000.0), "speed_mm_s": ("speed_m_s", "mm", 0.1, 500.0),
                    "theta_start_deg": ("theta_start_deg", "number", 0.0, 90.0),
                    "hinge": ("hinge", "choice", HINGES, None), "steps_per_call": ("steps_per_call", "int", 1, 1000),
                    "hinge_locked": ("hinge_locked", "bool", None, None),
                    "fold": ("fold", "choice", FOLDS, None),
                    "hinge_damping_Nms": ("hinge_damping_Nms", "number", 1e-6, 1.0),
                    "omega_cap_rad_s": ("omega_cap_rad_s", "number", 0.01, 100.0),
                    "vtk_every_mm": ("vtk_every_m", "mm", 0.25, 100.0),
                    # in grain diameters of the bed's (largest) grain: FootScene.active_wall_strip_m, set in _case
                    "active_wall_strip_grains": ("active_wall_strip_grains", "number", 1.0, 10.0)}
#: A bed override; a cut box keeps the bed's depth, so its sphere count follows the footprint.
_BED_OVERRIDES = {"dt_fraction": ("dt_fraction", "number", 0.01, DEM_BED.max_time_step_fraction_of_rayleigh),
                  "friction_foot": ("friction_foot", "number", 0.0, 2.0),
                  "box_x_mm": ("box_x_m", "mm", 20.0, 1000.0), "box_y_mm": ("box_y_m", "mm", 20.0, 1000.0),
                  "floor_mm": ("floor_m", "mm", 4.0, 200.0)}
_PLAN_KEYS = {"description", "cases", "include", "study_order", "build_first", "build_first_why", "motion",
              "also_summarised", "also_summarised_why"}
_MOTION_KEYS = ("design", "stroke_mm", "cycles", "pair", "leg_round_digits")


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
    name, where = case_head(where, d, _CASE_KEYS,
                            ("name", "study", "depth") + (() if "scene_file" in d else ("design", "drive", "bed")))
    study = _text(f"{where}.study", d["study"], STUDIES)
    depth = _text(f"{where}.depth", d["depth"], DEPTHS)
    seeds = _int(f"{where}.seeds", d.get("seeds", 1), 1, len(SEEDS))
    ranks = _int(f"{where}.ranks", d.get("ranks", 1), 1, 64)
    reference = _bool(f"{where}.reference", d.get("reference", False))
    note = _text(f"{where}.note", d.get("note", ""))
    changes = _overrides(f"{where}.scene_overrides", d.get("scene_overrides", {}), _SCENE_OVERRIDES)
    strip_grains = changes.pop("active_wall_strip_grains", None)
    bed_changes = _overrides(f"{where}.bed_overrides", d.get("bed_overrides", {}), _BED_OVERRIDES)
    if "scene_file" in d:
        for key in ("design", "drive", "bed", "grain_d_mm", "gap_mm", "active_zone", "legs_mm"):
            if key in d:
                _fail(where, f"takes {key!r} from its scene_file; set a difference in scene_overrides")
        if "floor_m" in bed_changes:
            _fail(f"{where}.bed_overrides.floor_mm", "needs a bed recipe (bed), not a scene_file's bed")
        if changes and not _text(f"{where}.overrides_why", d.get("overrides_why", "")):
            _fail(where, "needs 'overrides_why': why it differs from its scene_file")
        try:
            sc, bed = shipped_dem_scene(_text(f"{where}.scene_file", d["scene_file"]))
        except ValueError as e:
            _fail(f"{where}.scene_file", str(e))
        sc, bed = replace(sc, **changes), replace(bed, **bed_changes)
        if strip_grains is not None:
            sc = replace(sc, active_wall_strip_m=strip_grains * bed.grain_d_m)
        try:
            sc.validate(bed)
        except ValueError as e:
            _fail(where, f"does not make a DEM run: {e}")
        return Case(name, sc, bed, depth, study, reference=reference, seeds=SEEDS[:seeds], ranks=ranks, note=note)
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
    if strip_grains is not None:
        changes["active_wall_strip_m"] = strip_grains * grain_d_m
    floor = bed_changes.pop("floor_m", None)
    if {"box_x_m", "box_y_m"} & set(bed_changes):
        x, y = bed_changes.get("box_x_m", bed.box_x_m), bed_changes.get("box_y_m", bed.box_y_m)
        bed_changes["n_spheres"] = int(round(bed.n_spheres * x * y / (bed.box_x_m * bed.box_y_m), -2))
    bed = replace(bed, **bed_changes)
    design_name = _text(f"{where}.design", d["design"])
    try:
        foot_h_m = design(design_name).h_m
    except ValueError as e:
        _fail(f"{where}.design", str(e))
    if floor is not None:
        bed = floor_bed(bed, floor, _top_depth(depth, foot_h_m), foot_h_m)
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
    if "zone" in d:
        z = _keys(f"{where}.zone", d["zone"], _ZONE_KEYS)
        _required(f"{where}.zone", z, ("grain_d_mm", "margin_mm"))
        v = {k: _number(f"{where}.zone.{k}", z[k], *_ZONE_KEYS[k]) for k in z}
        bed = graded_bed(bed, sc, _m(v["grain_d_mm"]), _m(v["margin_mm"]), v.get("open_deg"))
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
    """A plan's "motion" (the check's predicted pair motion), checked: design, stroke_mm, cycles, pair and
    leg_round_digits."""
    if "motion" not in data:
        return None
    m = _keys(f"{where}: motion", data["motion"], _MOTION_KEYS)
    missing = sorted(set(_MOTION_KEYS) - set(m))
    if missing:
        _fail(f"{where}: motion", f"needs {missing[0]!r}")
    w = f"{where}: motion."
    return {"design": _text(w + "design", m["design"]), "stroke_mm": _number(w + "stroke_mm", m["stroke_mm"], 1.0, 500.0, " mm"),
            "cycles": _int(w + "cycles", m["cycles"], 1, 20), "pair": _text(w + "pair", m["pair"], ("front", "rear")),
            "leg_round_digits": _int(w + "leg_round_digits", m["leg_round_digits"], 3, 9)}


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
    unique_names(f"{where}:", [c.name for c in cases])
    return cases


def plan(which: str = "all") -> list[Case]:
    """The cases of plan ``which`` (validation/plans/<which>.json: "all", "reference", "studies",
    "calibration", "check" or "tiny"), in the order they should be built."""
    return load_plan(which)


def summary_cases() -> list[Case]:
    """The cases the archive's summary and status cover: the all plan's, then those of the plans its
    'also_summarised' names (archived and reported, but built only when asked for by name: their cost)."""
    where, data = _read("all")
    names = data.get("also_summarised", [])
    if not isinstance(names, list):
        _fail(f"{where}: also_summarised", f"must be a list of plan names, got {names!r}")
    cases = plan("all")
    for k, n in enumerate(names):
        have = {c.name for c in cases}
        cases += [c for c in plan(_text(f"{where}: also_summarised[{k}]", n, plan_names())) if c.name not in have]
    return cases


def reference_cases() -> dict[str, Case]:
    """The reference case of each design: the one case of the summarised plans (summary_cases) whose plan flags
    it ``"reference": true``.  The flag is the one place that says which case is the reference, so a rebuilt
    reference takes over by an edit of the plan files alone; ValueError when a design has two."""
    out: dict[str, Case] = {}
    for c in summary_cases():
        if not c.reference:
            continue
        d = c.scene.design_name
        if d in out:
            raise ValueError(f"validation/plans flag two reference cases of {d}: {out[d].name} and {c.name}; "
                             "flag one per design")
        out[d] = c
    return out


def reference_case(design_name: str) -> Case:
    """The reference case of ``design_name`` (reference_cases); ValueError naming the designs that have one."""
    refs = reference_cases()
    if design_name not in refs:
        raise ValueError(f"no case of validation/plans is flagged the reference of {design_name}; designs with "
                         f"one: {', '.join(sorted(refs)) or 'none'}")
    return refs[design_name]


def _build_first() -> tuple[tuple[str, int], ...]:
    """The all plan's build_first: (name prefix, seed index) pairs a partial build (a session's worth) does
    first, so that it holds the reference pair and the gap study's extremes before the further seeds."""
    where, data = _read("all")
    rows = data.get("build_first", [])
    if not isinstance(rows, list) or not all(isinstance(r, list) and len(r) == 2 for r in rows):
        _fail(f"{where}: build_first", f"must be a list of [name prefix, seed index] pairs, got {rows!r}")
    return tuple((_text(f"{where}: build_first[{k}][0]", p), _int(f"{where}: build_first[{k}][1]", i, 0, len(SEEDS) - 1))
                 for k, (p, i) in enumerate(rows))


def plan_runs(cases: list[Case]) -> list[tuple[Case, int]]:
    """(case, seed) pairs: first those the all plan's build_first names, then seed-major within each study so
    that partial builds cover every case early."""
    first = []
    for prefix, i in _build_first():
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


# ---- the DEM check of the calibrated law: the legs the calibrated model predicts, its settings its plan's

def _check_settings() -> tuple[dict, dict]:
    where, data = _read("check")
    cases = data.get("cases")
    if not isinstance(cases, list) or len(cases) != 1 or not isinstance(cases[0], dict):
        _fail(f"{where}: cases", "must hold the one case of the check")
    motion = _motion(where, data)
    if motion is None:
        _fail(f"{where}:", "needs the check's 'motion'")
    return motion, cases[0]


_CHECK_MOTION, _CHECK_CASE = _check_settings()
CHECK_DESIGN = _CHECK_MOTION["design"]
CHECK_STROKE_MM = _CHECK_MOTION["stroke_mm"]
CHECK_CYCLES = _CHECK_MOTION["cycles"]
CHECK_PAIR = _CHECK_MOTION["pair"]
CHECK_SEEDS, CHECK_CASE = _CHECK_CASE.get("seeds", 1), _CHECK_CASE.get("name", "")


def predicted_motion(calibration: dict | None = None, motion: dict | None = None) -> dict:
    """rft_model's pair_motion of the check (its plan's motion) with the central calibrated law, legs rounded
    to the plan's leg_round_digits (so that the plan is reproducible to the digit whatever the platform's last
    bits)."""
    mo = motion or _CHECK_MOTION
    cal = calibration if calibration is not None else load_calibration()
    d = design(mo["design"])
    central, _ = law_sets(cal, d)
    r = burrow(d, mo["stroke_mm"] * 1e-3, paper_period_s(mo["stroke_mm"]), law=central)
    m = pair_motion(r, mo["pair"], mo["cycles"])
    m["legs_m"] = [round(x, mo["leg_round_digits"]) for x in m["legs_m"]]
    m["theta_start_deg"] = round(m["theta_start_deg"], 6)
    m["calibration_archive_digest"] = cal["archive_digest"]
    return m


def check_cases(calibration: dict | None = None) -> list[Case]:
    """The check's case (a list of one) with the legs ``calibration`` (default: the archived one) predicts;
    ValueError in one line when the calibration is not fitted yet."""
    return load_plan("check", calibration)
