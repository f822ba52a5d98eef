"""The DEM plans as data (validation/plans/*.json): one loader that checks a plan whole, and cases that are
field for field those the Python plans built, so that every archived run keeps its provenance hash."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from rft_model.dem_law import CALIBRATION_FILE, load_calibration
from tests.support.plan_snapshot import case_record
from validation.spec import ladders, plans

REPO = Path(__file__).resolve().parents[2]
SNAPSHOT = json.loads((REPO / "tests" / "fixtures" / "plan_cases.json").read_text())
#: Cases changed on purpose since the snapshot (their archived runs are stale): the scene fields and whether the
#: note changed; every other field must still be the snapshot's.
CHANGED_SINCE_SNAPSHOT = {
    # the sphere-loss fix: a frozen strip at a wall under 3 grains is integrated (liggghts_inputs/README.md)
    "ladder-lib10-45-FJ-reversal-buried-d6": ({"active_wall_strip_m": 3 * 0.006}, True),
}


@pytest.mark.parametrize("which", ["all", "check", "tiny"])
def test_json_plans_build_the_python_plans_cases(which):
    """Every case of the JSON plans equals, field for field (type and repr of each), the case the Python plans
    built (tests/fixtures/plan_cases.json, written from them before they were removed)."""
    if which == "check":
        # the repository ships the calibration and the snapshot of the check plan made from it: a refit to
        # other runs changes the check's legs by design and must come with a new snapshot
        assert CALIBRATION_FILE.exists(), "the check plan needs rft_model/calibration/dem_calibrated.json"
        assert load_calibration()["archive_digest"] == SNAPSHOT["calibration_archive_digest"], \
            "the calibration was refitted to other runs since tests/fixtures/plan_cases.json was written"
    built = [case_record(c) for c in plans.load_plan(which)]
    assert [c["name"] for c in built] == [c["name"] for c in SNAPSHOT["plans"][which]]
    for new, old in zip(built, SNAPSHOT["plans"][which]):
        if new["name"] in CHANGED_SINCE_SNAPSHOT:
            scene, note = CHANGED_SINCE_SNAPSHOT[new["name"]]
            for field, value in scene.items():
                assert new["scene"].pop(field) == ["float", repr(value)], (new["name"], field)
            if note:
                assert new.pop("note") != old["note"]
                old = {k: v for k, v in old.items() if k != "note"}
        assert new == old, new["name"]


def test_plan_runs_follow_build_first():
    """The all plan's build_first runs come first, then seed-major within each study, each run once."""
    runs = plans.plan_runs(plans.plan("all"))
    assert [(c.name, s) for c, s in runs[:3]] == [("gap-0mm-45-closing-surface-d4", plans.SEEDS[0]),
                                                  ("gap-1mm-45-closing-surface-d4", plans.SEEDS[0]),
                                                  ("ref-45-FJ-reversal-buried-d4", plans.SEEDS[0])]
    assert len(runs) == len(set((c.name, s) for c, s in runs)) == sum(len(c.seeds) for c in plans.plan("all"))


def test_every_shipped_plan_loads():
    names = plans.plan_names()
    assert {"all", "reference", "studies", "calibration", "check", "tiny"} <= set(names)
    for name in names:
        if name == "check" and not CALIBRATION_FILE.exists():
            continue
        assert plans.load_plan(name), name


def _edit(plan_dir: Path, name: str, change):
    path = plan_dir / f"{name}.json"
    data = json.loads(path.read_text())
    change(data)
    path.write_text(json.dumps(data))


