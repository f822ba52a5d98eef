"""Tests of the reduced-order RFT model (rft_model/): each number is computed from the model."""
import json
import math
import subprocess
import sys

import numpy as np
import pytest

from rft_model import designs as D
from rft_model.forces import StageForces, stage_path
from rft_model.headlines import TOLERANCES, read_golden
from rft_model.kinematics import fit_closing, fit_opening
from rft_model.locomotion import Burrower, burrow, drive
from rft_model.media import F1_OVER_F23, GLASS_BEADS, alpha_x, f_1, f_23
from rft_model.references import published, value
from rft_model.workmap import PAPER_OPTIMUM_60MM_DEG, optimum_theta_max, work_map

DEG = math.pi / 180


# --- media --------------------------------------------------------------------------------------
def test_treers_functions_are_normalised():
    assert abs(f_1(0.0)) < 1e-3 and abs(f_23(0.0)) < 1e-3
    assert abs(f_1(1.0) - 1) < 1e-3 and abs(f_23(1.0) - 1) < 1e-3


def test_f23_stays_finite_at_the_edge_of_atanh():
    v = np.array([-1.0, 0.0, 1.0, 1.0 + 1e-12, 2.0])
    assert np.all(np.isfinite(f_23(v))) and np.all(np.isfinite(f_1(v)))


def test_alpha_x_of_a_vertical_plate_is_0370_zeta():
    zeta = GLASS_BEADS.zeta
    assert alpha_x(math.pi / 2, 0.0, zeta) == pytest.approx(0.370e6 * zeta, rel=1e-12)  # N/m^3
    assert GLASS_BEADS.alpha_x_N_per_m3 == pytest.approx(0.370e6 * 0.33, rel=1e-12)


# --- stage forces -------------------------------------------------------------------------------
@pytest.mark.parametrize("name", list(D.DESIGNS))
def test_closed_foot_penetrating_meets_less_than_open_foot_anchoring(name):
    F = StageForces(D.design(name))
    assert F.RF4_N < F.RF2_N
    d = D.design(name)
    assert F.plate_penetrate(d.theta_min_rad) < F.plate_anchor(d.theta_max_rad)


def test_closing_force_tends_to_intruder_plus_tangential_drag():
    F = StageForces(D.design("45-FJ"))
    limit = F.intruder_N + 2 * F.plate_N * F1_OVER_F23 * f_1(1.0)
    assert F.pair_penetrate(1e-9) == pytest.approx(limit, rel=1e-7)
    assert F.pair_penetrate(1e-3) > F.pair_penetrate(1e-9)  # grows as the plates open


def test_force_scale_of_the_reference_convention():
    # docs/references.md, "Angle convention": zeta 0.33, depth 5 cm -> closed (10 deg) about 2.2 N,
    # open (45 deg) about 5.8 N.
    F = StageForces(D.design("45-FJ"))
    assert F.pair_penetrate(10 * DEG) == pytest.approx(2.2, abs=0.05)
    assert F.pair_anchor(45 * DEG) == pytest.approx(5.8, abs=0.05)


def test_penetrating_and_anchoring_forces_meet_at_90_deg():
    F = StageForces(D.design("45-FJ"))
    assert F.pair_penetrate(math.pi / 2) == pytest.approx(float(F.pair_anchor(math.pi / 2)), rel=1e-3)


# --- kinematics ---------------------------------------------------------------------------------
def test_45FJ_kinematics_hits_the_published_points():
    d = D.design("45-FJ")
    k = d.kinematics()
    d_open, d_close = value("open_distance_45FJ_mm"), value("close_distance_45FJ_mm")      # Sec. 4.2
    assert k.theta_open(d_open) == pytest.approx(45 * DEG, abs=1e-12)             # open after d_open
    assert k.theta_open(d_open - 0.001) < 45 * DEG
    assert k.theta_close(d_close) == pytest.approx(value("theta_min_FJ_deg") + 1 * DEG, abs=1e-9)   # within 1 deg
    assert np.all(np.diff(k.theta_open(np.linspace(0, 0.2, 400))) >= 0)  # saturates, never falls back


@pytest.mark.parametrize("theta_rev_deg", [12.0, 20.0, 33.3, 44.0])
def test_reversal_at_a_partial_angle_continues_without_a_jump(theta_rev_deg):
    k = D.design("45-FJ").kinematics()
    th = theta_rev_deg * DEG
    assert float(k.closed(th, 0.0)) == pytest.approx(th, abs=1e-12)
    assert float(k.opened(th, 0.0)) == pytest.approx(th, abs=1e-12)
    assert float(k.closed(th, 1e-6)) < th < float(k.opened(th, 1e-6))


