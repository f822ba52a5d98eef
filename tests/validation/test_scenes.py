"""Scenes are data, checked whole before anything runs; the pipeline treats every fidelity alike."""
from dataclasses import replace

import pytest

from validation.job import kinds
from validation.paths import SCENE_DIR
from validation.spec.gates import SceneError
from validation.spec.scenes import default_scenes, load_scene, parse_scene


def test_shipped_scenes_parse_and_heavy_ones_are_opt_in():
    light, every = default_scenes(), default_scenes(heavy=True)
    assert light and len(every) > len(light)
    assert not any(s.heavy for s in light)


@pytest.mark.parametrize("data, word", [
    ({"kind": "walk"}, "kind must be one of"),
    ({"kind": "burrow", "name": "a; rm -rf /"}, "name must be"),
    ({"kind": "burrow", "name": "ok", "stroke_mm": -1}, "stroke_mm must be"),
    ({"kind": "burrow", "name": "ok", "fidelities": ["dem"]}, "fidelities"),
    ({"kind": "burrow", "name": "ok", "n_cycles": 2.5}, "n_cycles"),
    ({"kind": "foot-drag", "name": "ok", "dem": {"bed": "x"}}, "dem.bed"),
    ({"kind": "foot-drag", "name": "ok", "dem": {"grain": "$(reboot)"}}, "unknown key 'grain'"),
    ({"kind": "foot-drag", "name": "ok", "effects": {"mobilisation_mm": float("nan")}}, "mobilisation_mm"),
    ({"kind": "foot-drag", "name": "ok", "depth_mm": 1}, "depth_mm"),
    ({"kind": "foot-drag", "name": "ok", "design": "45 -FJ"}, "design must be one of"),
])
def test_bad_scenes_name_the_field(data, word):
    with pytest.raises(SceneError, match=word):
        parse_scene(data)


def test_only_the_effects_a_scene_calls_for(tmp_path):
    base = load_scene(SCENE_DIR / "45FJ_burrow_100mm.json")
    assert base.mobilisation_mm == 0.0            # mobilisation is off unless asked for
    plain = kinds.run(replace(base, fidelities=("rft",), n_cycles=3), tmp_path / "a", progress=False)
    mob = kinds.run(replace(base, fidelities=("rft",), n_cycles=3, mobilisation_mm=10.0), tmp_path / "b",
                       progress=False)
    assert mob["translation_ratio_rft"] < plain["translation_ratio_rft"]
    assert (tmp_path / "a" / "rft.csv").exists() and (tmp_path / "a" / "comparison.json").exists()