@pytest.mark.parametrize("change, message", [
    (lambda d: d["cases"][0].update(colour="red"),
     "validation/plans/calibration.json: cases[0] has unknown key 'colour'; allowed: "),
    (lambda d: d["cases"][0].update(legs_mm=[40, -80]),
     "validation/plans/calibration.json: cases[0] (cal-locked-10deg-45-FJ-buried-d4).legs_mm[1] must be a number "
     "in [1, 1000] mm, got -80"),
    (lambda d: d["cases"][0].update(seeds="4"),
     "validation/plans/calibration.json: cases[0] (cal-locked-10deg-45-FJ-buried-d4).seeds must be a whole number "
     "in [1, 6], got '4'"),
    (lambda d: d["cases"][0].update(depth="deep"),
     "validation/plans/calibration.json: cases[0] (cal-locked-10deg-45-FJ-buried-d4).depth must be one of surface, "
     "buried, got 'deep'"),
    (lambda d: d["cases"][0]["scene_overrides"].update(theta_start_deg=True),
     "validation/plans/calibration.json: cases[0] (cal-locked-10deg-45-FJ-buried-d4).scene_overrides."
     "theta_start_deg must be a number in [0, 90], got True"),
    (lambda d: d["cases"][1].update(name=d["cases"][0]["name"]),
     "validation/plans/calibration.json: names case 'cal-locked-10deg-45-FJ-buried-d4' twice"),
])
def test_a_bad_plan_is_refused_in_one_line(plan_dir, change, message):
    _edit(plan_dir, "calibration", change)
    with pytest.raises(ValueError) as err:
        plans.load_plan("calibration")
    assert str(err.value).startswith(message) and "\n" not in str(err.value)


def test_a_case_that_makes_no_dem_run_is_refused(plan_dir):
    """Beyond its own ranges, a case is checked as the DEM run it makes (FootScene.validate)."""
    _edit(plan_dir, "reference", lambda d: d["cases"][0].update(legs_mm=[150, 150]))
    with pytest.raises(ValueError, match=r"^validation/plans/reference.json: cases\[0\] \(ref-45-FJ-reversal-buried-d4\) "
                                         r"does not make a DEM run: the path's excursion must be at most"):
        plans.load_plan("reference")


def test_a_scene_file_difference_must_say_why(plan_dir):
    _edit(plan_dir, "tiny", lambda d: d["cases"][0].pop("overrides_why"))
    with pytest.raises(ValueError, match=r"tiny-45-FJ-reversal\) needs 'overrides_why'"):
        plans.load_plan("tiny")


def test_an_unknown_plan_names_the_shipped_ones():
    with pytest.raises(ValueError, match=r"^plan must be one of all, calibration, check, domain-study, fold-study, reference, reference-closed, "
                                         r"sensitivity-study, "
                                         r"studies, tiny; "
                                         r"got 'nope'$"):
        plans.load_plan("nope")


def test_the_tiny_plan_is_the_tiny_scene_with_shorter_legs():
    """One definition of the tiny reversal: the plan's case is the shipped scene's DEM run, its one named
    difference the stroke."""
    scene, bed = plans.shipped_dem_scene("45FJ_reversal_tiny")
    (case,) = plans.load_plan("tiny")
    assert case.bed == bed and scene.stroke_m == 0.035 and case.scene.stroke_m == 0.030
    assert case.scene == plans.replace(scene, stroke_m=0.030)


def test_every_shipped_ladder_loads_and_a_bad_one_is_refused(plan_dir):
    for name in ("reversal", "burrow-30mm"):
        assert ladders.load_ladder(name)["description"]
    assert ladders.load_ladder("burrow-30mm")["fmu_steps_per_period"] == (20, 100, 1000)
    path = plan_dir / "ladders" / "burrow-30mm.json"
    data = json.loads(path.read_text())
    path.write_text(json.dumps({**data, "fmu_steps_per_period": [20, -1]}))
    with pytest.raises(ValueError, match=r"^validation/plans/ladders/burrow-30mm.json: fmu_steps_per_period\[1\] must be "
                                         r"a whole number in \[1, 100000\], got -1$"):
        ladders.load_ladder("burrow-30mm")
    path.write_text(json.dumps({**data, "colour": "red"}))
    with pytest.raises(ValueError, match=r"burrow-30mm.json: has unknown key 'colour'"):
        ladders.load_ladder("burrow-30mm")


