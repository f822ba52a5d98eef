"""Scenes and suites: what to run, at which fidelities, with which effects, held to which gates.  A scene
is a JSON file (data, never code); it is checked whole before anything runs, in its own units, including
the DEM bed's limits and the fidelity/option combinations, and nothing in it reaches a shell or a LIGGGHTS
command as text: names are looked up in fixed tables and numbers are range-checked.  JSON booleans must be
booleans.  A suite (validation/suites.json) is a named list of shipped scenes and suites.

Only the effects a scene calls for are simulated (EFFECTS, the one declared set): force mobilisation is
off unless ``effects`` asks for it, VTK dumps are written only on request, and a fidelity runs only if it
is listed.
"""
from __future__ import annotations

import hashlib
import json
import re
from dataclasses import asdict, dataclass, field
from pathlib import Path

from fmu.variables import DYN_PAIR_MASS_KG, dyn_stable_step_s
from rft_model.designs import DESIGNS
from rft_model.designs import design as design_of
from rft_model.references import (
    BURROWER_RUNS,
    paper_period_s,
    value,
)
from validation.paths import SCENE_DIR
from validation.spec.dem import WALL_CLEARANCE_GRAINS, dem_specs
from validation.spec.gates import (
    SceneError,
    _bool,
    _choice,
    _keys,
    _num,
    _text,
    parse_gate,
)
from validation.spec.hybrid import BEDS, comm_step_s, spec_of_scene
from validation.spec.importers import DataError, import_dataset, load_dataset
from validation.spec.metrics import check_metric

#: The cost ladders (validation.studies.cost builds each).
LADDERS = ("reversal", "burrow-30mm")


KINDS = ("foot-drag", "burrow", "rft-predictions", "dem-reference", "cost", "hybrid-burrow")


DRAGS = ("opening", "closing", "reversal")


FIDELITIES = {"foot-drag": ("rft", "dem"), "burrow": ("rft", "fmu"), "rft-predictions": ("rft",),
              "dem-reference": ("dem",), "cost": ("rft", "fmu", "dem"), "hybrid-burrow": ("hybrid",)}


DEM_BEDS = ("tiny", "paper", "paper-reading")


DEM_HINGES = ("deck", "library-overdamped", "library-inertial")


WAVEFORMS = ("triangle", "sine")


_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$")


_COMMON = {"name", "kind", "design", "fidelities", "effects", "description", "heavy", "gates"}


_KEYS = {
    "foot-drag": _COMMON | {"drag", "stroke_mm", "speed_mm_s", "depth_mm", "dem", "references"},
    "burrow": _COMMON | {"stroke_mm", "period_s", "n_cycles", "waveform"},
    "rft-predictions": {"name", "kind", "fidelities", "description", "heavy", "gates"},
    # the archived DEM reference set (make dem-reference), read and held to its gates, never rerun here
    "dem-reference": {"name", "kind", "fidelities", "description", "heavy", "gates"},
    # a cost ladder (validation.studies.cost): fresh RFT and FMU points, archived DEM points, each with its error
    "cost": {"name", "kind", "fidelities", "description", "heavy", "gates", "ladder"},
    # the coupled burrower (validation.run.coupled): the front pair in LIGGGHTS, the FMU's dynamic mode as master
    "hybrid-burrow": _COMMON | {"stroke_mm", "period_s", "n_cycles", "dem", "coupling"},
}


#: The effects a scene may call for: the one declared set.  Each: its key under "effects", its unit, the
#: fidelities that simulate it, and the range of the key.  (The DEM and hybrid issues add more.)
EFFECTS = {
    "mobilisation": {"key": "mobilisation_mm", "fidelities": ("rft", "fmu"), "range": (0.0, 50.0), "unit": " mm",
                     "what": "force mobilisation after each reversal, r = min(K s, R_RFT) (rft_model)"},
    "vtk_dumps": {"key": "vtk_every_mm", "fidelities": ("dem",), "range": (0.0, 100.0), "unit": " mm",
                  "what": "VTK dumps of the grains and the foot every so many mm of drag (LIGGGHTS)"},
}


_EFFECT_KEYS = {e["key"]: name for name, e in EFFECTS.items()}


