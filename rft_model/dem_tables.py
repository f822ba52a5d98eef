"""The DEM-calibrated law's half-stroke as a table over the travel, and the exact split of two tables."""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from rft_model.halfstroke import ANCHOR, PENETRATE, TIE_RTOL, PairState, split

#: Nodes of the per-half-stroke table of r(s) (plus the kinks).
GRID_NODES = 4001


#: ... dense up to this displacement (or the last kink) and TAIL_NODES more beyond, where the closing
#: angle creeps to its limit
DENSE_TO_M = 0.15


TAIL_NODES = 401


_XTOL = 1e-15


_RTOL = 4 * np.finfo(float).eps

#: The table's nodes are computed from its start as they are used (the law is the same table): at first
#: FIRST_NODES of them and the last END_NODES; the cap is their maximum once the force over the nodes in
#: between is bounded BOUND_RTOL (relative) below it (theta and R(theta) are monotone there), else the whole
#: table is computed at once.
FIRST_NODES, END_NODES, BOUND_RTOL = 64, 8, 1e-9


class _EndIndex(dict):
    """_ENDS[m]: the offsets (0, m - END_NODES - 1, m - END_NODES .. m - 1) from a node n with m = N - n nodes
    from it to the table's end: [n, e - 1, e .. N - 1] with e = N - END_NODES, built once per m."""

    def __missing__(self, m):
        v = self[m] = np.array([0, m - END_NODES - 1, *range(m - END_NODES, m)])
        return v


_ENDS = _EndIndex()


#: np.arange(num) by num, kept: the same tables' grids are built again and again.
_ARANGE: dict = {}


def _linspace(start: float, stop: float, num: int) -> np.ndarray:
    """np.linspace(start, stop, num): the same operations, without its set-up (a test holds them equal)."""
    i = _ARANGE.get(num)
    if i is None:
        i = _ARANGE[num] = np.arange(num, dtype=float)
    delta = stop - start
    step = delta / (num - 1)
    y = (i / (num - 1)) * delta if step == 0 else i * step
    y += start
    y[-1] = stop
    return y


def _clip(x, lo, hi):
    """np.clip(x, lo, hi): the same values (NaN stays NaN), without its set-up."""
    return np.minimum(np.maximum(x, lo), hi)


#: The displacements at which a closing half-stroke looks for the closing limit (0.01 m doubled while < 10 m).
_DOUBLINGS = 0.01 * 2.0 ** np.arange(11)


def _opened_fns(kin, th0: float, sat: float, x_sat: float, x0: float):
    """``kin.opened_fn(th0)`` on arrays and on one float, from the kinematics' constants computed once
    (sat = theta_sat, x_sat) and x0 = x_open(th0): the same operations (a test holds them equal)."""
    if th0 >= sat:
        return (lambda s: np.full_like(s, th0)), (lambda s: th0)
    O1, O2, O3 = kin.O

    def on_arrays(s):
        x = np.minimum(x0 + s, x_sat)
        return np.minimum(sat, O1 * x * x + O2 * x + O3)

    def on_one(s):
        x = min(x0 + s, x_sat)
        return min(sat, O1 * x * x + O2 * x + O3)
    return on_arrays, on_one


def closing_limit(theta_on_arrays) -> float:
    """Where a closing half-stroke's angle stops falling: 0.01 m doubled while the angle at twice it is more
    than 1e-12 rad lower (and it is < 10 m); theta_on_arrays at all the doublings at once."""
    th, k, s_kin = theta_on_arrays(_DOUBLINGS), 0, 0.01
    while s_kin < 10.0:
        if not th[k] - th[k + 1] > 1e-12:
            break
        s_kin, k = 2.0 * s_kin, k + 1
    return s_kin


#: The two linspaces of the last few (s_a, s_main), read-only, and whether they increase: the closing tables'
#: are mostly the same ones (s_a = DENSE_TO_M, s_main = the closing limit).
_BASE: dict = {}


