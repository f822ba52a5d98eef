"""The numerically hard cases listed on the FMU's documentation page, each through fmpy."""
import math
from pathlib import Path

import numpy as np
import pytest

from fmu import harness as H
from rft_model import designs as D
from rft_model import halfstroke
from rft_model import locomotion as L
from rft_model.references import value

pytestmark = pytest.mark.fmu
RTOL = 1e-9
T = value("period_45FJ_100mm_s")
COMPARED = [("x_front_m", "x_front_m"), ("x_rear_m", "x_rear_m"), ("theta_front_rad", "theta_front_rad"),
            ("theta_rear_rad", "theta_rear_rad"), ("force_front_N", "force_front_N"),
            ("force_rear_N", "force_rear_N"), ("actuator_force_N", "actuator_force_N"), ("actuator_work_J", "work_J")]


def run_vs_burrow(d, stroke, n_cycles=3, mob=0.0, version=2, n=10):
    py = L.burrow(d, stroke, T, mob, n_cycles=n_cycles, samples_per_half=n)
    r = H.simulate(version, output_interval=T / (2 * n), stop_time=n_cycles * T,
                   start_values={**H.fmu_design_params(d), "stroke_m": stroke, "mobilisation_length_m": mob})
    for fk, pk in COMPARED:
        assert np.all(np.isfinite(r[fk])), fk
        assert H.rel_err(r[fk], getattr(py, pk)) <= RTOL, (fk, stroke)
    if math.isfinite(py.translation_ratio):
        assert r["translation_ratio"][-1] == pytest.approx(py.translation_ratio, rel=RTOL, abs=1e-15)
    return r, py


@pytest.mark.parametrize("design", ["45-FJ", "60-noFJ"])
def test_reversal_at_every_partial_angle(design):
    """Strokes 1-150 mm: the feet reverse before, at and after saturation (opening distance 47/63 mm)."""
    d = D.DESIGNS[design]
    for stroke in (0.001, 0.002, 0.005, 0.010, 0.020, d.opening_distance_m, 0.080, 0.150):
        r, _ = run_vs_burrow(d, stroke, mob=0.01 if stroke > 0.05 else 0.0)
        th = np.concatenate([r["theta_front_rad"], r["theta_rear_rad"]])
        assert np.all(th >= d.theta_min_rad - 1e-15) and np.all(th <= d.theta_max_rad + 1e-15)


def test_foot_that_cannot_fold():
    """theta_max = theta_min: angles never change, forces are the constant stage forces."""
    d = D.DESIGNS["45-FJ"].with_(theta_min_rad=math.radians(30), theta_max_rad=math.radians(30))
    r, py = run_vs_burrow(d, 0.1, mob=0.0)
    assert np.all(r["theta_front_rad"] == d.theta_min_rad) and np.all(r["theta_rear_rad"] == d.theta_min_rad)
    run_vs_burrow(d, 0.03, mob=0.01)


def test_stroke_to_zero():
    d = D.DESIGNS["45-FJ"]
    for stroke in (1e-4, 1e-6):
        r, py = run_vs_burrow(d, stroke)
        # below the opening distance the closed feet anchor (1.9 N) less than they penetrate (2.2 N): the
        # reference model walks backwards, R_T -> -1 (rft_model's physics, reproduced)
        assert -1.0 - 1e-12 <= r["translation_ratio"][-1] <= 1.0
    s = H.Slave(2)
    with pytest.raises(H.FmiCallError, match=r"stroke_m must be in \[1e-09, 10\] m"):
        s.set(stroke_m=0.0)
    s.free()


def test_depth_to_zero_is_a_clear_error_never_nan():
    s = H.Slave(2)
    for depth in (0.0, 1e-310):               # 1e-310: > 0 but the force scale would underflow
        with pytest.raises(H.FmiCallError, match=r"depth_m must be in \[1e-09, 100\] m"):
            s.set(depth_m=depth)
    s.free()
    # a tiny but representable depth scales every force: R_T does not change, nothing is NaN
    r_tiny = H.simulate(2, output_interval=0.061, start_values={"depth_m": 1e-9})
    r = H.simulate(2, output_interval=0.061)
    assert np.all(np.isfinite(r_tiny["force_front_N"]))
    assert r_tiny["translation_ratio"][-1] == pytest.approx(r["translation_ratio"][-1], rel=1e-9)


