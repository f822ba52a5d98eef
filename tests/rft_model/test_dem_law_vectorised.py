"""The DEM-calibrated law's fast path against its scalar reference (rft_model.dem_law; the stroke split of
locomotion.split, Sec. 5's burrower): the table computed as far as it is used equals the whole table,
split_tables equals split at every travel, Burrower.sweep equals move_to sample by sample, and the
kinematics' float and array functions equal opened/closed.  SYNTHETIC constants (tests/synthetic_dem.py),
not DEM data.  No timing here: ``make bench`` measures."""
from __future__ import annotations

import math

import numpy as np
import pytest

from rft_model import dem_law as DL
from rft_model import dem_tables, design
from rft_model.halfstroke import ANCHOR, PENETRATE, PairState, split
from rft_model.locomotion import Burrower
from tests.support import synthetic_dem as S

D45 = design("45-FJ")
LAWS = {"nominal": S.NOMINAL, "rising": {**S.NOMINAL, "penetrate_N": [2.2, -1.1]},
        "no-ramp": {**S.NOMINAL, "anchor_mobilisation_m": [0.0, 0.0, 0.02], "penetrate_mobilisation_m": [0.0, 0.0, 0.02]}}
STATES = [PairState(D45.theta_min_rad), PairState(0.6, -1, 0.03, 0.0), PairState(0.9, +1, 0.05, 0.0),
          PairState(0.3, -1, 0.004, 0.0), PairState(1.2, +1, 0.2, 0.0)]


def _law(which):
    return DL.DemCalibratedLaw(D45, DL.DemLawParameters.from_dict(LAWS[which]))


def _tables(which, st, mode):
    """The same half-stroke twice: one computed whole at once, one as far as used."""
    law = _law(which)
    whole = dem_tables.TabulatedHalfStroke(law, st, mode, +1)
    whole.r_n                                        # computes every node
    return whole, dem_tables.TabulatedHalfStroke(law, st, mode, +1)


def test_linspace_is_numpys():
    rng = np.random.default_rng(3)
    for a, b in [(0.0, 0.0), (0.0, 1e-300), (0.15, 0.15), *rng.uniform(0, 2, (200, 2))]:
        for n in (dem_tables.GRID_NODES, dem_tables.TAIL_NODES, 2):
            assert np.array_equal(dem_tables._linspace(float(a), float(b), n), np.linspace(a, b, n))


@pytest.mark.parametrize("which", sorted(LAWS))
@pytest.mark.parametrize("mode", [ANCHOR, PENETRATE])
def test_a_table_computed_as_used_is_the_whole_table(which, mode):
    rng = np.random.default_rng(5)
    for st in STATES:
        whole, lazy = _tables(which, st, mode)
        assert (lazy.cap, lazy.s_cap, lazy.r_last) == (whole.cap, whole.s_cap, whole.r_last)
        s = np.sort(rng.uniform(0.0, 1.2 * whole.s_n[-1], 40))
        for x in s:                                  # in increasing order, as a half-stroke uses them
            x = float(x)
            assert lazy.force(x) == whole.force(x) and lazy.envelope(x) == whole.envelope(x)
            assert lazy.work(x) == whole.work(x) and lazy.theta_at(x) == whole.theta_at(x)
        for F in rng.uniform(0.0, whole.cap, 20):
            assert lazy.s_of_force(float(F)) == whole.s_of_force(float(F))
        assert np.array_equal(lazy.r_n, whole.r_n) and np.array_equal(lazy.M_n, whole.M_n)
        assert np.array_equal(lazy.W_n, whole.W_n)


@pytest.mark.parametrize("which", sorted(LAWS))
def test_split_tables_is_split_at_every_travel(which):
    law = _law(which)
    rng = np.random.default_rng(7)
    for i, st_f in enumerate(STATES):
        for st_r in STATES[i:]:
            for orient in (+1, -1):
                hf, hr = law.start(st_f, +1, orient), law.start(st_r, -1, orient)
                u = np.concatenate([[0.0], np.sort(rng.uniform(0.0, 0.12, 60)), [hf.s_cap + hr.s_cap]])
                sf, sr, F = dem_tables.split_tables(hf, hr, u)
                for k, uk in enumerate(u):
                    a = split(hf, hr, float(uk))
                    assert (sf[k] == 0.0) == (a[0] == 0.0) and (sr[k] == 0.0) == (a[1] == 0.0), (which, uk)
                    assert sf[k] == pytest.approx(a[0], rel=1e-12, abs=2e-15)
                    assert sr[k] == pytest.approx(a[1], rel=1e-12, abs=2e-15)
                    assert F[k] == pytest.approx(a[2], rel=1e-12)