_DEM_KEYS = {"bed", "hinge", "ranks", "timeout_s", "theta_start_deg"}


_HYBRID_DEM_KEYS = {"bed", "timeout_s", "theta_start_deg", "active_margin_grains"}


_COUPLING_KEYS = {"dem_pairs", "steps_per_exchange", "pair_mass_kg", "actuator_stiffness_N_per_m", "damping_ratio"}


#: dem_pairs: which pairs are DEM; only the front pair is offered (validation/hybrid.py says why)
DEM_PAIRS = ("front",)


@dataclass(frozen=True)
class Scene:
    name: str
    kind: str
    design: str = "45-FJ"
    fidelities: tuple = ()
    drag: str = "reversal"
    stroke_mm: float = 100.0
    speed_mm_s: float = 20.0
    depth_mm: float | None = None      # foot-drag: centroid depth; None = top edges level with the surface
    period_s: float = value("period_45FJ_100mm_s")
    n_cycles: int = 8
    waveform: str = "triangle"
    mobilisation_mm: float = 0.0
    vtk_every_mm: float = 0.0
    ladder: str = ""                   # cost: which ladder (validation.studies.cost.LADDERS)
    dem: dict = field(default_factory=dict)
    coupling: dict = field(default_factory=dict)   # hybrid-burrow: the coupling (validation.run.coupled)
    heavy: bool = False
    description: str = ""
    gates: tuple = ()
    source: str = ""                   # the file it was read from ("" when built in code)
    references: tuple = ()             # foot-drag: lab data sets (validation.spec.importers) held as D, resolved paths
    references_digest: str = ""        # hash of those data sets' files: part of the content, so history
                                       # never compares runs against different data
    archive_digest: str = ""           # a scene whose results are an archive's: the archive's digest (set by
                                       # the job when it selects the scene), so a new archived run starts a new
                                       # series in history, never a drift

    def content(self) -> dict:
        """What shapes the scene's results (not its name, text, gates or file)."""
        d = asdict(self)
        for k in ("name", "description", "gates", "heavy", "source", "references", "archive_digest"):
            d.pop(k)                              # data: by references_digest and archive
        if not self.coupling:                     # only a hybrid scene has one (older scenes keep their hashes)
            d.pop("coupling")
        if not self.ladder:                       # only a cost scene has one (older scenes keep their hashes)
            d.pop("ladder")
        if self.archive_digest:
            d["archive"] = self.archive_digest
        return d

    @property
    def content_hash(self) -> str:
        """Hash of the scene's content: history compares a figure only with runs of the same hash."""
        return hashlib.sha256(json.dumps(self.content(), sort_keys=True, default=str).encode()).hexdigest()[:16]

    @property
    def effects_simulated(self) -> list[str]:
        return [n for n, e in EFFECTS.items() if getattr(self, e["key"], 0.0) > 0
                and set(e["fidelities"]) & set(self.fidelities)]

    @property
    def effects_skipped(self) -> list[str]:
        return [n for n in EFFECTS if n not in self.effects_simulated]

    @property
    def reads_dem_archive(self) -> bool:
        """Its results are the archived DEM reference set's (read, never rerun)."""
        return self.kind == "dem-reference" or (self.kind == "cost" and self.ladder == "reversal")

    @property
    def dem_ranks(self) -> int:
        return int(self.dem.get("ranks", 1)) if "dem" in self.fidelities else 0