def test_theta_up_to_89_9_deg_and_atanh_edge():
    d = D.DESIGNS["45-FJ"].with_deg(theta_max_deg=89.9)
    run_vs_burrow(d, 0.1, mob=0.01)
    d2 = d.with_(theta_min_rad=math.radians(89.9))      # a foot that stays at 89.9 deg: sin -> 1, v_n -> 1
    run_vs_burrow(d2, 0.05)
    s = H.Slave(2)
    with pytest.raises(H.FmiCallError, match="theta_max_rad must be in"):
        s.set(theta_max_rad=math.pi / 2)
    s.free()


def test_tie_is_deterministic_without_chatter():
    """Equal resistances at both pairs: the travel beyond the caps is split equally, every time."""
    runs = []
    for h in (0.061, 0.061, 0.61, 3.05):
        s = H.Slave(2).init(front_force_external=True, rear_force_external=True, front_force_input_N=4.0,
                            rear_force_input_N=4.0)
        out = []
        while s.t < 4 * T - 1e-9:
            s.step(min(h, 4 * T - s.t))
            out.append(s.outputs())
        s.free()
        runs.append(out[-1])
        o = out[-1]
        # each pair took half of every half-stroke: net zero motion (to roundoff of the travel sums)
        assert abs(o["x_front_m"]) < 1e-15 and abs(o["x_rear_m"]) < 1e-15 and abs(o["translation_ratio"]) < 1e-14
        assert o["actuator_work_J"] == pytest.approx(4 * 2 * 0.1 * 4.0, rel=1e-12)
    assert runs[0] == runs[1]                      # deterministic: the same steps give bitwise the same
    for k in H.OUTPUTS:
        assert runs[2][k] == pytest.approx(runs[0][k], rel=1e-12, abs=1e-15)
    # RFT front against an external rear force equal to the front's penetrating force at theta_min
    d = D.DESIGNS["45-FJ"]
    from rft_model.forces import StageForces
    F = float(StageForces(d).pair_penetrate(d.theta_min_rad))
    b = L.Burrower(d, law=halfstroke.PerPairLaw(d, 0.0, None, F))
    s = H.Slave(2).init(rear_force_external=True, rear_force_input_N=F)
    b.begin_half(+1)
    xs = []
    for j in range(1, 51):
        b.move_to(0.1 * j / 50)
        s.step_to(T / 2 * j / 50)
        o = s.outputs()
        xs.append(o["x_front_m"])
        assert o["x_front_m"] == pytest.approx(b.x_front, rel=RTOL)
        assert o["actuator_force_N"] == pytest.approx(F, rel=1e-12)        # constant: no chatter
    assert np.all(np.diff(xs) >= 0)
    s.free()


STEP_FIGURES = {}


def _outputs_after(ref):
    """reference(t): the outputs of one step of length t from ref's initialised state (kept as an FMU state)."""
    s0 = ref.get_state()

    def reference(t):
        ref.set_state(s0)
        ref.step(t, 0.0)
        return ref.outputs()
    return reference


def test_communication_steps_across_8_orders_of_magnitude():
    """Steps 1e-6 s ... 100 s give the same values at the common communication points (exact split)."""
    ref = H.Slave(2).init(mobilisation_length_m=0.01)
    reference = _outputs_after(ref)

    worst = 0.0
    for e in range(-6, 3):
        h = 10.0 ** e
        s = H.Slave(2).init(mobilisation_length_m=0.01)
        checks = []
        t_a = T / 2 - 50 * h                      # 100 steps of h across the first turning point
        if t_a > 0:
            s.step_to(t_a)
        for _ in range(100):
            s.step(h)
            checks.append((s.t, s.outputs()))
        s.step_to(round(s.t / h + 0.5) * h if h >= 1 else 61.0)
        for _ in range(3 if h >= 1 else 0):
            s.step(h)
        checks.append((s.t, s.outputs()))
        s.free()
        for t, o in checks[::7] + checks[-1:]:
            r = reference(t)
            for k in ("x_front_m", "x_rear_m", "theta_front_rad", "theta_rear_rad", "force_front_N",
                      "actuator_work_J"):
                err = abs(o[k] - r[k]) / max(abs(r[k]), 1e-6)
                worst = max(worst, err)
                assert err <= RTOL, (h, t, k, o[k], r[k])
    ref.free()
    STEP_FIGURES["max_rel_diff"] = worst
    print(f"step-size independence: max relative difference {worst:.3g}")


