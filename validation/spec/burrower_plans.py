"""The DEM burrower's plans as data: validation/plans/burrower/*.json, read and checked whole (an unknown key, a
wrong type or a value out of range is refused with one line naming the file, the case, the field and what is
allowed), each case checked as the run it makes (BurrowerScene.validate) before anything runs.

A plan: {"description", "cases": [case, ...]}.  A case (units in the names):

    name        the archive folder's name
    design      a design of rft_model.designs (default 45-FJ)
    stroke_mm   the actuator's stroke; cycles: how many
    foot        folding | locked-open | locked-closed
    seeds       how many of the pour seeds (spec.plans.SEEDS)
    bed         "burrower" (spec.burrower.burrower_bed at grain_d_mm) or "tiny" (TINY_BURROWER_BED)
    grain_d_mm  the bed's grain (bed "burrower")
    zone        {"grain_d_mm", "margin_mm"}: a graded bed, finer grains in a zone around both pairs' reach
    scene_overrides  any of period_s, centroid_depth_mm, body_length_mm, steps_per_exchange, split_width_rel,
                     hinge_damping_Nms, omega_cap_rad_s, fold, settle_time_s, checkpoints_per_half_stroke
                     (the run's checkpoint schedule, part of its identity: every run restarts at the end of
                     each of a half-stroke's that many equal legs; default 1, at most the half-stroke's
                     exchanges; docs/burrower.md)
    note        free text
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, replace
from pathlib import Path

from validation.paths import PLAN_DIR
from validation.spec.burrower import FOOTS, TINY_BURROWER, TINY_BURROWER_BED, BurrowerScene, burrower_bed
from validation.spec.dem import BedSpec
from validation.spec.plan_fields import _fail, _int, _keys, _number, _required, _text, case_head, unique_names
from validation.spec.plans import SEEDS

_PLAN_KEYS = {"description", "cases"}
_CASE_KEYS = {"name", "design", "stroke_mm", "cycles", "foot", "seeds", "bed", "grain_d_mm", "zone",
              "scene_overrides", "note"}
_ZONE_KEYS = {"grain_d_mm", "margin_mm"}
#: key -> (BurrowerScene field, factor to SI, lo, hi in the plan's units), or a choice
_OVERRIDES = {"period_s": ("period_s", 1.0, 0.05, 100.0), "centroid_depth_mm": ("centroid_depth_m", 1e-3, 5.0, 500.0),
              "body_length_mm": ("body_length_m", 1e-3, 20.0, 1000.0),
              "steps_per_exchange": ("steps_per_exchange", None, 1, 1000),
              "checkpoints_per_half_stroke": ("checkpoints_per_half_stroke", None, 1, 1000),
              "split_width_rel": ("split_width_rel", 1.0, 0.0, 1.0),
              "hinge_damping_Nms": ("hinge_damping_Nms", 1.0, 1e-6, 1.0),
              "omega_cap_rad_s": ("omega_cap_rad_s", 1.0, 0.01, 100.0),
              "settle_time_s": ("settle_time_s", 1.0, 0.0, 2.0),
              "fold": ("fold", ("open-slot", "closed"), None, None)}


@dataclass(frozen=True)
class BurrowerCase:
    """One case of a burrower plan: a scene on a bed, run for several pour seeds."""
    name: str
    scene: BurrowerScene
    bed: BedSpec
    seeds: tuple = SEEDS[:1]
    note: str = ""
    zone: dict = field(default_factory=dict)

    def bed_for(self, seed: int) -> BedSpec:
        return replace(self.bed, seed=seed)

    def as_dict(self) -> dict:
        return {"name": self.name, "design": self.scene.design_name, "stroke_mm": self.scene.stroke_m * 1e3,
                "foot": self.scene.foot, "cycles": self.scene.n_cycles, "note": self.note, "zone": dict(self.zone),
                "scene": self.scene.as_dict(), "bed": {k: v for k, v in self.bed.as_dict().items() if k != "seed"}}


def zoned_bed(scene: BurrowerScene, bed: BedSpec, zone_grain_d_m: float, margin_m: float) -> BedSpec:
    """bed with grains of zone_grain_d_m (in.zone) around both pairs' reach: x from the rear foot's tail less
    its back reach to the front hinge's forward reach, |y| to the open tips, from below the feet's bottom edges
    up, each grown by margin_m."""
    f = scene.foot_design
    x_front, x_rear = scene.hinge_starts_m(bed)
    back, fwd = scene.reach_m()
    z_lo = max(0.0, bed.estimated_depth_m() - scene.foot_top_depth_m() - f.h_m - margin_m)
    return replace(bed, zone_grain_d_m=zone_grain_d_m, zone_x_lo_m=round(x_rear - f.l_m - back - margin_m, 9),
                   zone_x_hi_m=round(x_front + fwd + margin_m, 9),
                   zone_y_half_m=round(min(scene.half_span_m + margin_m, 0.5 * bed.box_y_m), 9),
                   zone_z_lo_m=round(z_lo, 9))


def _case(where: str, d: dict) -> BurrowerCase:
    name, where = case_head(where, d, _CASE_KEYS, ("name", "stroke_mm", "cycles", "foot", "bed"))
    changes = {}
    for key, v in _keys(f"{where}.scene_overrides", d.get("scene_overrides", {}), _OVERRIDES).items():
        fld, factor, lo, hi = _OVERRIDES[key]
        w = f"{where}.scene_overrides.{key}"
        if isinstance(factor, tuple):
            changes[fld] = _text(w, v, factor)
        elif factor is None:
            changes[fld] = _int(w, v, lo, hi)
        else:
            changes[fld] = _number(w, v, lo, hi) * factor
    kind = _text(f"{where}.bed", d["bed"], ("burrower", "tiny"))
    # a tiny case starts from the tiny burrower (its period, depth, body and settling: their one definition)
    scene = replace(TINY_BURROWER if kind == "tiny" else BurrowerScene(),
                    design_name=_text(f"{where}.design", d.get("design", "45-FJ")),
                    stroke_m=_number(f"{where}.stroke_mm", d["stroke_mm"], 1.0, 200.0, " mm") / 1000.0,
                    n_cycles=_int(f"{where}.cycles", d["cycles"], 1, 20),
                    foot=_text(f"{where}.foot", d["foot"], FOOTS), **changes)
    zone = {}
    if kind == "tiny":
        for key in ("grain_d_mm", "zone"):
            if key in d:
                _fail(where, f"takes {key!r} from the tiny bed (bed 'tiny' has its own grains)")
        bed = TINY_BURROWER_BED
    else:
        if "grain_d_mm" not in d:
            _fail(where, "needs 'grain_d_mm' (bed 'burrower')")
        grain = _number(f"{where}.grain_d_mm", d["grain_d_mm"], 1.0, 10.0, " mm") / 1000.0
        bed = burrower_bed(scene, grain)
        if "zone" in d:
            z = _keys(f"{where}.zone", d["zone"], _ZONE_KEYS)
            _required(f"{where}.zone", z, sorted(_ZONE_KEYS))
            zg = _number(f"{where}.zone.grain_d_mm", z["grain_d_mm"], 0.5, grain * 1e3, " mm") / 1000.0
            zm = _number(f"{where}.zone.margin_mm", z["margin_mm"], 0.0, 100.0, " mm") / 1000.0
            zone = {"grain_d_mm": zg * 1e3, "margin_mm": zm * 1e3}
            if zg < grain:
                bed = zoned_bed(scene, bed, zg, zm)
    seeds = _int(f"{where}.seeds", d.get("seeds", 1), 1, len(SEEDS))
    note = _text(f"{where}.note", d.get("note", ""))
    try:
        scene.validate(bed)
    except ValueError as exc:
        _fail(where, f"makes a run that cannot be built: {exc}")
    return BurrowerCase(name, scene, bed, SEEDS[:seeds], note, zone)


def load_plan(path: Path) -> tuple[str, list[BurrowerCase]]:
    """(description, cases) of a burrower plan file, checked whole."""
    path = Path(path)
    where = path.name
    try:
        d = json.loads(path.read_text())
    except OSError as exc:
        _fail(where, f"cannot be read ({exc.strerror})")
    except ValueError as exc:
        _fail(where, f"is not valid JSON ({exc})")
    _keys(where, d, _PLAN_KEYS)
    if not isinstance(d.get("description"), str) or not d["description"].strip():
        _fail(where, "needs a 'description' (a non-empty string)")
    cases = d.get("cases")
    if not isinstance(cases, list) or not cases:
        _fail(where, "needs 'cases': a non-empty list")
    out = [_case(f"{where} cases[{i}]", c) for i, c in enumerate(cases)]
    unique_names(where, [c.name for c in out])
    return d["description"], out


#: The burrower's plans: validation/plans/burrower/<name>.json (a folder of their own: the foot plans'
#: loader reads every plan file of validation/plans/)
BURROWER_PLAN_DIR = PLAN_DIR / "burrower"


def plan_names() -> list[str]:
    return sorted(p.stem for p in BURROWER_PLAN_DIR.glob("*.json"))


def plan_path(name: str) -> Path:
    """validation/plans/burrower/<name>.json for a plan name, or a path to a plan file (ending .json)."""
    if isinstance(name, str) and name.endswith(".json"):
        return Path(name)
    if name not in plan_names():
        raise ValueError(f"--plan must be one of {', '.join(plan_names())} or a .json plan file, got {name!r}")
    return BURROWER_PLAN_DIR / f"{name}.json"


def cost_scale(case: BurrowerCase) -> dict:
    """What a run's cost scales with: spheres, DEM steps (settling and drive) and their product."""
    s, bed = case.scene, case.bed
    n = bed.n_spheres
    if bed.graded:
        zone_vol = (bed.zone_x_hi_m - bed.zone_x_lo_m) * 2 * bed.zone_y_half_m * \
            max(0.0, bed.estimated_depth_m() - bed.zone_z_lo_m)
        n_zone_coarse = zone_vol * 0.58 / (math.pi / 6 * bed.grain_d_m ** 3)
        n = int(n - n_zone_coarse + n_zone_coarse * (bed.grain_d_m / bed.zone_grain_d_m) ** 3)
    steps = math.ceil(2 * s.n_cycles * s.stroke_m / (s.drive_speed_m_s * bed.dt_s) + s.settle_time_s / bed.dt_s)
    return {"n_spheres_est": n, "steps": steps, "particle_steps": n * steps, "dt_s": bed.dt_s}
