"""The FMUs reproduce rft_model to 1e-9 relative: six designs x strokes 10-150 mm x mobilisation off/on
(through fmpy.simulate_fmu, a co-simulation with communication points on burrow()'s samples), the
external drive against locomotion.drive(), the external-force law, and the preset override rule."""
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
PERIOD = value("period_45FJ_100mm_s")
N_CYCLES = 8
STROKES_M = (0.010, 0.030, 0.060, 0.100, 0.150)
PAIRS = [("x_front_m", "x_front_m"), ("x_rear_m", "x_rear_m"), ("theta_front_rad", "theta_front_rad"),
         ("theta_rear_rad", "theta_rear_rad"), ("force_front_N", "force_front_N"), ("force_rear_N", "force_rear_N"),
         ("actuator_force_N", "actuator_force_N"), ("actuator_work_J", "work_J"),
         ("extension_m", "actuator_extension_m")]
WORST = {}


def compare_run(version, design, stroke, mob):
    py = L.burrow(D.DESIGNS[design], stroke, PERIOD, mob, n_cycles=N_CYCLES)
    r = H.simulate(version, output_interval=PERIOD / 100, stop_time=N_CYCLES * PERIOD,
                   start_values={"design": design, "stroke_m": stroke, "period_s": PERIOD,
                                 "mobilisation_length_m": mob})
    assert len(r) == len(py.t_s)
    np.testing.assert_allclose(r["time"], py.t_s, rtol=1e-12, atol=1e-12)
    errs = {fk: H.rel_err(r[fk], getattr(py, pk)) for fk, pk in PAIRS}
    errs["translation_ratio"] = abs(r["translation_ratio"][-1] - py.translation_ratio) / abs(py.translation_ratio)
    errs["mean_power_W"] = abs(r["mean_power_W"][-1] - py.mean_power_W) / abs(py.mean_power_W)
    assert r["cycle_count"][-1] == N_CYCLES == len(py.cycles)
    key = max(errs, key=errs.get)
    WORST[(version, design, stroke, mob)] = (key, errs[key])
    return errs


@pytest.mark.parametrize("mob", [0.0, 0.010])
@pytest.mark.parametrize("design", list(D.DESIGNS))
def test_triangle_drive_matches_rft_model(design, mob):
    """Positions, angles, forces, work and R_T, every communication point of 8 cycles, 5 strokes."""
    for stroke in STROKES_M:
        errs = compare_run(2, design, stroke, mob)
        bad = {k: v for k, v in errs.items() if not v <= RTOL}
        assert not bad, f"{design} stroke {stroke} mob {mob}: {bad}"


@pytest.mark.parametrize("design,stroke,mob", [("45-FJ", 0.100, 0.0), ("60-noFJ", 0.030, 0.010),
                                               ("30-FJ", 0.150, 0.010)])
def test_fmi3_matches_rft_model(design, stroke, mob):
    errs = compare_run(3, design, stroke, mob)
    assert max(errs.values()) <= RTOL, errs


def test_fmi2_and_fmi3_are_bitwise_equal():
    sv = {"design": "45-noFJ", "stroke_m": 0.06, "mobilisation_length_m": 0.01}
    r2 = H.simulate(2, output_interval=0.061, start_values=sv)
    r3 = H.simulate(3, output_interval=0.061, start_values=sv)
    for k in H.OUTPUTS:
        assert np.array_equal(r2[k], r3[k]), k


@pytest.mark.parametrize("mob", [0.0, 0.010])
def test_external_drive_matches_drive(mob):
    """An arbitrary extension path (reversals at partial strokes, pauses) against locomotion.drive()."""
    d = D.DESIGNS["45-FJ"]
    t = np.linspace(0.0, 30.0, 1501)
    ext = 0.05 * np.sin(2 * np.pi * t / 7.0) ** 2 + 0.02 * np.sin(2 * np.pi * t / 2.3) + 0.01 * t / 30
    ext[200:260] = ext[200]                                  # a pause
    ext[0] = 0.0
    py = L.drive(d, ext, mobilisation_m=mob)
    rows = _external_drive_against(py, ext, 0.02, drive_mode="external", mobilisation_length_m=mob)
    assert rows[-1]["cycle_count"] == len(py["cycles"]) > 1
    c = py["cycles"][-1]
    assert rows[-1]["translation_ratio"] == pytest.approx(c["displacement_m"] / c["stroke_m"], rel=RTOL)
    assert rows[-1]["cycle_work_J"] == pytest.approx(c["work_J"], rel=RTOL)
    # mean power of the last cycle: its work over its duration (between the steps that started cycles)
    t_inc = [0.02 * (i + 1) for i in range(1, len(rows)) if rows[i]["cycle_count"] != rows[i - 1]["cycle_count"]]
    assert rows[-1]["mean_power_W"] == pytest.approx(c["work_J"] / (t_inc[-1] - t_inc[-2]), rel=1e-9)


