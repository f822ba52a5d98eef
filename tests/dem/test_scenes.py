"""DEM physics on the tiny scene with the real LIGGGHTS (Kim et al. 2023, Sec. 2.1, 3.3.2, 4.2).

One tiny bed (cached, shared) and four runs per session: the opening-then-reversal scene (in-deck hinge; the
quick suite's own DEM run of it, tests/conftest.py tiny_reversal, made once and shared with the quick suite),
then, two at a time, the same opening with the library-loop hinge (same overdamped law, then the inertial law
with state between steps), and the bare intruder.
"""
from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import replace

import numpy as np
import pytest

from validation.analysis import compare as analysis
from validation.run.liggghts import run_scene
from validation.spec.dem import TINY_BED
from validation.spec.plans import shipped_dem_scene

#: The tiny reversal of the tests and `make dem-smoke` (validation/scenes/45FJ_reversal_tiny.json).
TINY_SCENE, _ = shipped_dem_scene("45FJ_reversal_tiny")

pytestmark = pytest.mark.dem

LIB_STROKE_M = 0.020
BARE_STROKE_M = 0.012
INERTIAL_STROKE_M = 0.010


@pytest.fixture(scope="session")
def tiny_runs(tmp_path_factory, tiny_reversal):          # tests/conftest.py: the bed and the reversal, made once
    out = tmp_path_factory.mktemp("dem")
    assert tiny_reversal.attrs["scene"] == TINY_SCENE.as_dict()            # the scene this module describes
    scenes = {
        # shifted so that it starts where the reversal scene starts (the path is centred on its stroke)
        "library": replace(TINY_SCENE, drive="opening", n_reversals=0, stroke_m=LIB_STROKE_M,
                           x_offset_m=0.5 * (TINY_SCENE.stroke_m - LIB_STROKE_M), hinge="library-overdamped"),
        "inertial": replace(TINY_SCENE, drive="opening", n_reversals=0, stroke_m=INERTIAL_STROKE_M,
                            x_offset_m=0.5 * (TINY_SCENE.stroke_m - INERTIAL_STROKE_M), hinge="library-inertial"),
        "bare": replace(TINY_SCENE, drive="opening", n_reversals=0, stroke_m=BARE_STROKE_M, plates=False),
    }
    with ThreadPoolExecutor(max_workers=2) as pool:          # a hang guard, not a timing: 1200 s per run
        futures = {k: pool.submit(run_scene, s, TINY_BED, out / k, timeout_s=1200, progress=False)
                   for k, s in scenes.items()}
        return {"reversal": tiny_reversal} | {k: f.result() for k, f in futures.items()}


def test_table_has_units_and_rows_every_half_mm(tiny_runs):
    df = tiny_runs["reversal"]
    for col in ("time_s", "displacement_mm", "theta_left_deg", "theta_right_deg", "force_x_plate_left_N",
                "force_x_plate_right_N", "force_x_intruder_N", "force_x_total_N", "hinge_torque_left_Nm",
                "hinge_torque_right_Nm"):
        assert col in df.columns
    assert np.diff(df["displacement_mm"]).max() <= 0.5 + 1e-9
    assert df["displacement_mm"].iloc[-1] == pytest.approx(2 * TINY_SCENE.stroke_m * 1e3, abs=0.5)
    assert (df["n_spheres"] == df.attrs["n_spheres"]).all()          # no sphere left the box
    assert df.attrs["n_spheres"] <= 2000


def test_opening_rises_and_saturates_at_theta_max(tiny_runs):
    df = tiny_runs["reversal"]
    theta_max = TINY_SCENE.foot.theta_max_deg
    leg0 = df[df["leg"] == 0]
    theta = analysis.smooth(analysis.mean_theta_deg(leg0), leg0, 2.0).to_numpy()
    # monotone within noise: never more than 2 deg below the largest angle reached so far
    assert (np.maximum.accumulate(theta) - theta).max() < 2.0
    assert theta[-1] > TINY_SCENE.theta_start + 15.0
    assert np.isfinite(analysis.opening_distance_mm(leg0, theta_max))           # reaches theta_max - 1 deg
    both = leg0[["theta_left_deg", "theta_right_deg"]].to_numpy()
    assert both.max() <= theta_max + 0.5                                           # the membrane stop holds
    opened = leg0["displacement_mm"] >= analysis.opening_distance_mm(leg0, theta_max)
    assert both[opened.to_numpy()].min() >= theta_max - 3.0                        # and stays open


