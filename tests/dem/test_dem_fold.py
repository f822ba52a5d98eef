"""The closed fold of the flexible joint and the graded bed (Kim et al. 2023, Sec. 2.1, 3.1).

The film closes the fold end of the 5 mm margin g (Sec. 2.1): with the fold closed no grain of the finest
diameter may pass straight through the slot between intruder and plate at any plate angle, the wall must not
touch the rotating plate (a clearance, where spheres were pinched), and a run with the fold closed loses none.
"""
from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest

from validation.paths import DEM_ARCHIVE
from validation.records import dem_archive
from validation.run.liggghts import _read_status, run_scene
from validation.run.meshes import read_stl_solids, write_closed_intruder, write_foot_meshes
from validation.spec import plans
from validation.spec.dem import TINY_BED, FootScene

FINE_D_M = 0.002       # the fold study's finest zone grain (the experiments' larger bead, Sec. 3.1)


def _seg_dist(p, a, b):
    p, a, b = (np.asarray(v, float) for v in (p, a, b))
    t = np.clip(np.dot(p - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0)
    return float(np.linalg.norm(p - (a + t * (b - a))))


def _poly_dist(P, Q):
    """Distance between two disjoint convex polygons (top view): the least vertex-edge distance."""
    return min(min(_seg_dist(p, Q[i], Q[(i + 1) % len(Q)]) for p in P for i in range(len(Q))),
               min(_seg_dist(q, P[i], P[(i + 1) % len(P)]) for q in Q for i in range(len(P))))


def test_closed_fold_leaves_no_path_for_a_fine_grain_and_does_not_touch_the_plate(tmp_path):
    scene = FootScene(design_name="45-FJ", drive="closing", gap_m=0.005, fold="closed")
    foot = scene.foot
    write_foot_meshes(tmp_path, foot.l_m, foot.h_m, foot.t_m, foot.w_c_m)
    open_text = (tmp_path / "intruder.stl").read_text()
    write_closed_intruder(tmp_path, foot.l_m, foot.h_m, foot.w_c_m, scene.fold_walls_m())
    closed_text = (tmp_path / "intruder.stl").read_text()
    assert closed_text.startswith(open_text)                 # the intruder itself is the open-slot one
    solids = read_stl_solids(tmp_path / "intruder.stl")
    assert len(solids) == 3
    hy = 0.5 * foot.w_c_m + scene.gap                         # the hinge axes, |y|
    for side in (+1, -1):
        wall = np.array(solids[[k for k in solids if k.startswith("fold_wall")][0 if side > 0 else 1]])
        (x0, x1), (y0, y1) = (wall[:, 0].min(), wall[:, 0].max()), sorted(side * wall[:, 1])[::len(wall) - 1]
        assert abs(y0 - 0.5 * foot.w_c_m) < 1e-12 and x1 == pytest.approx(0.0, abs=1e-12)   # from the intruder
        assert wall[:, 2].min() == pytest.approx(-foot.h_m) and wall[:, 2].max() == pytest.approx(0.0)
        wall_xy = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
        for theta_deg in np.linspace(0.0, foot.theta_max_deg, 46):
            th = math.radians(theta_deg)
            # the plate (top view) in its frame: u along it from the hinge towards -x, thickness t outwards
            corners = [(0.0, 0.0), (-foot.l_m, 0.0), (-foot.l_m, foot.t_m), (0.0, foot.t_m)]
            plate = [(u * math.cos(th) - v * math.sin(th), hy + (-u) * math.sin(th) + v * math.cos(th))
                     for u, v in corners]
            gap = _poly_dist(wall_xy, plate)
            # open enough not to pinch, too narrow for the finest grain
            assert 0.9 * scene.fold_clearance_m <= gap < FINE_D_M, (theta_deg, gap)


def test_open_slot_scene_and_beds_read_as_before():
    sc = FootScene()
    assert "fold" not in sc.as_dict() and "fold_clearance_m" not in sc.as_dict()
    assert sc.fold_walls_m() == []
    assert "zone_grain_d_m" not in TINY_BED.as_dict() and TINY_BED.zone_deck_vars() == {}
    graded = [c.bed for c in plans.plan("fold-study") if c.bed.graded]
    assert sorted({b.d_min_m for b in graded}, reverse=True) == [0.003, 0.0025, 0.002]
    with pytest.raises(ValueError, match="fold_clearance_m"):
        replace(sc, stroke_m=0.02, fold="closed", gap_m=0.003, fold_clearance_m=0.0055).validate(TINY_BED)


def test_the_fold_study_pairs_each_closed_fold_with_its_open_slot_control():
    """Each zone grain: a closed fold and its open-slot control on the same bed and pour, the foot otherwise the
    same; the plan is summarised (and judged by `archive status`) beside the all plan without being built by it."""
    cases = plans.plan("fold-study")
    by_grain: dict = {}
    for c in cases:
        assert c.study == "fold" and c.scene.gap == c.scene.foot.g_m == 0.005
        by_grain.setdefault(c.bed.d_min_m, {})[c.scene.fold] = c
    assert sorted(by_grain, reverse=True) == [0.004, 0.003, 0.0025, 0.002]
    for pair in by_grain.values():
        closed, control = pair["closed"], pair["open-slot"]
        # the control on the closed fold's first pour (the 2.5 mm closed fold runs on more pours: its scatter)
        assert closed.bed == control.bed and closed.seeds[:1] == control.seeds
        assert replace(closed.scene, fold="open-slot") == control.scene
    names = {c.name for c in plans.summary_cases()}
    assert {c.name for c in cases} <= names and not {c.name for c in cases} & {c.name for c in plans.plan("all")}


def test_a_bad_zone_is_refused_in_one_line(plan_dir):
    d = plan_dir
    data = json.loads((d / "fold-study.json").read_text())
    data["cases"][2]["zone"]["grain_d_mm"] = 20
    (d / "fold-study.json").write_text(json.dumps(data))
    with pytest.raises(ValueError, match=r"^validation/plans/fold-study.json: cases\[2\] "
                                         r"\(fold-closed-45-FJ-closing-surface-zone-d3\).zone.grain_d_mm must be a "
                                         r"number in \[0.5, 10\] mm, got 20$"):
        plans.load_plan("fold-study")


def test_the_archived_fold_runs_say_their_cost_and_lost_no_sphere():
    """The fold study read off the archive: every archived fold run fresh, with its wall time, sphere count,
    particle-steps/s and load, no sphere lost, and the one-pour caveat beside the differences."""
    study = dem_archive.summarise(DEM_ARCHIVE, plans.plan("fold-study"))["fold_study"]
    assert len(study["rows"]) >= 5                            # the five runs archived on dem-foot at least
    for r in study["rows"]:
        assert r["status"] == "fresh" and r["spheres_lost"] == 0, r["name"]
        assert r["wall_s"] > 0 and r["n_spheres"] > 9000 and r["drive_particle_steps_per_s"] > 0
        assert len(r["load_average_1min_start_end"]) == 2 and math.isfinite(r["theta_min_deg"])
    assert "pour-to-pour" in study["scatter"]
    assert {d["zone_grain_d_mm"] for d in study["closed_minus_open"]} >= {4.0, 3.0}


@pytest.mark.dem
def test_tiny_closed_fold_run_loses_no_sphere(tmp_path):
    bed = replace(TINY_BED, box_y_m=0.09, n_spheres=2200)      # room for the 5 mm margin open at 45 deg
    scene = FootScene(design_name="45-FJ", drive="closing", stroke_m=0.020, speed_m_s=0.040, gap_m=0.005,
                      fold="closed")
    df = run_scene(scene, bed, tmp_path / "run", timeout_s=600, progress=False)
    assert _read_status(tmp_path / "run" / "fold_status.txt")["n_cleared"] > 0
    assert df["n_spheres"].nunique() == 1 and _read_status(tmp_path / "run" / "foot_status.txt")["n_lost"] == 0
    assert df["theta_left_deg"].iloc[-1] < scene.theta_start and df["theta_right_deg"].iloc[-1] < scene.theta_start