def _external_drive_against(py: dict, ext, h: float, **start_values) -> list[dict]:
    """The FMU driven by the extension path ext (one doStep of h per value) against locomotion.drive()'s
    result py on the same path: every output to RTOL at every step; the FMU's rows."""
    s = H.Slave(2).init(**start_values)
    rows = []
    for e in ext:
        s.set(actuator_extension_m=float(e))
        s.step(h)
        rows.append(s.outputs())
    s.free()
    for fk, pk in [("x_front_m", "x_front_m"), ("x_rear_m", "x_rear_m"), ("theta_front_rad", "theta_front_rad"),
                   ("theta_rear_rad", "theta_rear_rad"), ("force_front_N", "force_front_N"),
                   ("force_rear_N", "force_rear_N"), ("actuator_force_N", "actuator_force_N"),
                   ("actuator_work_J", "work_J")]:
        assert H.rel_err([r[fk] for r in rows], py[pk]) <= RTOL, fk
    return rows


def test_reversed_orientation_matches_rft_model():
    """orientation = -1: both pairs turned round (the burrower walks the other way)."""
    d = D.DESIGNS["45-FJ"]
    py = L.burrow(d, 0.08, PERIOD, 0.01, n_cycles=4, orientation=-1)
    r = H.simulate(2, output_interval=PERIOD / 100, stop_time=4 * PERIOD,
                   start_values={"orientation": -1, "stroke_m": 0.08, "mobilisation_length_m": 0.01})
    for fk, pk in PAIRS:
        assert H.rel_err(r[fk], getattr(py, pk)) <= RTOL, fk
    assert r["translation_ratio"][-1] == pytest.approx(py.translation_ratio, rel=RTOL) and py.translation_ratio < 0


@pytest.mark.parametrize("front,rear", [(None, 3.0), (2.5, None), (4.0, 4.0)])
def test_external_force_law_matches_rft_model(front, rear):
    """A pair coupled to an external force (e.g. DEM) against Burrower with the same half-stroke law."""
    d = D.DESIGNS["45-FJ"]
    b = L.Burrower(d, law=halfstroke.PerPairLaw(d, 0.0, front, rear))
    T, stroke, n = PERIOD, 0.1, 50
    s = H.Slave(2).init(front_force_external=front is not None, rear_force_external=rear is not None,
                        front_force_input_N=front or 0.0, rear_force_input_N=rear or 0.0)
    _lockstep(b, s, stroke, T, n)


def _lockstep(b, s, stroke, period, n, cycles=3):
    """Drive rft_model's Burrower b and the FMU s (internal drive, the same stroke and period) through the
    same triangle, n points per half-stroke; every output to RTOL at each point, then R_T."""
    for k in range(cycles):
        for half, sign in ((0, +1), (1, -1)):
            b.begin_half(sign)
            for j in range(1, n + 1):
                b.move_to(stroke * j / n if sign > 0 else stroke * (n - j) / n)
                s.step_to(period * (2 * k + half + j / n) / 2)
                o = s.outputs()
                for fk, pv in (("x_front_m", b.x_front), ("x_rear_m", b.x_rear), ("force_front_N", b.force_front),
                               ("force_rear_N", b.force_rear), ("actuator_force_N", b.force),
                               ("theta_front_rad", b.theta_front), ("actuator_work_J", b.work)):
                    assert o[fk] == pytest.approx(pv, rel=RTOL, abs=1e-12), (fk, k, half, j)
    b.begin_half(+1)
    assert s.outputs()["translation_ratio"] == pytest.approx(b.translation_ratio, rel=RTOL, abs=1e-15)
    s.free()