DOMAIN = "validation/plans/domain-study.json: cases[{k}] ({name})"


@pytest.mark.parametrize("k, field, value, message", [
    (0, "floor_mm", 2, "bed_overrides.floor_mm must be a number in [4, 200] mm, got 2"),
    (0, "floor_mm", "deep", "bed_overrides.floor_mm must be a number in [4, 200] mm, got 'deep'"),
    (2, "box_y_mm", 5000, "bed_overrides.box_y_mm must be a number in [20, 1000] mm, got 5000"),
    (4, "box_x_mm", 120, "does not make a DEM run: stroke_m must be in [0.001, 0.066] m"),
])
def test_a_bad_domain_setting_names_the_file_case_and_field(plan_dir, k, field, value, message):
    """The domain study's bed settings are checked where they are read: one line naming the file, the case and
    the field, with what is allowed."""
    name = json.loads((plan_dir / "domain-study.json").read_text())["cases"][k]["name"]
    _edit(plan_dir, "domain-study", lambda d: d["cases"][k]["bed_overrides"].update({field: value}))
    with pytest.raises(ValueError) as err:
        plans.load_plan("domain-study")
    assert str(err.value).startswith(DOMAIN.format(k=k, name=name) + ("." if "bed_overrides" in message else " ")
                                     + message), str(err.value)
    assert "\n" not in str(err.value)


def test_the_domain_study_varies_one_bed_setting_at_a_time_from_the_fold_case():
    """Each domain case is the fold study's 2.5 mm closed-fold case with one of floor, side or end changed: the
    same foot (its dumps on, for the top views) and zone grain, the fine zone at the same place relative to the
    foot, more (or fewer) coarse spheres for a bigger (or smaller) box, the box taller when a deeper floor needs it
    for the pour."""
    (base,) = [c for c in plans.plan("fold-study") if c.name == "fold-closed-45-FJ-closing-surface-zone-d2.5"]
    cases = {c.name.split("-")[1]: c for c in plans.plan("domain-study")}
    assert set(cases) == {"floor20", "floor40", "side40", "side60", "end30", "end80", "end120"}
    # the end rows either side of the baseline's end clearance get a second pour (the end120 row was added after them)
    pours = {k: 2 if k in ("end30", "end80") else 1 for k in cases}
    for key, c in cases.items():
        assert c.scene.vtk_every_m == 0.002                           # each keeps its top views
        assert plans.replace(c.scene, vtk_every_m=0.0) == base.scene and c.study == "domain" and c.seeds == base.seeds[:pours[key]]
        changed = {f for f in ("box_x_m", "box_y_m", "box_z_m") if getattr(c.bed, f) != getattr(base.bed, f)}
        assert changed <= {"floor": {"box_z_m"}, "side": {"box_y_m"}, "end": {"box_x_m"}}[key.rstrip("0123456789")]
        b = c.bed
        assert b.zone_grain_d_m == base.bed.zone_grain_d_m and b.zone_y_half_m == base.bed.zone_y_half_m
        # the zone keeps its place relative to the foot: its ends to the hinge's start, its floor to the foot's
        assert b.zone_x_lo_m - c.scene.hinge_start_x_m(b) == pytest.approx(
            base.bed.zone_x_lo_m - base.scene.hinge_start_x_m(base.bed), abs=1e-9)
        assert b.estimated_depth_m() - b.zone_z_lo_m == pytest.approx(
            base.bed.estimated_depth_m() - base.bed.zone_z_lo_m, abs=1e-9)
    floor = {k: cases[k].bed.estimated_depth_m() - 0.020 for k in ("floor20", "floor40")}
    assert floor["floor20"] == pytest.approx(0.020, abs=0.5e-3) and floor["floor40"] == pytest.approx(0.040, abs=0.5e-3)
    assert cases["floor40"].bed.box_z_m > base.bed.box_z_m          # 20,800 spheres need a taller box to pour
    assert cases["side60"].bed.n_spheres == 18000 and cases["end30"].bed.n_spheres == 8500
    assert cases["end120"].bed.n_spheres == 17500 and cases["end120"].bed.box_x_m == 0.35


