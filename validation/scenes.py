"""Scenes: what to run, at which fidelities, with which effects.  A scene is a JSON file (data, never
code); it is checked whole before anything runs, and nothing in it reaches a shell or a LIGGGHTS command
as text: names are looked up in fixed tables and numbers are range-checked.

Only the effects a scene calls for are simulated: force mobilisation is off unless ``effects`` asks for
it, VTK dumps are written only on request, and a fidelity runs only if it is listed.
"""
from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

from rft_model.designs import DESIGNS
from rft_model.references import BURROWER_RUNS, paper_period_s, value

SCENE_DIR = Path(__file__).resolve().parent / "scenes"
KINDS = ("foot-drag", "burrow")
DRAGS = ("opening", "closing", "reversal")
FIDELITIES = {"foot-drag": ("rft", "dem"), "burrow": ("rft", "fmu")}
DEM_BEDS = ("tiny", "paper", "paper-reading")
DEM_HINGES = ("deck", "library-overdamped", "library-inertial")
WAVEFORMS = ("triangle", "sine")
_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")

_COMMON = {"name", "kind", "design", "fidelities", "effects", "description", "heavy"}
_KEYS = {
    "foot-drag": _COMMON | {"drag", "stroke_mm", "speed_mm_s", "depth_mm", "dem"},
    "burrow": _COMMON | {"stroke_mm", "period_s", "n_cycles", "waveform"},
}
_EFFECTS = {"mobilisation_mm", "vtk_every_mm"}
_DEM_KEYS = {"bed", "hinge", "ranks", "timeout_s", "theta_start_deg"}


class SceneError(ValueError):
    """A scene that cannot run; the message names the field and what is allowed."""


def _num(where: str, v, lo: float, hi: float, unit: str = "", lo_open=False) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
            or not ((v > lo if lo_open else v >= lo) and v <= hi):
        raise SceneError(f"{where} must be a number in {'(' if lo_open else '['}{lo:g}, {hi:g}]{unit}, got {v!r}")
    return float(v)


def _choice(where: str, v, allowed) -> str:
    if v not in allowed:
        raise SceneError(f"{where} must be one of {', '.join(allowed)}, got {v!r}")
    return v


def _keys(where: str, d, allowed):
    if not isinstance(d, dict):
        raise SceneError(f"{where} must be a JSON object")
    extra = sorted(set(d) - set(allowed))
    if extra:
        raise SceneError(f"{where} has unknown key {extra[0]!r}; allowed: {', '.join(sorted(allowed))}")


@dataclass(frozen=True)
class Scene:
    name: str
    kind: str
    design: str
    fidelities: tuple
    drag: str = "reversal"
    stroke_mm: float = 100.0
    speed_mm_s: float = 20.0
    depth_mm: float | None = None      # foot-drag: centroid depth; None = top edges level with the surface
    period_s: float = value("period_45FJ_100mm_s")
    n_cycles: int = 8
    waveform: str = "triangle"
    mobilisation_mm: float = 0.0
    vtk_every_mm: float = 0.0
    dem: dict = field(default_factory=dict)
    heavy: bool = False
    description: str = ""


def parse_scene(data) -> Scene:
    """A checked Scene from a decoded JSON object (SceneError names the first thing wrong)."""
    if not isinstance(data, dict):
        raise SceneError("a scene must be a JSON object")
    kind = _choice("kind", data.get("kind"), KINDS)
    _keys("scene", data, _KEYS[kind])
    name = data.get("name")
    if not isinstance(name, str) or not _NAME.match(name):
        raise SceneError("name must be 1-64 letters, digits, '.', '_' or '-', starting with a letter or digit, "
                         f"got {name!r}")
    design = _choice("design", data.get("design", "45-FJ"), tuple(DESIGNS))
    fids = data.get("fidelities", list(FIDELITIES[kind]))
    if not isinstance(fids, list) or not fids:
        raise SceneError(f"fidelities must be a non-empty list drawn from {', '.join(FIDELITIES[kind])}")
    for f in fids:
        _choice("fidelities[]", f, FIDELITIES[kind])
    eff = data.get("effects", {})
    _keys("effects", eff, _EFFECTS)
    kw = {"name": name, "kind": kind, "design": design, "fidelities": tuple(dict.fromkeys(fids)),
          "mobilisation_mm": _num("effects.mobilisation_mm", eff.get("mobilisation_mm", 0.0), 0.0, 50.0, " mm"),
          "vtk_every_mm": _num("effects.vtk_every_mm", eff.get("vtk_every_mm", 0.0), 0.0, 100.0, " mm"),
          "heavy": bool(data.get("heavy", False)), "description": str(data.get("description", ""))[:500]}
    if kind == "foot-drag":
        kw["drag"] = _choice("drag", data.get("drag", "reversal"), DRAGS)
        kw["stroke_mm"] = _num("stroke_mm", data.get("stroke_mm", 100.0), 0.0, 150.0, " mm", lo_open=True)
        kw["speed_mm_s"] = _num("speed_mm_s", data.get("speed_mm_s", 20.0), 0.1, 500.0, " mm/s")
        h_mm = DESIGNS[design].h_m * 1e3
        if "depth_mm" in data:
            kw["depth_mm"] = _num("depth_mm", data["depth_mm"], h_mm / 2, 500.0,
                                  f" mm (centroid depth; {h_mm / 2:g} mm puts the top edges at the surface)")
        dem = data.get("dem", {})
        _keys("dem", dem, _DEM_KEYS)
        checked = {"bed": _choice("dem.bed", dem.get("bed", "tiny"), DEM_BEDS),
                   "hinge": _choice("dem.hinge", dem.get("hinge", "deck"), DEM_HINGES),
                   "ranks": int(_num("dem.ranks", dem.get("ranks", 1), 1, 2)),
                   "timeout_s": _num("dem.timeout_s", dem.get("timeout_s", 600.0), 1.0, 86400.0, " s")}
        if "theta_start_deg" in dem:
            checked["theta_start_deg"] = _num("dem.theta_start_deg", dem["theta_start_deg"], 0.0, 89.9, " deg")
        kw["dem"] = checked
    else:
        kw["stroke_mm"] = _num("stroke_mm", data.get("stroke_mm", 100.0), 0.0, 1000.0, " mm", lo_open=True)
        # default period: the paper's at that stroke (Sec. 4.3), else the 100 mm run's
        paper_T = paper_period_s(kw["stroke_mm"]) if kw["stroke_mm"] in BURROWER_RUNS else value("period_45FJ_100mm_s")
        kw["period_s"] = _num("period_s", data.get("period_s", paper_T), 1e-3, 1e5, " s")
        n = data.get("n_cycles", 8)
        if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= 10_000:
            raise SceneError(f"n_cycles must be an integer in [1, 10000], got {n!r}")
        kw["n_cycles"] = n
        kw["waveform"] = _choice("waveform", data.get("waveform", "triangle"), WAVEFORMS)
    return Scene(**kw)


def load_scene(path) -> Scene:
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as e:
        raise SceneError(f"cannot read scene {str(path)!r}: {e.strerror}") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as e:
        raise SceneError(f"scene {path.name} is not valid JSON: {e.msg} at line {e.lineno}") from None
    try:
        return parse_scene(data)
    except SceneError as e:
        raise SceneError(f"scene {path.name}: {e}") from None


def default_scenes(heavy: bool = False) -> list[Scene]:
    """The scenes shipped in validation/scenes/ (heavy ones, paper-scale DEM, only when asked)."""
    scenes = [load_scene(p) for p in sorted(SCENE_DIR.glob("*.json"))]
    return [s for s in scenes if heavy or not s.heavy]
