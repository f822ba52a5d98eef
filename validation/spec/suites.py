"""Suites (validation/suites.json): named lists of shipped scenes and suites, and what a ``run`` was asked
for, resolved to checked scenes before anything runs."""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from validation.paths import SUITES_FILE
from validation.spec.gates import SceneError, _keys
from validation.spec.scenes import Scene, load_scene, shipped_scenes

_SUITE_KEYS = {"description", "scenes", "suites", "compare_history"}


def load_suites(scenes: dict[str, Scene] | None = None) -> dict[str, dict]:
    """The suites of validation/suites.json, each resolved to its scene names (in order, no repeats)."""
    scenes = shipped_scenes() if scenes is None else scenes
    raw = json.loads(SUITES_FILE.read_text())
    out = {}

    def expand(name, seen):
        if name in seen:
            raise SceneError(f"suites.json: suite {name!r} includes itself")
        spec = raw[name]
        _keys(f"suites.json: suite {name!r}", spec, _SUITE_KEYS)
        names = []
        for sub in spec.get("suites", []):
            if sub not in raw:
                raise SceneError(f"suites.json: suite {name!r} includes unknown suite {sub!r}")
            names += expand(sub, seen | {name})
        for sc in spec.get("scenes", []):
            if sc not in scenes:
                raise SceneError(f"suites.json: suite {name!r} names unknown scene {sc!r}")
            names.append(sc)
        return list(dict.fromkeys(names))

    for name, spec in raw.items():
        if name in scenes:
            raise SceneError(f"suites.json: suite {name!r} has the name of a scene")
        out[name] = {"description": spec.get("description", ""), "scenes": expand(name, set()),
                     "compare_history": bool(spec.get("compare_history", False))}
    return out


def _check_json(path: Path):
    """A scene file that is not JSON is refused with the line and column of the fault (load_scene reads the
    rest: a file it cannot read, and what the JSON holds)."""
    try:
        json.loads(path.read_text())
    except (OSError, UnicodeDecodeError):
        return
    except json.JSONDecodeError as e:
        where = e.msg if e.msg.endswith(" at") else f"{e.msg} at"      # "Expecting value", "... starting at"
        raise SceneError(f"scene {path.name} is not valid JSON: {where} line {e.lineno}, column {e.colno}") from None


@dataclass(frozen=True)
class Selection:
    """What a ``run`` was asked for: its label (the suite's name, or the names joined), the scenes in
    order, and whether regressions against history fail it."""
    label: str
    scenes: tuple
    compare_history: bool


def select(targets: list[str]) -> Selection:
    """Scenes for NAME|PATH arguments: a shipped suite, a shipped scene, or a scene file (SceneError if
    any is none of these; every scene is checked whole here, before anything runs)."""
    if not targets:
        raise SceneError("name a scene or suite to run (python -m validation list shows them)")
    shipped = shipped_scenes()
    suites = load_suites(shipped)
    chosen, compare = {}, False
    for t in targets:
        if t in suites:
            compare |= suites[t]["compare_history"]
            for n in suites[t]["scenes"]:
                chosen.setdefault(n, shipped[n])
        elif t in shipped:
            chosen.setdefault(t, shipped[t])
        elif t.endswith(".json") or "/" in t or Path(t).is_file():
            _check_json(Path(t))
            sc = load_scene(t)
            if sc.name in chosen and chosen[sc.name] != sc:
                raise SceneError(f"scene {t}: name {sc.name!r} is already taken by another scene of this run")
            chosen[sc.name] = sc
        else:
            raise SceneError(f"unknown scene or suite {t!r}; suites: {', '.join(suites)}; scenes: "
                             f"{', '.join(shipped)}; or give a scene file (*.json)")
    label = targets[0] if len(targets) == 1 else "+".join(targets)
    return Selection(label=label[:200], scenes=tuple(chosen.values()), compare_history=compare)