def _check_dem(kw: dict):
    """The DEM part of a foot-drag scene against its bed and design, in the scene's units (mm, deg)."""
    sc = Scene(**kw)
    foot_design = design_of(sc.design)
    foot, bed = dem_specs(sc)
    bed_name = sc.dem["bed"]
    try:
        bed.validate()
        depth = bed.estimated_depth_m()
        if depth < foot_design.h_m + bed.grain_d_m:
            foot.validate(bed)          # raises, naming the sphere count the bed would need
    except ValueError as e:
        raise SceneError(f"dem.bed {bed_name!r} cannot hold this foot: {e}") from None
    clearance = WALL_CLEARANCE_GRAINS * bed.grain_d_m
    stroke_max_mm = (bed.box_x_m - foot_design.l_m - 2 * clearance) * 1e3
    _num("stroke_mm", sc.stroke_mm, 0.0, stroke_max_mm,
         f" mm for the DEM bed {bed_name!r} (the path stays {WALL_CLEARANCE_GRAINS:g} grain diameters from its walls)",
         lo_open=True)
    if "theta_start_deg" in sc.dem:
        _num("dem.theta_start_deg", sc.dem["theta_start_deg"], 0.0, foot_design.theta_max_deg,
             f" deg (between the closed limit and theta_max of {sc.design})")
    h_mm = foot_design.h_m * 1e3
    depth_max_mm = (depth - 0.5 * foot_design.h_m - bed.grain_d_m) * 1e3
    if sc.depth_mm is not None:
        _num("depth_mm", sc.depth_mm, h_mm / 2, depth_max_mm,
             f" mm for the DEM bed {bed_name!r} (centroid depth; the foot stays a grain above its floor)")
    if sc.vtk_every_mm:
        path_mm = foot.path_m * 1e3
        _num("effects.vtk_every_mm", sc.vtk_every_mm, foot.out_every_m * 1e3, path_mm,
             f" mm (0 = no dumps; at most the path of {path_mm:g} mm)")
    if sc.dem["hinge"] != "deck" and sc.dem["ranks"] != 1:
        raise SceneError(f"dem.ranks must be 1 with dem.hinge {sc.dem['hinge']!r} (the library loop is serial), "
                         f"got {sc.dem['ranks']}")
    try:
        foot.validate(bed)
    except ValueError as e:           # anything left is the DEM runner's own check, named as it names it
        raise SceneError(f"dem: {e}") from None


def parse_scene(data, source: str = "") -> Scene:
    """A checked Scene from a decoded JSON object (SceneError names the first thing wrong): its own fields
    first, then each gate's metric against the metrics its kind writes (before anything runs: a mistyped
    metric costs no run)."""
    scene = _parse_fields(data, source)
    for i, g in enumerate(scene.gates):
        wrong = check_metric(f"gates[{i}]", scene.kind, g.metric)
        if wrong:
            raise SceneError(wrong)
    return scene