@pytest.mark.parametrize("which", sorted(LAWS))
@pytest.mark.parametrize("stroke", [0.03, 0.1])
def test_sweep_is_move_to_sample_by_sample(which, stroke):
    a, b = Burrower(D45, law=_law(which)), Burrower(D45, law=_law(which))
    keys = ("x_front", "x_rear", "theta_front", "theta_rear", "force_front", "force_rear", "force", "work")
    for half in range(8):
        sign = +1 if half % 2 == 0 else -1
        ext = [stroke * j / 50 if sign > 0 else stroke * (50 - j) / 50 for j in range(1, 51)]
        a.begin_half(sign)
        b.begin_half(sign)
        rows = a.sweep(ext)
        assert rows is not None
        for j, e in enumerate(ext):
            b.move_to(e)
            want = [b.ext] + [getattr(b, k) for k in keys]
            assert rows[j] == pytest.approx(want, rel=1e-12, abs=1e-15), (half, j)
        assert (a.sf == 0.0) == (b.sf == 0.0) and (a.sr == 0.0) == (b.sr == 0.0)
    assert [c["displacement_m"] for c in a.cycles] == pytest.approx([c["displacement_m"] for c in b.cycles],
                                                                     rel=1e-12)


def test_sweep_declines_what_it_cannot_do():
    b = Burrower(D45, law=_law("nominal"), compliance_n_per_m=4000.0)
    b.begin_half(+1)
    assert b.sweep([0.01, 0.02]) is None                     # a series spring: move_to
    r = Burrower(D45, law=_law("nominal"))
    r.begin_half(+1)
    assert r.sweep([0.01, 0.005]) is None and r.ext == 0.0   # not monotone in the half-stroke's direction
    assert Burrower(D45).sweep([0.01]) is None               # the paper law: move_to


def test_kinematics_functions_equal_opened_and_closed():
    kin = D45.kinematics()
    s = np.linspace(0.0, 0.3, 997)
    for th0 in (kin.theta_min - 0.01, kin.theta_min, 0.4, 0.8, kin.theta_sat, kin.theta_sat + 0.1):
        for fn, ref in ((kin.opened_fn, kin.opened), (kin.closed_fn, kin.closed)):
            assert np.array_equal(fn(th0, arrays=True)(s), ref(th0, s))
            one = fn(th0)
            assert all(one(float(x)) == float(ref(th0, float(x))) for x in s[::37])
    assert math.isfinite(kin.theta_sat)


def test_the_tables_angle_functions_and_closing_limit_equal_the_kinematics():
    """The anchoring table's angle functions (the saturation computed once per law) equal kin.opened_fn, and
    the closing limit found on one array equals the search on floats (0.01 m doubled while the angle falls)."""
    kin, law = D45.kinematics(), _law("nominal")
    s = np.linspace(0.0, 0.3, 997)
    for th0 in (kin.theta_min - 0.01, kin.theta_min, 0.4, 0.8, kin.theta_sat, kin.theta_sat + 0.1):
        x0 = float(kin.x_open(th0)) if th0 < law.theta_sat else 0.0
        arr, one = dem_tables._opened_fns(kin, th0, law.theta_sat, law.x_sat, x0)
        assert np.array_equal(arr(s), kin.opened_fn(th0, arrays=True)(s))
        assert all(one(float(x)) == kin.opened_fn(th0)(float(x)) for x in s[::37])
        closed = kin.closed_fn(th0)
        s_kin, th_s = 0.01, closed(0.01)
        while s_kin < 10.0 and th_s - closed(2 * s_kin) > 1e-12:
            s_kin, th_s = 2.0 * s_kin, closed(2 * s_kin)
        assert dem_tables.closing_limit(kin.closed_fn(th0, arrays=True)) == s_kin
    assert dem_tables.closing_limit(lambda x: 1.0 - x) == 0.01 * 2 ** 10       # falls all the way: 10.24 m