def test_ten_thousand_cycles_without_drift():
    s = H.Slave(2).init(stroke_m=0.1)
    rts = []
    for k in range(10_000):
        s.step_to((k + 1) * T)                   # communication points k T, as fmpy computes them
        if k % 250 == 0 or k >= 9_990 or k == 99:
            rts.append((k + 1, s.get("translation_ratio")))
    n = s.get("cycle_count")
    s.free()
    assert n == 10_000
    periodic = dict(rts)[100]                    # periodic from about cycle 60 on (burrow: cycles_to_periodic)
    drift = max(abs(v - periodic) for c, v in rts if c >= 100) / abs(periodic)
    print(f"R_T drift over 10,000 cycles: {drift:.3g} (R_T = {periodic:.12f})")
    assert drift <= 1e-9
    py = L.burrow(D.DESIGNS["45-FJ"], 0.1, T)
    assert periodic == pytest.approx(py.translation_ratio, rel=1e-9)


@pytest.mark.parametrize("version", [2, 3])
def test_get_set_state_gives_bitwise_the_same_outputs(version):
    params = {"design": "60-FJ", "mobilisation_length_m": 0.01, "stroke_m": 0.07}
    s = H.Slave(version).init(**params)
    ref = []
    for _ in range(300):
        s.step(0.061)
        ref.append(s.outputs())
    s.free()
    s = H.Slave(version).init(**params)
    for _ in range(137):
        s.step(0.061)
    state, t_state = s.get_state(), s.t
    blob = s.serialize(state)
    for _ in range(100):                       # wander off, then come back
        s.step(0.5)
    s.set_state(state)
    s.t = t_state
    again = []
    for _ in range(137, 300):
        s.step(0.061)
        again.append(s.outputs())
    assert again == ref[137:]
    s.free_state(state)
    s.free()
    other = H.Slave(version, name="other").init(design="30-noFJ")     # another instance, another design
    other.step(1.0)
    st2 = other.deserialize(blob)
    other.set_state(st2)
    other.t = t_state
    restored = []
    for _ in range(137, 300):
        other.step(0.061)
        restored.append(other.outputs())
    assert restored == ref[137:]
    other.free_state(st2)
    with pytest.raises(H.FmiCallError, match="not written by this FMU"):
        other.deserialize(blob[:-3])
    other.free()


def test_a_restored_state_brings_back_its_mode():
    s = H.Slave(3)
    fresh = s.get_state()                      # taken before initialisation
    s.init()
    s.step(1.0)
    s.set_state(fresh)
    with pytest.raises(H.FmiCallError, match="DoStep must not be called in instantiated"):
        s.step(1.0, 0.0)
    s.init(stroke_m=0.05)                      # and it can be initialised again, as a fresh instance
    s.step(1.0)
    assert s.get("extension_m") == pytest.approx(0.05 * 1.0 / 3.05)
    s.free_state(fresh)
    s.free()


def test_many_instances_share_no_state():
    designs = list(D.DESIGNS)
    solo = []
    for name in designs:
        s = H.Slave(2).init(design=name)
        for _ in range(50):
            s.step(0.2)
        solo.append(s.outputs())
        s.free()
    many = [H.Slave(2, name=f"i{i}").init(design=n) for i, n in enumerate(designs)]
    for _ in range(50):
        for s in many:
            s.step(0.2)
    assert [s.outputs() for s in many] == solo
    for s in many:
        s.free()


def test_reset_returns_to_a_fresh_instance():
    s = H.Slave(3).init(design="30-FJ", stroke_m=0.05)
    for _ in range(20):
        s.step(0.3)
    first = s.outputs()
    s.reset()
    assert s.get("stroke_m") == 0.1 and s.get("design") == H.design_index("parameters")
    s.init(design="30-FJ", stroke_m=0.05)
    for _ in range(20):
        s.step(0.3)
    assert s.outputs() == first
    s.free()