def test_fit_recovers_the_coefficients_of_synthetic_data():
    k = D.design("45-FJ").kinematics()
    x = np.linspace(0, 0.1, 60)
    synthetic_open = k.theta_open(x)
    c, res = fit_opening(x, synthetic_open, k.theta_max)
    assert res < 1e-6 and np.allclose(c, k.O, rtol=1e-3)
    synthetic_close = k.theta_close(x)
    c, res = fit_closing(x, synthetic_close)
    assert res < 1e-4
    noisy = synthetic_close + np.random.default_rng(1).normal(0, 0.01, x.size)
    _, res = fit_closing(x, noisy)
    assert 0.005 < res < 0.02     # the residual reports the scatter


# --- work map (Fig. 11) -------------------------------------------------------------------------
def test_work_map_has_an_interior_optimum_that_grows_with_stroke():
    th = np.linspace(20, 80, 121)
    strokes = [40, 50, 60, 70, 80]
    best, interior, _ = optimum_theta_max(th, strokes)
    assert interior.all()
    assert np.all(np.diff(best) > 0)
    best60 = best[strokes.index(60)]
    print(f"optimum theta_max at 60 mm: model {best60:.1f} deg, paper about {PAPER_OPTIMUM_60MM_DEG:.0f} deg")
    # the value itself is pinned by the golden file (tests/test_rft_headlines.py); here: the coarse grid
    # (0.5 deg) and the golden's fine grid (0.1 deg) agree after the parabola refinement
    golden60 = read_golden()["work_map"]["optimum_theta_max_at_60mm"]["value"]
    assert best60 == pytest.approx(golden60, abs=TOLERANCES["deg"])


def test_theta_max_60_beats_45_at_a_120mm_stroke():
    W = work_map([45.0, 60.0], [120.0])
    assert W[1, 0] > W[0, 0]


# --- free locomotion ----------------------------------------------------------------------------
class _EqualConstantResistance:
    """Test-only force law: one direction-independent resistance for both pairs (a tie at every instant)."""

    class _Half:
        cap, s_cap = 3.0, 0.0

        def envelope(self, s): return self.cap
        def s_of_force(self, F, at_cap=False): return 0.0
        def force(self, s): return self.cap
        def theta_at(self, s): return 0.3
        def work(self, s): return self.cap * s
        def end_state(self, st, s): return st

    def start(self, state, direction, orientation):
        return self._Half()


def test_equal_direction_independent_resistance_moves_nothing():
    r = burrow(D.design("45-FJ"), 0.1, law=_EqualConstantResistance(), n_cycles=5)
    assert abs(r.translation_ratio) < 1e-9
    # split symmetrically at every instant: front and rear mirror each other
    assert np.max(np.abs(r.x_front_m + r.x_rear_m)) < 1e-15


@pytest.mark.parametrize("dm", [0.0, 0.010])
def test_feet_turned_around_drive_backwards_by_the_same_amount(dm):
    d = D.design("45-FJ")
    fwd = burrow(d, 0.1, mobilisation_m=dm, n_cycles=12)
    back = burrow(d, 0.1, mobilisation_m=dm, n_cycles=12, orientation=-1)
    assert fwd.translation_ratio > 0
    assert back.translation_ratio == pytest.approx(-fwd.translation_ratio, rel=1e-12)
    assert np.allclose(back.x_body_m, -fwd.x_body_m, rtol=0, atol=1e-15)


@pytest.mark.parametrize("stroke_m", [0.03, 0.1])
def test_mobilisation_lowers_RT_as_dm_grows(stroke_m):
    d = D.design("45-FJ")
    rts = [burrow(d, stroke_m, mobilisation_m=dm).translation_ratio for dm in (0.005, 0.010, 0.020)]
    assert rts[0] > rts[1] > rts[2]


def test_longer_stroke_gives_higher_RT_for_45FJ():
    d = D.design("45-FJ")
    assert burrow(d, 0.1).translation_ratio > burrow(d, 0.03).translation_ratio


def test_translation_ratio_is_a_physical_fraction_for_every_design():
    for name, d in D.DESIGNS.items():
        for s in (0.03, 0.1):
            r = burrow(d, s)
            assert r.cycles_to_periodic is not None, name
            assert -1.0 <= r.translation_ratio <= 1.0 + 1e-12
            assert min(r.cycles[-1]["work_J"], r.cycles[0]["work_J"]) > 0