def test_closing_after_reversal_falls_toward_closed_limit(tiny_runs):
    df = tiny_runs["reversal"]
    leg1 = df[df["leg"] == 1]
    theta = analysis.smooth(analysis.mean_theta_deg(leg1), leg1, 2.0).to_numpy()
    assert theta[-1] < theta[0] - 5.0
    # falling within noise: never more than 2 deg above the smallest angle reached so far
    assert (theta - np.minimum.accumulate(theta)).max() < 2.0
    assert theta[-1] >= TINY_SCENE.theta_closed_deg - 0.5


def test_force_changes_sign_at_reversal(tiny_runs):
    fig = analysis.reversal_figures(tiny_runs["reversal"])
    assert fig["force_sign_change_at_reversal"]
    assert fig["force_before_reversal_N"] > 0 > fig["force_steady_after_reversal_N"]   # resists -x, then +x
    assert np.isfinite(fig["mobilisation_length_mm"])


def test_bare_intruder_feels_less_than_open_pair(tiny_runs):
    bare = tiny_runs["bare"]
    assert (bare["force_x_plate_left_N"] == 0).all() and (bare["force_x_plate_right_N"] == 0).all()
    f_bare = bare["force_x_total_N"].iloc[len(bare) // 2:].mean()
    leg0 = tiny_runs["reversal"][tiny_runs["reversal"]["leg"] == 0]
    f_open = leg0["force_x_total_N"].iloc[-len(leg0) // 5:].mean()
    assert 0 < f_bare < 0.7 * f_open


def test_library_loop_hinge_matches_in_deck_hinge(tiny_runs):
    """Same overdamped law stepped from Python through libliggghts: same theta(x) within noise."""
    lib = tiny_runs["library"]
    deck = tiny_runs["reversal"]
    deck = deck[deck["displacement_mm"] <= lib["displacement_mm"].iloc[-1] + 1e-9]
    n = min(len(lib), len(deck))
    diff = (analysis.mean_theta_deg(lib).to_numpy()[:n] - analysis.mean_theta_deg(deck).to_numpy()[:n])
    rise = analysis.mean_theta_deg(deck).iloc[n - 1] - analysis.mean_theta_deg(deck).iloc[0]
    assert rise > 5.0
    assert np.abs(diff).mean() < 1.5
    assert np.abs(diff).max() < 4.0
    assert lib.attrs["hinge_timing"]["n_steps"] > 0


def test_inertial_library_hinge_opens_and_respects_the_stop(tiny_runs):
    """Plate inertia from the 470 kg/m3 body density (Sec. 3.3.2) with damping, stepped through libliggghts."""
    lib = tiny_runs["inertial"]
    deck = tiny_runs["reversal"]
    theta = analysis.mean_theta_deg(lib).to_numpy()
    assert theta[-1] > theta[0] + 3.0
    assert lib[["theta_left_deg", "theta_right_deg"]].to_numpy().max() <= TINY_SCENE.foot.theta_max_deg + 0.5
    n = len(lib)
    assert np.abs(theta - analysis.mean_theta_deg(deck).to_numpy()[:n]).mean() < 3.0


def test_smoke_summary_has_the_documented_figures(tiny_runs):
    from validation.studies.dem_runs import smoke_summary
    s = smoke_summary(tiny_runs["reversal"], TINY_SCENE)
    for key in ("theta_start_deg", "theta_end_of_opening_deg", "theta_overshoot_deg", "opening_distance_mm",
                "force_sign_change_at_reversal", "n_spheres", "wall_s", "particle_steps_per_s"):
        assert key in s
    assert 0 <= s["theta_overshoot_deg"] <= 0.5
    assert s["force_sign_change_at_reversal"] is True
    assert s["particle_steps_per_s"] > 1e5