@pytest.mark.parametrize("version", [2, 3])
def test_nan_inf_and_out_of_range_values_are_refused_with_a_sentence(version):
    s = H.Slave(version)
    cases = [("theta_max_rad", float("nan"), "theta_max_rad must be finite"),
             ("l_m", float("inf"), "l_m must be finite"),
             ("theta_max_rad", 1.6, r"theta_max_rad must be in \[1e-09, 1.569050998\] rad"),
             ("w_c_m", -0.001, r"w_c_m must be in \[0, 10\] m"),
             ("period_s", 0.0, r"period_s must be in \[0.001, 1000000\] s"),
             ("mobilisation_length_m", 11.0, "mobilisation_length_m must be in"),
             ("zeta", 0.0, "zeta must be in"),
             ("orientation", 0, "orientation must be \\+1 or -1"),
             ("design", 8, "design must be in"),
             ("drive_mode", 3, "drive_mode must be in")]
    for name, value, msg in cases:
        before = s.get(name)
        with pytest.raises(H.FmiCallError, match=msg):
            s.set(**{name: value})
        assert s.get(name) == before              # the instance stays usable, the value unchanged
    s.set(theta_min_rad=0.9, theta_max_rad=0.5)
    with pytest.raises(H.FmiCallError, match=r"theta_min_rad must be in \[0, theta_max_rad"):
        s.init()
    s.free()
    # rft_model divides by a zero mobilisation slope here (ZeroDivisionError); the FMU refuses it
    s = H.Slave(version)
    s.set(w_c_m=0.0, theta_min_rad=0.0, mobilisation_length_m=0.01)
    with pytest.raises(H.FmiCallError, match="mobilisation_length_m > 0 needs a resistance at theta_min"):
        s.init()
    s.free()
    s = H.Slave(version).init(drive_mode="external", front_force_external=True)
    for name, value in (("actuator_extension_m", float("inf")), ("actuator_extension_m", float("nan")),
                        ("front_force_input_N", float("nan"))):
        with pytest.raises(H.FmiCallError, match=f"{name} must be finite"):
            s.set(**{name: value})
    s.set(actuator_extension_m=0.01)
    s.step(0.1)
    assert math.isfinite(s.get("x_front_m"))
    s.free()


@pytest.mark.parametrize("version", [2, 3])
def test_calls_out_of_order_return_errors(version):
    s = H.Slave(version)
    with pytest.raises(H.FmiCallError, match="DoStep must not be called in instantiated"):
        s.step(0.1, 0.0)
    with pytest.raises(H.FmiCallError, match="ExitInitializationMode must not be called in instantiated"):
        s._call(s.fmu.exitInitializationMode)
    s.init()
    with pytest.raises(H.FmiCallError, match="stroke_m is a fixed parameter; it can be set only before"):
        s.set(stroke_m=0.05)
    with pytest.raises(H.FmiCallError, match="x_body_m is an output"):
        s.set(x_body_m=1.0)
    with pytest.raises(H.FmiCallError, match="must not be called in step mode"):
        s._call(s.fmu.enterInitializationMode) if version == 2 else s._call(s.fmu.enterInitializationMode, None, 0.0)
    with pytest.raises(H.FmiCallError, match="differs from the FMU's time"):
        s.step(0.1, 5.0)
    s.step(0.1)
    with pytest.raises(H.FmiCallError, match="step > 0"):
        s.step(-0.1)
    s.terminate()
    with pytest.raises(H.FmiCallError, match="DoStep must not be called in terminated"):
        s.step(0.1)
    with pytest.raises(H.FmiCallError, match="no variable with value reference 999"):
        s._call(s.fmu.getReal if version == 2 else s.fmu.getFloat64, [999])
    s.free()


def test_step_over_many_turning_points_and_too_many():
    """One 100 s step over 32 turning points equals 3,278 small steps; a step over > 1e6 is refused."""
    a = H.Slave(2).init()
    a.step(100.0)
    b = H.Slave(2).init()
    while b.t < 100.0 - 1e-9:
        b.step(min(0.0305, 100.0 - b.t))
    oa, ob = a.outputs(), b.outputs()
    for k in ("x_front_m", "x_rear_m", "actuator_work_J", "translation_ratio"):
        assert oa[k] == pytest.approx(ob[k], rel=1e-12), k
    assert oa["cycle_count"] == ob["cycle_count"] == 16
    a.free(), b.free()
    c = H.Slave(2).init(period_s=1e-3)
    with pytest.raises(H.FmiCallError, match="more than 1000000 turning points"):
        c.step(600.0)
    c.free()


# ---- the DEM-calibrated law (force_law = dem_calibrated) and the series compliance -------------
from rft_model.dem_law import DemCalibratedLaw, DemLawParameters  # noqa: E402