def test_first_half_stroke_split_equals_the_analytic_ratchet():
    # Both pairs closed; in extension the rear anchors and opens exactly until its Eq. 2 force meets the
    # front's Eq. 4 force at theta_min, then the front takes the rest.
    d = D.design("45-FJ")
    k, F = d.kinematics(), StageForces(d)
    th_star = F.pair_anchor_inverse(F.RF4_N)
    s_rear = k.opening_distance_to(d.theta_min_rad, th_star)
    b = Burrower(d)
    b.move_to(0.1)
    assert b.sr == pytest.approx(s_rear, rel=1e-12)
    assert b.sf == pytest.approx(0.1 - s_rear, rel=1e-12)
    assert b.force == pytest.approx(F.RF4_N, rel=1e-12)


@pytest.mark.parametrize("dm", [0.0, 0.012])
def test_result_does_not_depend_on_the_steps_taken(dm):
    d = D.design("60-FJ")
    def tri(n):
        up = np.linspace(0, 0.08, n + 1)[1:]
        return np.tile(np.concatenate([up, up[::-1] - 0.08 / n]), 3)
    a, b = drive(d, tri(3), dm), drive(d, tri(997), dm)
    for key in ("x_front_m", "x_rear_m", "theta_front_rad", "work_J"):
        assert a[key][-1] == pytest.approx(b[key][-1], rel=1e-12, abs=1e-15)


def test_a_foot_that_cannot_fold_still_gives_a_finite_answer():
    d = D.design("45-FJ").with_(theta_min_rad=45 * DEG)
    r = burrow(d, 0.05, n_cycles=4)
    assert math.isfinite(r.translation_ratio) and np.all(np.isfinite(r.x_body_m))


# --- bad input ----------------------------------------------------------------------------------
@pytest.mark.parametrize("change, word", [
    ({"l_m": -0.01}, "l_m"),
    ({"theta_max_rad": 90 * DEG}, "theta_max_deg"),
    ({"theta_min_rad": 50 * DEG}, "theta_min_deg"),
    ({"depth_m": 0.0}, "depth_m"),
    ({"h_m": float("nan")}, "h_m"),
])
def test_bad_design_values_name_the_parameter_and_its_range(change, word):
    with pytest.raises(ValueError, match=word) as e:
        D.design("45-FJ").with_(**change)
    assert "must be in" in str(e.value)


def test_bad_stroke_is_refused():
    with pytest.raises(ValueError, match="stroke_m must be in"):
        burrow(D.design("45-FJ"), 0.0)
    with pytest.raises(ValueError, match="stroke_m"):
        burrow(D.design("45-FJ"), -0.1)


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "rft_model", *args], capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize("args", [
    ["burrow", "--stroke-mm", "-5"],
    ["burrow", "--stroke-mm", "100", "--design", "99-FJ"],
    ["burrow", "--stroke-mm", "inf"],
    ["burrow", "--stroke-mm", "100", "--mobilisation-mm", "-1"],
    ["work-map", "--stroke-mm", "0"],
    ["work-map", "--stroke-mm", "60", "--theta-max-to-deg", "95"],
])
def test_cli_bad_input_is_one_line_and_status_2(args):
    p = _cli(*args)
    assert p.returncode == 2
    assert p.stdout == "" and len(p.stderr.strip().splitlines()) == 1 and "Traceback" not in p.stderr


def test_cli_prints_the_documented_json():
    wm = json.loads(_cli("work-map", "--stroke-mm", "60", "--json").stdout)
    golden60 = read_golden()["work_map"]["optimum_theta_max_at_60mm"]["value"]
    assert wm["optimal_theta_max_deg"] == pytest.approx(golden60, abs=TOLERANCES["deg"]) and wm["optimum_inside_grid"]
    assert wm["paper_optimal_theta_max_deg"] == published("workmap_optimum_60mm_deg").value
    b = json.loads(_cli("burrow", "--design", "45-FJ", "--stroke-mm", "100", "--json").stdout)
    assert 0 < b["translation_ratio"] <= 1 and b["cycles_to_periodic"] >= 1
    m = json.loads(_cli("burrow", "--stroke-mm", "100", "--mobilisation-mm", "10", "--json").stdout)
    assert m["translation_ratio"] < b["translation_ratio"]


def test_stage_path_reversal_is_continuous_in_angle():
    p = stage_path(D.design("45-FJ"), "reversal", 0.1, n=401, reverse_at_m=0.03)
    assert np.max(np.abs(np.diff(p["theta_rad"]))) < 1 * DEG


def test_mobilisation_without_any_closed_resistance_is_refused():
    d = D.design("45-FJ").with_(w_c_m=0.0, theta_min_rad=0.0)
    with pytest.raises(ValueError, match="mobilisation_m > 0 needs a resistance"):
        burrow(d, 0.1, mobilisation_m=0.01)
    assert math.isfinite(burrow(d, 0.1, n_cycles=3).translation_ratio)   # without mobilisation it runs
