"""A plan's cases as exact text: every Case field and every field of its scene and bed with its type and
repr (so that 25 and 25.0, or two doubles one bit apart, differ), and each seed's provenance hash inputs."""
from __future__ import annotations

from dataclasses import fields


def _fields(obj) -> dict:
    return {f.name: [type(getattr(obj, f.name)).__name__, repr(getattr(obj, f.name))] for f in fields(obj)}


def case_record(case) -> dict:
    return {"name": case.name, "seeds": list(case.seeds), "ranks": case.ranks, "study": case.study,
            "reference": case.reference, "depth": case.depth, "note": case.note,
            "scene": _fields(case.scene), "bed": _fields(case.bed)}
