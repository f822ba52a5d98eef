"""The FMU's dynamic coupling mode, through fmpy with the built FMUs: the quasi-static
mode stays the default; internal-RFT pairs converge to the quasi-static R_T (rft_model.locomotion.burrow)
in the measured limits; the step past the stable step is refused, the step near it warned about; every
step balances the pairs' momentum and the actuator's work."""
import math

import numpy as np
import pytest

from fmu import harness as H
from rft_model import designs as D
from rft_model import locomotion as L
from rft_model.references import value

pytestmark = pytest.mark.fmu
DESIGN = D.DESIGNS["45-FJ"]
STROKE_M = 0.030
PERIOD_S = value("period_45FJ_30mm_s")   # the paper's 30 mm run (Sec. 4.3)
N_CYCLES = 2
COMM_STEP_S = PERIOD_S / 200   # divides the half period: the turning points are communication points
#: internal step as a fraction of the stable step in the convergence runs (accuracy, not stability)
SUBSTEP_FRACTION = 0.25


def damping(k, m, zeta=0.5):
    """c of damping ratio zeta for the relative motion of two equal pairs (reduced mass m / 2)."""
    return 2.0 * zeta * math.sqrt(k * m / 2.0)


def dynamic_rt(k, m, version=2, zeta=0.5):
    """R_T of the last complete cycle of the dynamic mode with internal RFT pairs, substeps chosen from the
    FMU's own stable_step_s so that each internal step is SUBSTEP_FRACTION of it."""
    params = dict(coupling_mode="dynamic", stroke_m=STROKE_M, period_s=PERIOD_S, pair_mass_kg=m,
                  actuator_stiffness_N_per_m=k, actuator_damping_N_s_per_m=damping(k, m, zeta))
    probe = H.Slave(version)
    probe.init(**params)
    stable = probe.get("stable_step_s")
    probe.free()
    s = H.Slave(version)
    s.init(**params, substeps=max(1, math.ceil(COMM_STEP_S / (SUBSTEP_FRACTION * stable))))
    for _ in range(round(N_CYCLES * PERIOD_S / COMM_STEP_S)):
        s.step(COMM_STEP_S)
    out = s.outputs()
    s.free()
    assert out["cycle_count"] == N_CYCLES
    return out["translation_ratio"]


QS_RT = L.burrow(DESIGN, STROKE_M, PERIOD_S, n_cycles=N_CYCLES).translation_ratio


def test_quasi_static_is_the_default_and_has_no_step_limit():
    s = H.Slave(2)
    s.init()
    assert s.get("coupling_mode") == 1 and s.get("stable_step_s") == 0.0
    s.step(PERIOD_S / 100)
    assert s.get("v_front_m_per_s") == 0.0 and s.get("kinetic_energy_J") == 0.0
    s.free()


@pytest.mark.parametrize("version", [2, 3])
def test_internal_rft_converges_to_the_quasi_static_ratio(version):
    """Two measured limits.  In the stiffness (mass fixed at 1e-4 kg): first order, each tenfold stiffer
    actuator changes R_T about ten times less.  In the mass (k = 1e6 N/m): the gap to the quasi-static R_T
    falls as sqrt(m) (a pair that slips at the drive speed overshoots the force balance by
    sqrt(2 E_kin / (dR/ds)), the kinetic energy absorbed by the rising anchoring force), and the
    extrapolation m -> 0 meets rft_model's quasi-static R_T."""
    r = [dynamic_rt(k, 1e-4, version) for k in (1e4, 1e5, 1e6)]
    d1, d2 = r[1] - r[0], r[2] - r[1]
    assert d1 > 0 and d2 > 0, r                           # monotone, from below
    assert 5.0 < d1 / d2 < 20.0, (r, d1 / d2)            # first order in 1 / k
    gaps = [QS_RT - dynamic_rt(1e6, m, version) for m in (1e-2, 1e-3, 1e-4)]
    assert all(g > 0 for g in gaps), gaps
    for a, b in zip(gaps, gaps[1:]):
        assert 2.5 < a / b < 4.0, gaps                   # sqrt(10) = 3.16 per decade of mass
    rt_m3, rt_m4 = QS_RT - gaps[1], QS_RT - gaps[2]
    extrapolated = rt_m4 + (rt_m4 - rt_m3) / (math.sqrt(10.0) - 1.0)
    assert abs(extrapolated - QS_RT) < 1e-3, (extrapolated, QS_RT)
    assert gaps[2] < 0.005                               # and the lightest pair is within half a point


@pytest.mark.parametrize("version", [2, 3])
def test_step_past_the_stable_step_is_refused_and_near_it_warned(version):
    s = H.Slave(version)
    s.init(coupling_mode="dynamic")
    stable = s.get("stable_step_s")
    k, m, c = 1e5, 0.1, 70.0                            # the defaults (fmu/generate.py)
    omega, zeta = math.sqrt(2 * k / m), c / (2 * math.sqrt(k * m / 2))
    assert stable == pytest.approx(2 * (math.sqrt(1 + zeta ** 2) - zeta) / omega, rel=1e-12)
    s.step(0.4 * stable)
    assert not any("stable step" in msg for msg in s.messages)
    s.step(0.9 * stable)                                 # accepted, with a warning
    assert any("above 0.5 of the stable step" in msg for msg in s.messages)
    with pytest.raises(H.FmiCallError, match="past the stable step"):
        s.step(1.01 * stable)
    s.free()
    s = H.Slave(version)                                 # more substeps make a longer step stable
    s.init(coupling_mode="dynamic", substeps=4)
    assert s.get("stable_step_s") == pytest.approx(4 * stable, rel=1e-12)
    s.step(3.9 * stable)
    s.free()


def test_each_step_balances_momentum_and_work():
    """m (v' - v) / h = (+-) F_actuator + F_medium per pair, and actuator work = kinetic energy + work
    absorbed by the media + the scheme's own sum of m (dv)^2 / 2 (symplectic Euler), which falls with h."""
    m, k = 0.1, 2e4
    s = H.Slave(2)
    s.init(coupling_mode="dynamic", stroke_m=STROKE_M, period_s=PERIOD_S, pair_mass_kg=m,
           actuator_stiffness_N_per_m=k, actuator_damping_N_s_per_m=damping(k, m))
    h = 0.25 * s.get("stable_step_s")
    v_prev = np.zeros(2)
    worst = 0.0
    numerical = 0.0
    for _ in range(round(PERIOD_S / h)):
        s.step(h)
        v = np.array([s.get("v_front_m_per_s"), s.get("v_rear_m_per_s")])
        Fa = s.get("actuator_force_N")
        Fm = np.array([s.get("medium_force_front_N"), s.get("medium_force_rear_N")])
        resid = m * (v - v_prev) / h - (np.array([Fa, -Fa]) + Fm)
        worst = max(worst, float(np.max(np.abs(resid))))
        numerical += 0.5 * m * float(np.sum((v - v_prev) ** 2))
        v_prev = v
    W, KE, Wm = s.get("actuator_work_J"), s.get("kinetic_energy_J"), s.get("medium_work_J")
    s.free()
    assert worst < 1e-9                                  # N, against forces of 2-6 N
    assert W > 0.05                                      # J: a whole cycle's work
    assert abs(W - KE - Wm - numerical) < 1e-9 * W
    assert numerical < 1e-3 * W