def _parse_fields(data, source: str = "") -> Scene:
    """A checked Scene from a decoded JSON object (SceneError names the first thing wrong).  Lab data sets
    named in ``references`` are paths relative to the scene file's folder (source), checked here."""
    if not isinstance(data, dict):
        raise SceneError("a scene must be a JSON object")
    kind = _choice("kind", data.get("kind"), KINDS)
    _keys("scene", data, _KEYS[kind])
    name = data.get("name")
    if not isinstance(name, str) or not _NAME.match(name):
        raise SceneError("name must be 1-64 letters, digits, '.', '_' or '-', starting with a letter or digit, "
                         f"got {name!r}")
    fids = data.get("fidelities", list(FIDELITIES[kind]))
    if not isinstance(fids, list) or not fids:
        raise SceneError(f"fidelities must be a non-empty list drawn from {', '.join(FIDELITIES[kind])}")
    for f in fids:
        _choice("fidelities[]", f, FIDELITIES[kind])
    gates = data.get("gates", [])
    if not isinstance(gates, list):
        raise SceneError("gates must be a list of gates")
    kw = {"name": name, "kind": kind, "fidelities": tuple(dict.fromkeys(fids)),
          "heavy": _bool("heavy", data.get("heavy", False)),
          "description": _text("description", data.get("description", "")),
          "gates": tuple(parse_gate(f"gates[{i}]", g) for i, g in enumerate(gates)), "source": source}
    if kind in ("rft-predictions", "dem-reference"):
        return Scene(**kw)
    if kind == "cost":
        return Scene(ladder=_choice("ladder", data.get("ladder"), LADDERS), **kw)
    kw["design"] = _choice("design", data.get("design", "45-FJ"), tuple(DESIGNS))
    eff = data.get("effects", {})
    _keys("effects", eff, set(_EFFECT_KEYS))
    for key, ename in _EFFECT_KEYS.items():
        e = EFFECTS[ename]
        kw[key] = _num(f"effects.{key}", eff.get(key, 0.0), *e["range"], e["unit"])
        if kw[key] > 0 and not set(e["fidelities"]) & set(kw["fidelities"]):
            raise SceneError(f"effects.{key} ({ename}) is simulated by {', '.join(e['fidelities'])} only; "
                             f"this scene's fidelities are {', '.join(kw['fidelities'])}")
    if kind == "hybrid-burrow":
        return _parse_hybrid(data, kw)
    if kind == "foot-drag":
        kw["drag"] = _choice("drag", data.get("drag", "reversal"), DRAGS)
        kw["stroke_mm"] = _num("stroke_mm", data.get("stroke_mm", 100.0), 0.0, 150.0, " mm", lo_open=True)
        kw["speed_mm_s"] = _num("speed_mm_s", data.get("speed_mm_s", 20.0), 0.1, 500.0, " mm/s")
        h_mm = DESIGNS[kw["design"]].h_m * 1e3
        if "depth_mm" in data:
            kw["depth_mm"] = _num("depth_mm", data["depth_mm"], h_mm / 2, 500.0,
                                  f" mm (centroid depth; {h_mm / 2:g} mm puts the top edges at the surface)")
        dem = data.get("dem", {})
        _keys("dem", dem, _DEM_KEYS)
        ranks = dem.get("ranks", 1)
        if isinstance(ranks, bool) or not isinstance(ranks, int) or not 1 <= ranks <= 2:
            raise SceneError(f"dem.ranks must be an integer in [1, 2], got {ranks!r}")
        checked = {"bed": _choice("dem.bed", dem.get("bed", "tiny"), DEM_BEDS),
                   "hinge": _choice("dem.hinge", dem.get("hinge", "deck"), DEM_HINGES),
                   "ranks": ranks,
                   "timeout_s": _num("dem.timeout_s", dem.get("timeout_s", 600.0), 1.0, 86400.0, " s")}
        if "theta_start_deg" in dem:
            checked["theta_start_deg"] = _num("dem.theta_start_deg", dem["theta_start_deg"], 0.0, 89.9, " deg")
        kw["dem"] = checked
        refs = data.get("references", [])
        if not isinstance(refs, list) or not all(isinstance(r, str) for r in refs):
            raise SceneError("references must be a list of lab data-set files (JSON, validation.spec.importers)")
        resolved, digest = [], hashlib.sha256()
        for r in refs:
            p = ((Path(source).resolve().parent if source else Path.cwd()) / r).resolve()
            try:
                import_dataset(p)          # the files whole, before anything runs
                ds = load_dataset(p)
            except DataError as e:
                raise SceneError(f"references: {e}") from None
            for f in [p, *sorted(ds.files.values())]:
                digest.update(f.read_bytes())
            resolved.append(str(p))
        kw["references"] = tuple(resolved)
        if resolved:
            kw["references_digest"] = digest.hexdigest()[:16]
        if "dem" in kw["fidelities"]:
            _check_dem(kw)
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
        if kw["waveform"] == "sine" and "rft" in kw["fidelities"]:
            raise SceneError("waveform 'sine' is driven by fidelity fmu only (rft_model's burrower drives a "
                             "triangle wave); drop rft from fidelities or use waveform 'triangle'")
    return Scene(**kw)


