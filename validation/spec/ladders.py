"""The cost ladders' settings as data: validation/plans/ladders/<ladder>.json, read and checked whole
(validation.studies.cost builds the ladders from them, validation.analysis.pareto reads their published facts)."""
from __future__ import annotations

import json

from validation.paths import PLAN_DIR
from validation.spec.plans import STUDIES, _fail, _int, _keys, _number, _text

#: The keys of each cost ladder's settings (validation/plans/ladders/<ladder>.json) and what each must be.
_LADDER_KEYS = {
    "reversal": {"description": "text", "finest_dem_design": "text", "finest_dem_why": "text", "dem_studies": "studies",
                 "published_facts": "facts", "grid_step_mm": "step_mm", "hinge_stability_scatter_factor": "factor",
                 "hinge_stability_why": "text"},
    "burrow-30mm": {"description": "text", "design": "text", "stroke_mm": "stroke_mm", "period_reference": "text",
                    "n_cycles": "cycles", "published": "text", "fmu_steps_per_period": "steps",
                    "coupled_scenes": "names", "coupled_scenes_why": "text"},
}


def load_ladder(name: str) -> dict:
    """The settings of cost ladder ``name`` (validation/plans/ladders/<name>.json), checked whole: every key
    present, none unknown, each of its kind; ValueError naming the file, the field and what is allowed."""
    if name not in _LADDER_KEYS:
        raise ValueError(f"ladder must be one of {', '.join(_LADDER_KEYS)}, got {name!r}")
    where = f"validation/plans/ladders/{name}.json"
    try:
        data = json.loads((PLAN_DIR / "ladders" / f"{name}.json").read_text())
    except (OSError, json.JSONDecodeError) as e:
        raise ValueError(f"{where} cannot be read as JSON: {e}") from None
    table = _LADDER_KEYS[name]
    _keys(where + ":", data, table)
    out = {}
    for key, kind in table.items():
        w = f"{where}: {key}"
        if key not in data:
            _fail(w, "is missing")
        v = data[key]
        if kind == "text":
            out[key] = _text(w, v)
        elif kind == "step_mm":
            out[key] = _number(w, v, 0.01, 10.0, " mm")
        elif kind == "stroke_mm":
            out[key] = _number(w, v, 1.0, 500.0, " mm")
        elif kind == "factor":
            out[key] = _number(w, v, 0.1, 100.0)
        elif kind == "cycles":
            out[key] = _int(w, v, 1, 100)
        elif kind == "facts":
            out[key] = tuple((_text(w, f), _text(f"{w}.{f}", rid)) for f, rid in _keys(w, v, v).items())
        else:
            if not isinstance(v, list) or not v:
                _fail(w, f"must be a non-empty list, got {v!r}")
            item = {"studies": lambda k, x: _text(f"{w}[{k}]", x, STUDIES), "names": lambda k, x: _text(f"{w}[{k}]", x),
                    "steps": lambda k, x: _int(f"{w}[{k}]", x, 1, 100_000)}[kind]
            out[key] = tuple(item(k, x) for k, x in enumerate(v))
    return out