def test_named_design_uses_its_table_and_warns_about_ignored_parameters():
    """design = a named design uses that design's table; a design parameter set to another value than its
    start value is then not used, and the end of initialisation says so (status Warning, logged)."""
    d60 = D.DESIGNS["60-noFJ"]
    want = L.burrow(d60, 0.06, PERIOD, n_cycles=4).translation_ratio
    for order in ("design first", "parameter first"):
        s = H.Slave(2)
        if order == "design first":
            s.set(design="60-noFJ", depth_m=0.03)
        else:
            s.set(depth_m=0.03, design="60-noFJ")
        assert s.get("depth_m") == 0.03 and s.get("theta_max_rad") == D.DESIGNS["45-FJ"].theta_max_rad
        s.set(stroke_m=0.06)
        s._call(s.fmu.setupExperiment, None, 0.0)
        s._call(s.fmu.enterInitializationMode)
        n = len(s.messages)
        assert s._call(s.fmu.exitInitializationMode) == 1            # fmi2Warning
        assert any("design = 60-noFJ uses that design's table values" in m and "depth_m" in m
                   for m in s.messages[n:]), s.messages[n:]
        s.step(4 * PERIOD)
        assert s.get("translation_ratio") == pytest.approx(want, rel=RTOL)
        s.free()
    # design = parameters (the default) uses them
    s = H.Slave(2).init(**H.fmu_design_params(d60.with_(depth_m=0.03)), stroke_m=0.06)
    s.step(4 * PERIOD)
    assert s.get("translation_ratio") == pytest.approx(L.burrow(d60.with_(depth_m=0.03), 0.06, PERIOD, n_cycles=4)
                                                       .translation_ratio, rel=RTOL)
    s.free()


def test_design_parameters_reproduce_a_custom_design():
    """Every design quantity is a parameter: a design that is no preset (theta_max 50 deg, l 25 mm)."""
    d = D.DESIGNS["45-FJ"].with_deg(theta_max_deg=50.0, l_m=0.025, w_c_m=0.004, depth_m=0.06)
    py = L.burrow(d, 0.08, 5.0, n_cycles=3)
    r = H.simulate(3, output_interval=0.05, stop_time=15.0,
                   start_values={**H.fmu_design_params(d), "stroke_m": 0.08, "period_s": 5.0})
    assert H.rel_err(r["x_body_m"], py.x_body_m) <= RTOL
    assert r["translation_ratio"][-1] == pytest.approx(py.translation_ratio, rel=RTOL)


def test_fitted_coefficients_with_double_exponential():
    """use_fitted_coefficients with C4 != 0 (the bracketed generic inverse of the closing law)."""
    d = D.DESIGNS["45-FJ"].with_(opening_coeffs=(-300.0, 26.0, math.radians(10)),
                                 closing_coeffs=(0.5, -40.0, 0.2, -0.5))
    py = L.burrow(d, 0.1, PERIOD, 0.005, n_cycles=3)
    k = d.kinematics()
    sv = {"use_fitted_coefficients": True, "mobilisation_length_m": 0.005,
          **dict(zip(["O1_rad_per_m2", "O2_rad_per_m", "O3_rad"], k.O)),
          **dict(zip(["C1_rad", "C2_per_m", "C3_rad", "C4_per_m"], k.C))}
    r = H.simulate(2, output_interval=PERIOD / 100, stop_time=3 * PERIOD, start_values=sv)
    for fk, pk in PAIRS:
        assert H.rel_err(r[fk], getattr(py, pk)) <= RTOL, fk


def test_external_drive_through_simulate_fmu_input_signal():
    """A standard importer's way: fmpy.simulate_fmu with an input signal (applied at t before doStep(t, h),
    zero-order hold), so the outputs at t + h are rft_model.drive()'s state after the extension at t."""
    t = np.arange(0.0, 12.0 + 1e-9, 0.05)
    ext = 0.04 * (1 - np.cos(2 * np.pi * t / 4.0)) + 0.01 * np.sin(2 * np.pi * t / 1.3) ** 2
    z = np.zeros_like(t)
    sig = np.array(list(zip(t, ext, z, z)), dtype=[("time", np.float64), ("actuator_extension_m", np.float64),
                                                  ("front_force_input_N", np.float64), ("rear_force_input_N", np.float64)])
    r = H.simulate(3, output_interval=0.05, stop_time=12.0, start_values={"drive_mode": "external"}, input=sig)
    py = L.drive(D.DESIGNS["45-FJ"], ext[:-1])
    assert len(r) == len(t)
    for fk, pk in [("x_front_m", "x_front_m"), ("x_rear_m", "x_rear_m"), ("force_front_N", "force_front_N"),
                   ("actuator_work_J", "work_J")]:
        assert H.rel_err(r[fk][1:], py[pk]) <= RTOL, fk


