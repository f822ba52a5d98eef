"""The DEM burrower's plans and recipe as data (no LIGGGHTS): the paper plan is the burrower's campaign at the
robot's depth, its bed keeps the walls out of the pairs' reach, the rear pair's reach stays clear of the
front's track while R_T stays below the bound, and the burrower's recipe leaves the single-foot runs' hash
alone."""
from __future__ import annotations

import json
from dataclasses import replace

import pytest

from rft_model.references import value

from validation.paths import REPO
from validation.records.provenance import RECIPES
from validation.spec.burrower import (
    CLEARANCE_HEIGHTS,
    INFLUENCE_HEIGHTS,
    RT_BOUND_FOR_SPACING,
    BurrowerScene,
    burrower_bed,
)
from validation.spec.burrower_plans import cost_scale, load_plan, plan_path


def test_paper_plan_is_the_burrowers_campaign():
    _, cases = load_plan(plan_path("paper"))
    by = {(c.scene.stroke_m * 1e3, c.scene.foot): c for c in cases}
    assert {k: len(c.seeds) for k, c in by.items()} == {(30.0, "folding"): 4, (30.0, "locked-open"): 2,
                                                        (30.0, "locked-closed"): 2, (100.0, "folding"): 2}
    assert by[(30.0, "folding")].scene.n_cycles >= 6 and by[(100.0, "folding")].scene.n_cycles >= 4
    for c in cases:
        s = c.scene
        assert s.fold == "closed" and s.design_name == "45-FJ" and s.centroid_depth_m == 0.05
        assert s.period == {30.0: value("period_45FJ_30mm_s"), 100.0: value("period_45FJ_100mm_s")}[s.stroke_m * 1e3]
        assert s.theta_start_deg == {"folding": 10.0, "locked-closed": 10.0, "locked-open": 45.0}[s.foot]
        assert c.bed.grain_d_m == 0.004 and not c.bed.graded


@pytest.mark.parametrize("stroke_mm, cycles", [(30, 6), (100, 4)])
def test_bed_keeps_walls_and_tracks_apart(stroke_mm, cycles):
    s = BurrowerScene(stroke_m=stroke_mm / 1000, n_cycles=cycles)
    bed = burrower_bed(s, 0.004)
    f = s.foot_design
    clear = CLEARANCE_HEIGHTS * f.h_m
    # the floor: the estimated depth less the feet's bottom edges
    assert bed.estimated_depth_m() - (s.foot_top_depth_m() + f.h_m) >= clear - 1e-9
    assert 0.5 * bed.box_y_m - s.half_span_m >= clear - 1e-9
    x_front, x_rear = s.hinge_starts_m(bed)
    back, fwd = s.reach_m()
    assert x_rear - f.l_m - back >= clear - 1e-9 and bed.box_x_m - (x_front + fwd) >= clear - 1e-9
    # the rear's hinge at its forward reach stays INFLUENCE_HEIGHTS plate heights behind the front track's tail
    rear_reach = x_rear + RT_BOUND_FOR_SPACING * cycles * s.stroke_m
    assert (x_front - back - f.l_m) - rear_reach >= INFLUENCE_HEIGHTS * f.h_m - 1e-9
    s.validate(bed)


def test_cost_scales_with_spheres_and_steps():
    _, cases = load_plan(plan_path("paper"))
    c30 = cost_scale(cases[0])
    assert c30["steps"] == pytest.approx(2 * 6 * 0.030 / (2 * 0.030 / value("period_45FJ_30mm_s")) / cases[0].bed.dt_s, rel=0.01)
    assert c30["particle_steps"] == c30["n_spheres_est"] * c30["steps"]


def test_scene_refuses_a_box_too_short():
    s = BurrowerScene()
    bed = replace(burrower_bed(s, 0.004), box_x_m=0.44)
    with pytest.raises(ValueError, match=r"^box_x_m must be at least 0\.4\d+ m for this burrower's body and reach, "
                                         r"got 0\.44$"):
        s.validate(bed)


def test_burrower_recipe_leaves_the_single_foot_runs_alone():
    mine = {p.relative_to(REPO).as_posix() for p in RECIPES["dem-burrower-run"].files()}
    assert {"liggghts_inputs/in.burrower", "validation/run/burrower.py", "validation/run/burrower_child.py",
            "validation/spec/burrower.py"} <= mine
    for name in ("dem-run", "dem-run-library", "calibration"):
        theirs = {p.relative_to(REPO).as_posix() for p in RECIPES[name].files()}
        assert not {p for p in theirs if "burrower" in p}, name


@pytest.mark.parametrize("per_half", [1, 2, 3, 7])
def test_checkpoint_schedule_cuts_half_strokes_into_equal_legs(per_half):
    """The schedule is the scene's: each half-stroke's end and its per_half - 1 inner cuts (legs of equal
    exchanges to one), strictly increasing, the run's own end excluded; every half-stroke end is on it."""
    _, cases = load_plan(plan_path("paper"))
    s = replace(cases[0].scene, checkpoints_per_half_stroke=per_half)
    dt = cases[0].bed.dt_s
    n_half, sched = s.exchanges_per_half(dt), s.checkpoint_schedule(dt)
    total = 2 * s.n_cycles * n_half
    assert len(sched) == 2 * s.n_cycles * per_half - 1 and sched == sorted(set(sched)) and sched[-1] < total
    legs = [b - a for a, b in zip([0] + sched, sched + [total])]
    assert max(legs) - min(legs) <= 1
    assert {h * n_half for h in range(1, 2 * s.n_cycles)} <= set(sched)
    s.validate(cases[0].bed)


def test_paper_plan_legs_stay_short():
    """The paper plan's schedule: no leg (one LIGGGHTS child) is longer than 4,200 exchanges (42,000 DEM steps,
    26-45 CPU minutes of the 30 mm run at this machine's measured rates; docs/burrower.md)."""
    _, cases = load_plan(plan_path("paper"))
    for c in cases:
        n_half = c.scene.exchanges_per_half(c.bed.dt_s)
        assert -(-n_half // c.scene.checkpoints_per_half_stroke) <= 4200, c.name


@pytest.mark.parametrize("change, message", [
    (lambda cs: cs.append(dict(cs[0])), "tiny.json names case '{name}' twice"),
    (lambda cs: cs[0].update(name="a b"), r"tiny.json cases\[0\].name must be letters, digits, '.', '_' or '-' "
                                           r"\(at most 80\), got 'a b'"),
    (lambda cs: cs[0].pop("foot"), r"tiny.json cases\[0\] needs 'foot'"),
])
def test_a_burrower_case_gets_the_foot_plans_case_checks(tmp_path, change, message):
    """The case checks the foot plans' loader makes (validation.spec.plan_fields.case_head, unique_names),
    on a copy of the tiny burrower plan."""
    data = json.loads(plan_path("tiny").read_text())
    name = data["cases"][0]["name"]
    change(data["cases"])
    path = tmp_path / "tiny.json"
    path.write_text(json.dumps(data))
    with pytest.raises(ValueError, match="^" + message.format(name=name) + "$"):
        load_plan(path)
