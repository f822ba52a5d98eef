"""in.foot's list of leg lengths and the locked hinge, on the tiny bed (real LIGGGHTS)."""
from dataclasses import replace

import numpy as np
import pytest

from validation.analysis import dem_facts
from validation.run.liggghts import run_scene
from validation.spec.dem import TINY_BED, FootScene
from validation.spec.plans import shipped_dem_scene

#: The tiny reversal of the tests and `make dem-smoke` (validation/scenes/45FJ_reversal_tiny.json).
TINY_SCENE, _ = shipped_dem_scene("45FJ_reversal_tiny")
LEGS_M = (0.012, 0.024, 0.006)


@pytest.fixture(scope="module")
def locked(tmp_path_factory, tiny_bed):
    scene = replace(TINY_SCENE, legs_m=LEGS_M, hinge_locked=True, theta_start_deg=25.0)
    return run_scene(scene, TINY_BED, tmp_path_factory.mktemp("legs"), progress=False)


def test_legs_of_different_lengths_alternate_and_end_where_they_add_up(locked):
    df = locked
    ends_mm = np.cumsum(LEGS_M) * 1e3
    assert df["displacement_mm"].iloc[-1] == pytest.approx(ends_mm[-1], abs=0.3)
    for k, (lo, hi) in enumerate(zip(np.r_[0.0, ends_mm[:-1]], ends_mm)):
        leg = df[df["leg"] == k]
        assert leg["displacement_mm"].min() >= lo - 0.3 and leg["displacement_mm"].max() <= hi + 0.3
    # x of the hinge: -12 mm (opening, -x), then +24 mm, then -6 mm: ends at +6 mm
    x_end = [float(df[df["leg"] == k]["x_mm"].iloc[-1]) for k in range(3)]
    np.testing.assert_allclose(x_end, [-12.0, 12.0, 6.0], atol=0.3)


def test_a_locked_hinge_holds_its_angle_and_the_force_changes_sign(locked):
    df = locked
    np.testing.assert_allclose(df[["theta_left_deg", "theta_right_deg"]].to_numpy(), 25.0, atol=1e-6)
    f0 = df[df["leg"] == 0]["force_x_total_N"].iloc[-5:].mean()
    f1 = df[df["leg"] == 1]["force_x_total_N"].iloc[-5:].mean()
    assert f0 > 0 > f1                  # resists -x while anchoring, +x while penetrating


def test_bad_leg_lists_are_refused():
    for legs, match in (((0.012,) * 9, "legs_m must be a list of 1 to 8"), ((0.0005,), r"legs_m\[0\]"),
                        ((0.05, 0.1), "excursion")):
        with pytest.raises(ValueError, match=match):
            replace(TINY_SCENE, legs_m=legs).validate(TINY_BED)
    with pytest.raises(ValueError, match="n_reversals must be len"):
        FootScene(legs_m=(0.01, 0.01), n_reversals=3).validate(TINY_BED)
    with pytest.raises(ValueError, match="hinge_locked needs the deck hinge"):
        replace(TINY_SCENE, hinge_locked=True, hinge="library-overdamped").validate(TINY_BED)


def test_the_locked_foot_resists_both_ways_in_fresh_grains(locked):
    """The calibration facts of a locked run: past 20 mm of fresh travel a locked foot resists
    its motion in either direction, so both steady resistances are positive.  The tiny legs reach no fresh
    grains 20 mm out, so the window is shortened here to 3 mm."""
    scene = replace(TINY_SCENE, legs_m=LEGS_M, hinge_locked=True, theta_start_deg=25.0)
    assert "opening_distance_mm" not in dem_facts.run_facts(locked, scene)
    facts = dem_facts.locked_facts(locked, scene, steady_after_mm=3.0)
    assert facts["theta_locked_deg"] == pytest.approx(25.0, abs=1e-6)
    assert facts["force_anchoring_steady_N"] > 0 and facts["force_penetrating_steady_N"] > 0


def test_a_run_records_its_own_cpu_time_and_peak_memory(locked):
    """wait4(2) on the LIGGGHTS child: one rank cannot use more CPU than its wall time, and a LIGGGHTS process
    with a bed loaded holds tens of MB (the figures the cost ladder reports)."""
    cpu, wall = locked.attrs["cpu_s"], locked.attrs["wall_s"]
    assert 0 < cpu <= wall * 1.05
    assert 10.0 < locked.attrs["peak_rss_mb"] < 4096.0