# ---- the DEM-calibrated law, the series compliance and the paper-window R_T --------------------
from rft_model.dem_law import CALIBRATION_FILE, DemCalibratedLaw, DemLawParameters  # noqa: E402

#: A SYNTHETIC calibration (tests/fixtures/dem_calibrated_synthetic.json says so), set through the FMU's
#: dem_* parameters; when the archived calibration exists, its central values are checked too.
SYNTHETIC_CALIBRATION = Path(__file__).parents[1] / "fixtures" / "dem_calibrated_synthetic.json"
CALIBRATIONS = ["synthetic"] + (["archived"] if CALIBRATION_FILE.exists() else [])
DEM_STROKES_M = (0.020, 0.030, 0.050, 0.070, 0.100)
#: compliant runs: both ends of rft_model's compliance band, at the paper's two strokes
DEM_COMPLIANT = {0.030: L.COMPLIANCE_BAND_N_PER_M[0], 0.100: L.COMPLIANCE_BAND_N_PER_M[1]}
DEM_SAMPLES_PER_HALF = 10


def dem_parameters(which: str) -> dict:
    import json
    path = SYNTHETIC_CALIBRATION if which == "synthetic" else CALIBRATION_FILE
    return json.loads(path.read_text())["parameters"]


def compare_dem_run(design, stroke, which="synthetic", k=None, version=2, n_cycles=N_CYCLES):
    """One FMU run with force_law = dem_calibrated against rft_model.burrow with DemCalibratedLaw: every
    communication point, R_T and the paper-window R_T."""
    p = dem_parameters(which)
    d = D.DESIGNS[design]
    n = DEM_SAMPLES_PER_HALF
    py = L.burrow(d, stroke, PERIOD, n_cycles=n_cycles, samples_per_half=n,
                  law=DemCalibratedLaw(d, DemLawParameters.from_dict(p)), compliance_n_per_m=k)
    r = H.simulate(version, output_interval=PERIOD / (2 * n), stop_time=n_cycles * PERIOD,
                   start_values={"design": design, "stroke_m": stroke, "period_s": PERIOD, "force_law": "dem_calibrated",
                                 "compliance_n_per_m": k or 0.0, **H.dem_start_values(p)})
    assert len(r) == len(py.t_s)
    errs = {fk: H.rel_err(r[fk], getattr(py, pk)) for fk, pk in PAIRS}
    errs["translation_ratio"] = abs(r["translation_ratio"][-1] - py.translation_ratio) / abs(py.translation_ratio)
    errs["translation_ratio_paper_window"] = (abs(r["translation_ratio_paper_window"][-1] - py.translation_ratio_paper_window)
                                              / abs(py.translation_ratio_paper_window))
    assert r["cycle_count"][-1] == n_cycles == len(py.cycles)
    return errs, r, py


@pytest.mark.parametrize("design,which", [(d, "synthetic") for d in D.DESIGNS]
                         + [("45-FJ", w) for w in CALIBRATIONS if w != "synthetic"])
def test_dem_law_matches_rft_model(design, which):
    """Six designs x five strokes, rigid, and with the compliance band's ends at 30 and 100 mm: positions,
    angles, forces and work at every communication point of 8 cycles, R_T and the paper-window R_T, 1e-9
    (the archived calibration, once it exists, on the design its DEM runs used)."""
    worst = 0.0
    for stroke in DEM_STROKES_M:
        for k in (None, DEM_COMPLIANT.get(stroke)) if stroke in DEM_COMPLIANT else (None,):
            errs, r, py = compare_dem_run(design, stroke, which, k)
            bad = {key: v for key, v in errs.items() if not v <= RTOL}
            assert not bad, f"{design} {stroke} m, k {k}: {bad}"
            worst = max(worst, max(errs.values()))
    WORST[("dem", design, which)] = ("max", worst)


def test_dem_law_fmi3_matches_and_fmi2_fmi3_are_bitwise_equal():
    errs, r3, _ = compare_dem_run("60-noFJ", 0.030, k=L.COMPLIANCE_BAND_N_PER_M[0], version=3, n_cycles=3)
    assert max(errs.values()) <= RTOL, errs
    _, r2, _ = compare_dem_run("60-noFJ", 0.030, k=L.COMPLIANCE_BAND_N_PER_M[0], version=2, n_cycles=3)
    for k in H.OUTPUTS:
        assert np.array_equal(r2[k], r3[k]), k