def _parse_hybrid(data: dict, kw: dict) -> Scene:
    """The coupled burrower's scene: the burrower's drive, the front pair's DEM bed, the coupling; checked
    against the bed (the front pair's path) and the FMU's stable step before anything runs."""
    kw["stroke_mm"] = _num("stroke_mm", data.get("stroke_mm", 30.0), 0.0, 150.0, " mm", lo_open=True)
    paper_T = paper_period_s(kw["stroke_mm"]) if kw["stroke_mm"] in BURROWER_RUNS else value("period_45FJ_100mm_s")
    kw["period_s"] = _num("period_s", data.get("period_s", paper_T), 0.01, 1e4, " s")
    n = data.get("n_cycles", 2)
    if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= 100:
        raise SceneError(f"n_cycles must be an integer in [1, 100], got {n!r}")
    kw["n_cycles"] = n
    dem = data.get("dem", {})
    _keys("dem", dem, _HYBRID_DEM_KEYS)
    checked = {"bed": _choice("dem.bed", dem.get("bed", "tiny"), tuple(BEDS)),
               "timeout_s": _num("dem.timeout_s", dem.get("timeout_s", 900.0), 1.0, 86400.0, " s")}
    if "active_margin_grains" in dem:
        checked["active_margin_grains"] = _num("dem.active_margin_grains", dem["active_margin_grains"], 2.0, 50.0,
                                               " grain diameters (grains farther from the foot's path frozen)")
    if "theta_start_deg" in dem:
        checked["theta_start_deg"] = _num("dem.theta_start_deg", dem["theta_start_deg"], 0.0,
                                          DESIGNS[kw["design"]].theta_max_deg, f" deg (at most theta_max of {kw['design']})")
    kw["dem"] = checked
    c = data.get("coupling", {})
    _keys("coupling", c, _COUPLING_KEYS)
    if c.get("dem_pairs", "front") not in DEM_PAIRS:
        raise SceneError(f"coupling.dem_pairs must be one of {', '.join(DEM_PAIRS)} (both pairs in DEM is not "
                         f"offered: validation/hybrid.py says why), got {c.get('dem_pairs')!r}")
    steps = c.get("steps_per_exchange", 10)
    if isinstance(steps, bool) or not isinstance(steps, int) or not 1 <= steps <= 1000:
        raise SceneError(f"coupling.steps_per_exchange must be an integer in [1, 1000] (DEM steps per "
                         f"communication step), got {steps!r}")
    kw["coupling"] = {
        "dem_pairs": "front", "steps_per_exchange": steps,
        "pair_mass_kg": _num("coupling.pair_mass_kg", c.get("pair_mass_kg", DYN_PAIR_MASS_KG), 1e-6, 1e3, " kg"),
        "actuator_stiffness_N_per_m": _num("coupling.actuator_stiffness_N_per_m",
                                           c.get("actuator_stiffness_N_per_m", 2e4), 1.0, 1e9, " N/m"),
        "damping_ratio": _num("coupling.damping_ratio", c.get("damping_ratio", 0.5), 0.0, 10.0)}
    sc = Scene(**kw)
    spec = spec_of_scene(sc)
    try:
        spec.validate()
    except ValueError as e:
        raise SceneError(f"dem: the front pair's path does not fit the bed {checked['bed']!r}: {e}") from None
    H, stable = comm_step_s(spec), dyn_stable_step_s(spec.stiffness_N_per_m, spec.pair_mass_kg, spec.damping_N_s_per_m)
    if H > stable:
        raise SceneError(f"coupling.steps_per_exchange must give a communication step below the FMU's stable "
                         f"step {stable:.3g} s (at most {int(stable / spec.bed.dt_s)} DEM steps of {spec.bed.dt_s:.3g} s), "
                         f"got {steps} ({H:.3g} s)")
    return sc


def load_scene(path) -> Scene:
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as e:
        raise SceneError(f"cannot read scene {str(path)!r}: {e.strerror}") from None
    except UnicodeDecodeError:
        raise SceneError(f"scene {path.name} is not UTF-8 text") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as e:
        raise SceneError(f"scene {path.name} is not valid JSON: {e.msg} at line {e.lineno}") from None
    try:
        return parse_scene(data, source=str(path))
    except SceneError as e:
        raise SceneError(f"scene {path.name}: {e}") from None
    except RecursionError:
        raise SceneError(f"scene {path.name}: nested too deeply") from None


def shipped_scenes() -> dict[str, Scene]:
    """Every scene of validation/scenes/, by name."""
    out = {}
    for p in sorted(SCENE_DIR.glob("*.json")):
        sc = load_scene(p)
        if sc.name in out:
            raise SceneError(f"scene {p.name}: name {sc.name!r} is used twice in {SCENE_DIR}")
        out[sc.name] = sc
    return out


def default_scenes(heavy: bool = False) -> list[Scene]:
    """The scenes shipped in validation/scenes/ (heavy ones, paper-scale DEM, only when asked)."""
    return [s for s in shipped_scenes().values() if heavy or not s.heavy]
