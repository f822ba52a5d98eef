"""A plan's cases as exact text: every Case field and every field of its scene and bed with its type and
repr (so that 25 and 25.0, or two doubles one bit apart, differ), and each seed's provenance hash inputs."""
from __future__ import annotations

from dataclasses import fields


#: Fields added after the snapshot was written (the closed fold, the graded bed, the active zone's wall strip):
#: left out where they hold their default, so that an open-slot case on an ungraded bed is still stated field
#: for field as it was.
ADDED_LATER = {"fold": "open-slot", "fold_clearance_m": 0.5e-3, "zone_grain_d_m": 0.0, "zone_x_lo_m": 0.0,
               "zone_x_hi_m": 0.0, "zone_y_half_m": 0.0, "zone_z_lo_m": 0.0, "active_wall_strip_m": 0.0}


def _fields(obj) -> dict:
    return {f.name: [type(getattr(obj, f.name)).__name__, repr(getattr(obj, f.name))] for f in fields(obj)
            if not (f.name in ADDED_LATER and getattr(obj, f.name) == ADDED_LATER[f.name])}


def case_record(case) -> dict:
    return {"name": case.name, "seeds": list(case.seeds), "ranks": case.ranks, "study": case.study,
            "reference": case.reference, "depth": case.depth, "note": case.note,
            "scene": _fields(case.scene), "bed": _fields(case.bed)}