@pytest.mark.parametrize("law", ["paper", "dem_calibrated"])
def test_external_drive_with_compliance_matches_drive(law):
    """Partial strokes, reversals at any extension, a pause, the spring unloading after each reversal:
    against locomotion.drive() with the same law and compliance."""
    d = D.DESIGNS["45-FJ"]
    t = np.linspace(0.0, 20.0, 801)
    ext = 0.04 * np.sin(2 * np.pi * t / 6.0) ** 2 + 0.015 * np.sin(2 * np.pi * t / 1.7)
    ext[300:340] = ext[300]
    ext[0] = 0.0
    p = dem_parameters("synthetic")
    k = 4000.0
    law_py = DemCalibratedLaw(d, DemLawParameters.from_dict(p)) if law == "dem_calibrated" else None
    py = L.drive(d, ext, mobilisation_m=0.01 if law == "paper" else 0.0, law=law_py, compliance_n_per_m=k)
    rows = _external_drive_against(py, ext, 0.025, drive_mode="external", compliance_n_per_m=k, force_law=law,
                                   **({"mobilisation_length_m": 0.01} if law == "paper" else H.dem_start_values(p)))
    assert min(py["actuator_force_N"]) < 0.0          # the spring unloads after the reversals
    assert rows[-1]["cycle_count"] == len(py["cycles"]) > 1


@pytest.mark.parametrize("design,stroke,mob,k", [("45-FJ", 0.030, 0.0, 2000.0), ("60-noFJ", 0.100, 0.010, 10000.0)])
def test_paper_law_with_compliance_matches_rft_model(design, stroke, mob, k):
    """The compliance and the paper-window R_T with the paper's law (default force_law)."""
    n = DEM_SAMPLES_PER_HALF
    py = L.burrow(D.DESIGNS[design], stroke, PERIOD, mob, n_cycles=N_CYCLES, samples_per_half=n, compliance_n_per_m=k)
    r = H.simulate(2, output_interval=PERIOD / (2 * n), stop_time=N_CYCLES * PERIOD,
                   start_values={"design": design, "stroke_m": stroke, "mobilisation_length_m": mob,
                                 "compliance_n_per_m": k})
    for fk, pk in PAIRS:
        assert H.rel_err(r[fk], getattr(py, pk)) <= RTOL, fk
    assert r["translation_ratio"][-1] == pytest.approx(py.translation_ratio, rel=RTOL)
    assert r["translation_ratio_paper_window"][-1] == pytest.approx(py.translation_ratio_paper_window, rel=RTOL)
    rigid = L.burrow(D.DESIGNS[design], stroke, PERIOD, mob, n_cycles=N_CYCLES, samples_per_half=n)
    assert py.translation_ratio < rigid.translation_ratio - 1e-3     # the compliance costs stroke


class _DemWithExternal:
    """rft_model's pieces for one external pair beside a DEM-law pair: Burrower starts the front's
    half-stroke first, then the rear's (as PerPairLaw), so the calls alternate front, rear."""

    def __init__(self, dem, forces):
        self.dem, self.forces, self._next = dem, forces, 0

    def start(self, state, direction, orientation):
        F = self.forces[self._next]
        self._next = 1 - self._next
        return self.dem.start(state, direction, orientation) if F is None else \
            halfstroke.ExternalForceHalfStroke(F, state, direction)


@pytest.mark.parametrize("k", [None, 3000.0])
def test_dem_law_beside_an_external_pair(k):
    """The rear pair's resistance an external force (e.g. DEM), the front's the DEM-calibrated law."""
    d = D.DESIGNS["45-FJ"]
    p = dem_parameters("synthetic")
    law = _DemWithExternal(DemCalibratedLaw(d, DemLawParameters.from_dict(p)), [None, 3.0])
    b = L.Burrower(d, law=law, compliance_n_per_m=k)
    stroke, n = 0.05, 20
    s = H.Slave(2).init(force_law="dem_calibrated", rear_force_external=True, rear_force_input_N=3.0,
                        compliance_n_per_m=k or 0.0, stroke_m=stroke, period_s=PERIOD, **H.dem_start_values(p))
    _lockstep(b, s, stroke, PERIOD, n)