#: the SYNTHETIC calibration of the parity tests (tests/fixtures/dem_calibrated_synthetic.json)
DEM_P = __import__("json").loads((Path(__file__).parents[1] / "fixtures" / "dem_calibrated_synthetic.json").read_text())["parameters"]


def dem_vs_burrow(p, stroke, n_cycles=3, k=None, design="45-FJ", n=10):
    d = D.DESIGNS[design]
    py = L.burrow(d, stroke, T, n_cycles=n_cycles, samples_per_half=n, compliance_n_per_m=k,
                  law=DemCalibratedLaw(d, DemLawParameters.from_dict(p)))
    r = H.simulate(2, output_interval=T / (2 * n), stop_time=n_cycles * T,
                   start_values={"design": design, "stroke_m": stroke, "force_law": "dem_calibrated",
                                 "compliance_n_per_m": k or 0.0, **H.dem_start_values(p)})
    for fk, pk in COMPARED:
        assert np.all(np.isfinite(r[fk])), fk
        assert H.rel_err(r[fk], getattr(py, pk)) <= RTOL, (fk, stroke, k)
    assert r["translation_ratio"][-1] == pytest.approx(py.translation_ratio, rel=RTOL, abs=1e-15)
    # fewer cycles than the paper's window (rft_model: NaN): the FMU gives the mean of the cycles so far
    pw = py.translation_ratio_paper_window
    if not math.isfinite(pw):
        pw = sum(c["displacement_m"] for c in py.cycles) / sum(c["stroke_m"] for c in py.cycles)
    assert r["translation_ratio_paper_window"][-1] == pytest.approx(pw, rel=RTOL, abs=1e-15)
    return r, py


def test_dem_law_without_a_ramp_d_equal_to_zero():
    """d_0 = d_inf = 0: no mobilisation ramp (K infinite), the steady curve from the first millimetre; and
    one side with, one without."""
    flat = {**DEM_P, "anchor_mobilisation_m": [0.0, 0.0, 0.02], "penetrate_mobilisation_m": [0.0, 0.0, 0.02]}
    _, py = dem_vs_burrow(flat, 0.030)
    _, ramp = dem_vs_burrow(DEM_P, 0.030)
    assert py.translation_ratio > ramp.translation_ratio        # mobilisation costs travel
    dem_vs_burrow({**DEM_P, "penetrate_mobilisation_m": [0.0, 0.0, 0.02]}, 0.100)


@pytest.mark.parametrize("stroke", [1.0, 10.0])
def test_dem_law_very_long_strokes(stroke):
    """Strokes far beyond the table (its nodes end where the angle has settled): constant force there."""
    r, py = dem_vs_burrow(DEM_P, stroke, n_cycles=2)
    assert 0.9 < py.translation_ratio < 1.0


@pytest.mark.parametrize("k", [1e9, 1.0])
def test_compliance_very_stiff_and_very_soft(k):
    """1e9 N/m: the rigid result to 1e-6; 1 N/m: the spring takes almost all of the 30 mm stroke (its force
    stays below k_s u = 0.015 N, the pairs' steady forces are about 2 N): the pairs only creep along their
    mobilisation ramps, which start from zero force (s = F / K, tens of micrometres)."""
    r, py = dem_vs_burrow(DEM_P, 0.030, k=k)
    if k > 1.0:
        _, rigid = dem_vs_burrow(DEM_P, 0.030)
        assert py.translation_ratio == pytest.approx(rigid.translation_ratio, rel=1e-6)
    else:
        assert np.max(np.abs(r["x_front_m"])) < 1e-4 and np.max(np.abs(r["x_rear_m"])) < 1e-4
        assert abs(r["translation_ratio"][-1]) < 1e-2
        assert 0.0 < np.max(np.abs(r["actuator_force_N"])) <= 0.5 * k * 0.030