def _grid(s_a: float, s_main: float, kinks: list) -> np.ndarray:
    """The table's nodes: np.unique of the two linspaces and the kinks, without sorting what is sorted."""
    base = _BASE.get((s_a, s_main))
    if base is None:
        a, b = _linspace(0.0, s_a, GRID_NODES), _linspace(s_a, s_main, TAIL_NODES)
        s = np.concatenate([a, b[1:]]) if b[-1] > b[0] else a
        s.flags.writeable = False
        if len(_BASE) >= 16:
            _BASE.clear()
        base = _BASE[(s_a, s_main)] = (s, bool((s[1:] > s[:-1]).all()))
    s, increasing = base
    if not increasing:
        return np.unique(np.concatenate([s, np.array(kinks, dtype=float)]))
    for k in kinks:
        i = int(s.searchsorted(k))
        if i == len(s) or s[i] != k:
            s = np.concatenate([s[:i], [k], s[i:]])
    return s


class TabulatedHalfStroke:
    """r(s) of one pair over one half-stroke as a fixed table (see the module docstring): cap, s_cap,
    envelope, s_of_force, force, theta_at, work and end_state, as ``split`` needs them; force, envelope,
    theta and work on arrays of s too (``*_many``) and the envelope's knots (``knots``), for
    ``split_tables``.  Nodes are computed from the start as far as they are used (FIRST_NODES)."""

    def __init__(self, law, st: PairState, mode: str, direction: int):
        self.mode, self.direction = mode, direction
        kin, P = law.kin, law.params
        self._P = P
        self.theta0 = th0 = st.theta
        c0, c1 = P.anchor_N if mode == ANCHOR else P.penetrate_N
        self._kin = kin
        if mode == ANCHOR:       # theta(s): kin.opened(th0, s) (kin.closed), on arrays and on one float
            sat, x_sat = law.theta_sat, law.x_sat
            x0 = float(kin.x_open(th0)) if th0 < sat else 0.0
            self._theta, theta1 = _opened_fns(kin, th0, sat, x_sat, x0)
            s_kin = x_sat - x0 if th0 < sat else 0.0          # kin.opening_distance_to(th0, sat)
        else:
            self._theta, theta1 = kin.closed_fn(th0, arrays=True), kin.closed_fn(th0)
            s_kin = closing_limit(self._theta)
        R1 = lambda s: max(0.0, float(c0 + c1 * np.sin(theta1(s))))    # P.steady at one displacement
        if st.last_dir != direction:              # a reversal (or the first motion): mobilise afresh
            d = P.mobilisation_length(mode, st.s_since_rev)
            self.s0 = 0.0
            self.K = float(P.steady(mode, th0)) / d if d > 0.0 else math.inf
        else:
            self.s0, self.K = st.s_since_rev, st.K
        kinks = [s_kin] if (mode == ANCHOR and s_kin > 0.0) else []     # saturation
        s_main = max(s_kin, 1e-3)
        if math.isfinite(self.K) and self.K > 0.0:
            r_hi = max(R1(0.0), R1(s_kin))
            s_ramp = max(0.0, r_hi / self.K - self.s0)
            g = lambda s: self.K * (self.s0 + s) - R1(s)
            if s_ramp > 0.0 and g(0.0) < 0.0 < g(s_ramp):
                kinks.append(brentq(g, 0.0, s_ramp, xtol=_XTOL, rtol=_RTOL, maxiter=200))
            s_main = max(s_main, s_ramp)
        s_a = min(s_main, max(DENSE_TO_M, s_main if mode == ANCHOR else 0.0, max(kinks, default=0.0) + 0.01))
        self.s_n = s = _grid(s_a, s_main, kinks)
        self.kinks = sorted(kinks)
        N = len(s)
        self._r, self._M, self._W = np.zeros(N), np.zeros(N), np.zeros(N)
        self._n = 0                               # nodes 0 .. _n - 1 are computed
        # the maximum: at the end (anchoring: the feet open and the force rises) or where the ramp meets R
        at_kink = int(s.searchsorted(max(kinks, default=0.0))) + 2
        self._fill(at_kink if mode == PENETRATE else FIRST_NODES)
        if not self._cap_from_bound():
            self._fill(max(self._n, at_kink))
            if not self._cap_from_bound():
                self._fill(N)
        if self._n == N:
            self.r_last, self.cap = float(self._r[-1]), float(self._M[-1])
            self.s_cap = self.s_of_force(self.cap)

    def _values(self, lo: int, hi: int) -> np.ndarray:
        """r at the nodes lo .. hi - 1 (the steady force of the angle there, under the ramp)."""
        s = self.s_n[lo:hi]
        r = self._P.steady(self.mode, self._theta(s))
        if math.isfinite(self.K):
            r = np.minimum(r, self.K * (self.s0 + s))
        return r

    def _fill(self, n_new: int):
        """Compute the nodes up to n_new (all of them if fewer than END_NODES would be left): r, its
        running maximum M and the work W, exactly as over the whole table at once."""
        n, N = self._n, len(self.s_n)
        n_new = N if n_new >= N - END_NODES else n_new
        if n_new <= n:
            return
        r, M, W, s = self._r, self._M, self._W, self.s_n
        r[n:n_new] = self._values(n, n_new)
        M[n:n_new] = np.maximum.accumulate(r[n:n_new])
        if n:
            M[n:n_new] = np.maximum(M[n:n_new], M[n - 1])
        lo = max(n, 1)
        seg = 0.5 * (s[lo:n_new] - s[lo - 1:n_new - 1]) * (r[lo:n_new] + r[lo - 1:n_new - 1])     # np.diff
        W[lo:n_new] = np.cumsum(np.concatenate([[W[lo - 1]], seg]))[1:]
        self._n = n_new

    def _cap_from_bound(self) -> bool:
        """The cap (and s_cap) from the computed nodes and the last END_NODES, if r over the nodes between
        is bounded below their maximum; False if not (compute more)."""
        n, N = self._n, len(self.s_n)
        if n == N:
            return True
        e = N - END_NODES
        s = self.s_n[_ENDS[N - n] + n]          # the nodes n and e - 1, then e .. N - 1
        th = self._theta(s)                       # theta is monotone in s, R monotone in theta here:
        if not (abs(float(th[0])) <= 0.5 * math.pi and abs(float(th[1])) <= 0.5 * math.pi):
            return False
        R = self._P.steady(self.mode, th)
        bound = max(float(R[0]), float(R[1]))     # r <= R(theta) <= bound on the nodes n .. e - 1
        r_end = np.minimum(R[2:], self.K * (self.s0 + s[2:])) if math.isfinite(self.K) else R[2:]
        top = max(float(self._M[n - 1]), float(r_end.max()))
        if not top > bound + BOUND_RTOL * abs(bound):
            return False
        self.r_last, self.cap = float(r_end[-1]), top
        if float(self._M[n - 1]) == top:
            self.s_cap = self.s_of_force(top)
        else:                                      # first reached at one of the last nodes (t = 1 there)
            j = e + int(np.argmax(r_end == top))
            self.s_cap = float(self.s_n[j - 1] + 1.0 * (self.s_n[j] - self.s_n[j - 1]))
        return True

    def _need(self, i: int):
        """Nodes 0 .. i computed."""
        if i >= self._n:
            self._fill(max(i + 17, self._n + self._n // 2))

    def _reach(self, F: float) -> float:
        """About where r first reaches F (the ramp's or the steady force's inverse), to compute the nodes
        up to there at once; 0 if not known."""
        s = F / self.K - self.s0 if math.isfinite(self.K) and self.K > 0.0 else 0.0
        c0, c1 = self._P.anchor_N if self.mode == ANCHOR else self._P.penetrate_N
        if self.mode == ANCHOR and c1 > 0.0 and -1.0 < (F - c0) / c1 < 1.0:
            th = math.asin((F - c0) / c1)
            if self.theta0 < th < self._kin.theta_sat:
                s = max(s, self._kin.opening_distance_to(self.theta0, th))
        return s

    @property
    def r_n(self):
        self._fill(len(self.s_n))
        return self._r

    @property
    def M_n(self):
        self._fill(len(self.s_n))
        return self._M

    @property
    def W_n(self):
        self._fill(len(self.s_n))
        return self._W

    def _seg(self, s: float) -> int:
        i = int(min(max(self.s_n.searchsorted(s, side="right") - 1, 0), len(self.s_n) - 2))
        self._need(i + 1)
        return i

    def force(self, s: float) -> float:
        """Resistance (N) after a displacement s in this half-stroke (constant beyond the table)."""
        if s >= self.s_n[-1]:
            return self.r_last
        i = self._seg(s)
        t = (s - self.s_n[i]) / (self.s_n[i + 1] - self.s_n[i])
        return float(self._r[i] + t * (self._r[i + 1] - self._r[i]))

    def envelope(self, s: float) -> float:
        """Running maximum of the resistance over [0, s]."""
        if s >= self.s_n[-1]:
            return self.cap
        i = self._seg(s)
        return max(float(self._M[i]), self.force(s))

    def s_of_force(self, F: float, at_cap: bool = False) -> float:
        """First displacement at which the envelope reaches F (F <= cap)."""
        F = min(F, self.cap)
        while True:
            n = self._n
            j = int(self._M[:n].searchsorted(F, side="left"))
            if j < n or n == len(self.s_n):
                break
            if F == self.cap:                      # first reached at one of the last nodes
                return self.s_cap
            self._need(max(n + n // 2, int(self.s_n.searchsorted(self._reach(F))) + 8))
        if j == 0:
            return 0.0
        r0, r1 = self._r[j - 1], self._r[j]
        t = (F - r0) / (r1 - r0) if r1 > r0 else 1.0
        return float(self.s_n[j - 1] + min(1.0, max(0.0, t)) * (self.s_n[j] - self.s_n[j - 1]))

    def theta_at(self, s: float) -> float:
        return float(self._theta(s))

    def work(self, s: float) -> float:
        """Work (J) against this pair's resistance over [0, s]: the exact integral of the table."""
        if s <= 0.0:
            return 0.0
        if s >= self.s_n[-1]:
            return float(self.W_n[-1] + self.r_n[-1] * (s - self.s_n[-1]))
        i = self._seg(s)
        return float(self._W[i] + 0.5 * (s - self.s_n[i]) * (self._r[i] + self.force(s)))

    def end_state(self, st: PairState, s: float) -> PairState:
        if s <= 0.0:
            return st
        return PairState(self.theta_at(s), self.direction, self.s0 + s, self.K)

    # the same on arrays of displacements (the same operations, element by element) ----------------------
    def _lerp_many(self, s):
        s_n = self.s_n
        i = s_n[1:-1].searchsorted(s, side="right")       # the segment, as _seg
        inside = s < s_n[-1]
        if inside.any():
            self._need(int(i[inside].max()) + 1)
        r = self._r
        return i, r[i] + (s - s_n[i]) / (s_n[i + 1] - s_n[i]) * (r[i + 1] - r[i])

    def force_many(self, s):
        i, r = self._lerp_many(s)
        return np.where(s >= self.s_n[-1], self.r_last, r)

    def envelope_many(self, s):
        i, r = self._lerp_many(s)
        return np.where(s >= self.s_n[-1], self.cap, np.maximum(self._M[i], r))

    def rows_many(self, s):
        """(theta_at, force, work) at each displacement of the array s."""
        beyond = s >= self.s_n[-1]
        if beyond.any():
            self._fill(len(self.s_n))
        i, r = self._lerp_many(s)
        W, r_n, s_n = self._W, self._r, self.s_n
        work = np.where(s <= 0.0, 0.0, np.where(beyond, W[-1] + r_n[-1] * (s - s_n[-1]),
                                                W[i] + 0.5 * (s - s_n[i]) * (r_n[i] + r)))
        return self._theta(s), np.where(beyond, self.r_last, r), work

    def knots(self):
        """(s, E): the knots of the envelope over the computed nodes, up to its first reach of the cap (the
        nodes, and where the envelope leaves a plateau inside a segment); it is linear between them."""
        n = self._n
        n = min(n, int(self._M[:n].searchsorted(self.cap, side="left")) + 1)
        s, r, M = self.s_n[:n], self._r[:n], self._M[:n]
        c = np.flatnonzero((r[:-1] < M[:-1]) & (r[1:] > M[:-1]))
        if c.size == 0:
            return s, M
        s_c = s[c] + (M[c] - r[c]) / (r[c + 1] - r[c]) * (s[c + 1] - s[c])
        return np.insert(s, c + 1, s_c), np.insert(M, c + 1, M[c])


def split_tables(hf: TabulatedHalfStroke, hr: TabulatedHalfStroke, u):
    """``locomotion.split`` of every travel in the array u (>= 0) at once, for two tables: the same cases,
    and where ``split`` finds the root by brentq (both pairs below the cap), the exact root of the two
    piecewise-linear envelopes: the knots of each pair are mapped to the travel at which the split reaches
    them (a knot s_k of one pair at level E_k is reached at u = s_k + s_other(E_k)), so each u lies between
    two knots of either pair, where both envelopes are linear and E_f(s) = E_r(u - s) is one linear equation
    in the front's share.  Returns (s_front, s_rear, force) arrays; agrees with ``split`` to brentq's
    tolerance."""
    u = np.asarray(u, dtype=float)
    c = min(hf.cap, hr.cap)
    tie = abs(hf.cap - hr.cap) <= TIE_RTOL * max(abs(hf.cap), abs(hr.cap))
    sf_c = hf.s_cap if (tie or hf.cap <= hr.cap) else hf.s_of_force(c)
    sr_c = hr.s_cap if (tie or hr.cap <= hf.cap) else hr.s_of_force(c)
    # a pair runs away at the cap
    rest = u - sf_c - sr_c
    if tie:
        sf, sr = sf_c + 0.5 * rest, sr_c + 0.5 * rest
        F = hf.force_many(sf)
    elif hf.cap < hr.cap:
        sf, sr = sf_c + rest, np.full_like(u, sr_c)
        F = hf.force_many(sf)
    else:
        sf, sr = np.full_like(u, sf_c), sr_c + rest
        F = hr.force_many(sr)
    below = (u > 0.0) & (u < sf_c + sr_c)
    if below.any():
        ub = u[below]
        lo, hi = np.maximum(0.0, ub - sr_c), np.minimum(ub, sf_c)
        g = hf.envelope_many(np.concatenate([lo, hi])) - hr.envelope_many(np.concatenate([ub - lo, ub - hi]))
        g_lo, g_hi = g[:len(ub)], g[len(ub):]
        x = np.where(g_lo >= 0.0, lo, hi)
        root = (g_lo < 0.0) & (g_hi > 0.0)
        if root.any():
            x_root = _clip(_linear_root(hf.knots(), hr.knots(), ub[root]), lo[root], hi[root])
            bad = ~np.isfinite(x_root)            # both envelopes flat at one level: brentq picks a point
            x_root[bad] = [split(hf, hr, float(v))[0] for v in ub[root][bad]]
            x[root] = x_root
        y = ub - x
        e_f, e_r = hf.envelope_many(x), hr.envelope_many(y)
        off = np.flatnonzero(root & ~(np.abs(e_f - e_r) <= 1e-9 * c))   # not a root (a guard): brentq
        for i in off:
            x[i], y[i], _ = split(hf, hr, float(ub[i]))
            e_f[i], e_r[i] = hf.envelope(x[i]), hr.envelope(y[i])
        sf[below], sr[below] = x, y
        F[below] = np.where(x > 0.0, e_f, e_r)
    none = u <= 0.0
    sf[none] = sr[none] = F[none] = 0.0
    return sf, sr, F


def _linear_root(kf, kr, u):
    """The front's share s with E_f(s) = E_r(u - s), for envelopes given by their knots (s, E) (see
    ``split_tables``)."""
    (sf, ef), (sr, er) = kf, kr
    u_max = u.max()                               # the knots beyond the largest travel are not reached
    n_f = min(len(sf), int(sf.searchsorted(u_max, side="right")) + 1)
    n_r = min(len(sr), int(sr.searchsorted(u_max, side="right")) + 1)
    if n_f < 2 or n_r < 2:
        return np.full_like(u, np.nan)
    sf, ef, sr, er = sf[:n_f], ef[:n_f], sr[:n_r], er[:n_r]
    u_f = sf + np.interp(ef, er, sr)              # the travel at which the split reaches each front knot
    u_r = sr + np.interp(er, ef, sf)              # ... each rear knot
    k = _clip(u_f.searchsorted(u, side="right") - 1, 0, n_f - 2)
    m = _clip(u_r.searchsorted(u, side="right") - 1, 0, n_r - 2)
    b_f = (ef[k + 1] - ef[k]) / (sf[k + 1] - sf[k])
    b_r = (er[m + 1] - er[m]) / (sr[m + 1] - sr[m])
    with np.errstate(divide="ignore", invalid="ignore"):
        x = (er[m] - ef[k] + b_f * sf[k] + b_r * (u - sr[m])) / (b_f + b_r)
    return _clip(x, sf[k], sf[k + 1])