def test_the_views_and_floor_keys_are_refused_where_they_cannot_hold(plan_dir):
    """vtk_every_mm (the archived top views' dumps) has its range; floor_mm needs a bed recipe, not a scene_file."""
    _edit(plan_dir, "tiny", lambda d: d["cases"][0]["scene_overrides"].update(vtk_every_mm=0.1))
    with pytest.raises(ValueError, match=r"^validation/plans/tiny.json: cases\[0\] \(tiny-45-FJ-reversal\)\.scene_overrides"
                                         r"\.vtk_every_mm must be a number in \[0.25, 100\] mm, got 0.1$"):
        plans.load_plan("tiny")
    _edit(plan_dir, "tiny", lambda d: (d["cases"][0]["scene_overrides"].update(vtk_every_mm=2),
                                       d["cases"][0].update(bed_overrides={"floor_mm": 20})))
    with pytest.raises(ValueError, match=r"^validation/plans/tiny.json: cases\[0\] \(tiny-45-FJ-reversal\)\.bed_overrides"
                                         r"\.floor_mm needs a bed recipe \(bed\), not a scene_file's bed$"):
        plans.load_plan("tiny")
    _edit(plan_dir, "tiny", lambda d: d["cases"][0].pop("bed_overrides"))
    (case,) = plans.load_plan("tiny")
    assert case.scene.vtk_every_m == 0.002


def test_the_plans_flag_one_reference_case_per_design_and_the_comparison_follows_the_flag():
    """One reference case per design across the summarised plans (the open-slot set today; the closed-fold
    rebuild takes over by its flag), and experiment_comparison reads the flagged case, never a name."""
    from validation.analysis.dem_facts import reference_case
    flagged = {}
    for c in plans.summary_cases():
        if c.reference:
            flagged.setdefault(c.scene.design_name, []).append(c.name)
    assert sorted(flagged) == ["45-FJ", "45-noFJ"] and all(len(v) == 1 for v in flagged.values()), flagged
    two = {"cases": [{"name": "a", "design": "45-FJ", "reference": True},
                     {"name": "b", "design": "45-FJ", "reference": True}]}
    with pytest.raises(ValueError, match="two reference cases of 45-FJ: a, b"):
        reference_case(two, "45-FJ")
    assert reference_case({"cases": [{"name": "c", "design": "45-FJ", "reference": False}]}, "45-FJ") is None


def test_the_wall_strip_is_in_grains_of_the_bed_and_needs_an_active_zone(plan_dir):
    """active_wall_strip_grains (the sphere-loss fix) becomes FootScene.active_wall_strip_m in the bed's grain
    diameters; out of its range, or on a case without an active zone, it is refused in one line."""
    (lib10,) = [c for c in plans.load_plan("studies") if c.name.startswith("ladder-lib10-")]
    assert lib10.scene.active_wall_strip_m == 3 * lib10.bed.grain_d_m > 0
    assert all(c.scene.active_wall_strip_m == 0 for c in plans.plan("all") if c is not lib10 and c.name != lib10.name)
    _edit(plan_dir, "tiny", lambda d: d["cases"][0]["scene_overrides"].update(active_wall_strip_grains=0.5))
    with pytest.raises(ValueError, match=r"^validation/plans/tiny.json: cases\[0\] \(tiny-45-FJ-reversal\)\.scene_overrides"
                                         r"\.active_wall_strip_grains must be a number in \[1, 10\], got 0.5$"):
        plans.load_plan("tiny")
    _edit(plan_dir, "tiny", lambda d: d["cases"][0]["scene_overrides"].update(active_wall_strip_grains=3))
    with pytest.raises(ValueError, match=r"^validation/plans/tiny.json: cases\[0\] \(tiny-45-FJ-reversal\) does not "
                                         r"make a DEM run: active_wall_strip_m must be 0 without an active zone"):
        plans.load_plan("tiny")