def test_dem_law_with_compliance_is_independent_of_the_communication_step():
    """Steps 1e-5 s ... 100 s, and steps that hold a reversal (a turning point) inside them, give the
    values at common points of a reference stepped at T / 20 (exact split, the table fixed per half-stroke)."""
    sv = {"force_law": "dem_calibrated", "compliance_n_per_m": 3000.0, "stroke_m": 0.05, **H.dem_start_values(DEM_P)}
    ref = H.Slave(2).init(**sv)
    reference = _outputs_after(ref)

    worst = 0.0
    for h in (1e-5, 1e-3, 0.7 * T, 3.3 * T, 100.0):
        s = H.Slave(2).init(**sv)
        checks = []
        t_a = T / 2 - 5 * h                       # steps across the first turning point
        if t_a > 0:
            s.step_to(t_a)
        for _ in range(10 if h < 1e-2 else 3):
            s.step(h)
            checks.append((s.t, s.outputs()))
        s.free()
        for t, o in checks:
            r = reference(t)
            for key in ("x_front_m", "x_rear_m", "theta_front_rad", "force_front_N", "actuator_force_N",
                        "actuator_work_J", "translation_ratio_paper_window"):
                err = abs(o[key] - r[key]) / max(abs(r[key]), 1e-6)
                worst = max(worst, err)
                assert err <= RTOL, (h, t, key, o[key], r[key])
    ref.free()
    print(f"DEM law, step-size independence: max relative difference {worst:.3g}")


def test_dem_law_state_get_set_is_bitwise():
    """The per-half-stroke table travels in the FMU state: a restored state continues bitwise."""
    sv = {"force_law": "dem_calibrated", "compliance_n_per_m": 5000.0, "design": "30-FJ", **H.dem_start_values(DEM_P)}
    s = H.Slave(3).init(**sv)
    for _ in range(77):
        s.step(0.061)
    state, t_state = s.get_state(), s.t
    blob = s.serialize(state)
    ref = []
    for _ in range(60):
        s.step(0.061)
        ref.append(s.outputs())
    other = H.Slave(3, name="other").init()
    st2 = other.deserialize(blob)
    other.set_state(st2)
    other.t = t_state
    again = []
    for _ in range(60):
        other.step(0.061)
        again.append(other.outputs())
    assert again == ref
    other.free_state(st2)
    s.free_state(state)
    other.free()
    s.free()


@pytest.mark.parametrize("bad,says", [
    ({"dem_anchor_lambda_m": 0.0}, "dem_anchor_lambda_m = 0: the mobilisation length needs d_0 >= 0, d_inf >= 0 and lambda > 0"),
    ({"dem_penetrate_c0_N": 0.0}, "dem_penetrate_c0_N = 0, dem_penetrate_c1_N = -1.3: the steady force"),
    ({"dem_anchor_c1_N": -2.5}, "dem_anchor_c0_N = 2, dem_anchor_c1_N = -2.5: the steady force c0 + c1 sin(theta) must be > 0 N"),
    ({"coupling_mode": "dynamic"}, "force_law = dem_calibrated is available in the quasi-static coupling mode only"),
])
def test_invalid_dem_law_parameters_are_refused_at_initialisation(bad, says):
    """Error status, one logged line naming the value and what is allowed, no crash; the instance stays in
    initialisation, and a corrected value then initialises."""
    s = H.Slave(2)
    new = s.refused_initialisation(force_law="dem_calibrated", **{**H.dem_start_values(DEM_P), **bad})
    assert len(new) == 1 and says in new[0], new
    fix = {k: v for k, v in H.dem_start_values(DEM_P).items() if k in bad} or {"coupling_mode": "quasi_static"}
    s.set(**fix)
    s._call(s.fmu.exitInitializationMode)
    s.step(T)
    assert s.get("cycle_count") == 1 and math.isfinite(s.get("translation_ratio"))
    s.free()


@pytest.mark.parametrize("params,says", [
    ({"dem_anchor_c0_N": 2.5}, "dem_anchor_c0_N = 2.5 is not used: force_law is paper"),
    ({"coupling_mode": "dynamic", "compliance_n_per_m": 5000.0}, "compliance_n_per_m = 5000 is not used: coupling_mode is dynamic"),
    ({"force_law": "dem_calibrated", "mobilisation_length_m": 0.01, **H.dem_start_values(DEM_P)},
     "mobilisation_length_m = 0.01 is not used: force_law is dem_calibrated"),
])
def test_parameters_the_chosen_law_or_mode_does_not_use_are_warned_about(params, says):
    s = H.Slave(2, logging=True).init(**params)
    assert s.exit_status == 1 and any(says in m for m in s.messages), s.messages
    if params.get("coupling_mode") != "dynamic":
        s.step(T)
        assert s.get("cycle_count") == 1
    s.free()
