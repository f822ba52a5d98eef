"""A half-stroke of a foot pair and the quasi-static split of the actuator travel between the pairs: the
paper's RFT law (Sec. 3.3.1, Eq. 2-5), an external force, one law per pair; the states ANCHOR and PENETRATE."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from .designs import FootDesign
from .forces import StageForces

ANCHOR = "anchor"


PENETRATE = "penetrate"


#: Two caps closer than this (relative) are a tie, split equally.
TIE_RTOL = 1e-12


_XTOL = 1e-15


_RTOL = 4 * np.finfo(float).eps

#: Gauss-Legendre nodes for the work integrals (per smooth piece).
_GL_X, _GL_W = np.polynomial.legendre.leggauss(16)


@dataclass
class PairState:
    """What a pair carries from one half-stroke to the next."""

    theta: float
    last_dir: int = 0            # +1 / -1: direction of its last motion, 0: never moved
    s_since_rev: float = 0.0     # displacement since its last reversal, m (mobilisation)
    K: float = 0.0               # mobilisation slope set at that reversal, N/m


class RftPairLaw:
    """A foot pair's resistance along one half-stroke (RFT stage forces, hysteretic kinematics)."""

    def __init__(self, design: FootDesign, mobilisation_m: float = 0.0):
        self.design = design
        self.kin = design.kinematics()
        self.F = StageForces(design)
        self.d_m = float(mobilisation_m)
        if self.d_m > 0.0 and design.w_c_m == 0.0 and design.theta_min_rad == 0.0:
            # a pair closed flat with no intruder has no RFT force to mobilise towards: K would be 0
            raise ValueError("mobilisation_m > 0 needs a resistance at the closed angle: w_c_m = 0 with "
                             "theta_min = 0 gives none (set w_c_m > 0, theta_min > 0 or mobilisation 0)")

    def start(self, state: PairState, direction: int, orientation: int) -> "RftHalfStroke":
        mode = PENETRATE if direction * orientation > 0 else ANCHOR
        return RftHalfStroke(self, state, mode, direction)


class RftHalfStroke:
    """r(s), its envelope and cap, for one pair over one half-stroke."""

    def __init__(self, law: RftPairLaw, st: PairState, mode: str, direction: int):
        self.law, self.mode, self.direction = law, mode, direction
        kin, F = law.kin, law.F
        self.theta0 = st.theta
        if mode == ANCHOR:
            self.R_vec, self.theta_vec = F.pair_anchor, lambda s: kin.opened(self.theta0, s)
        else:
            self.R_vec, self.theta_vec = F.pair_penetrate, lambda s: kin.closed(self.theta0, s)
        self.R = lambda th: float(self.R_vec(th))
        self.theta_at = lambda s: float(self.theta_vec(s))
        self.mob = law.d_m > 0.0
        if self.mob:
            if st.last_dir != direction:       # a reversal (or the first motion): mobilise afresh
                self.s0, self.K = 0.0, self.R(self.theta0) / law.d_m
            else:
                self.s0, self.K = st.s_since_rev, st.K
        if mode == ANCHOR:
            self.theta_sat = kin.theta_sat
            self.s_sat = max(0.0, kin.opening_distance_to(self.theta0, self.theta_sat)) if self.theta0 < self.theta_sat else 0.0
            self.cap = self.R(max(self.theta0, self.theta_sat))
            self.s_cap = self.s_of_force(self.cap, at_cap=True)
        else:
            R0 = self.R(self.theta0)
            if self.mob and self.K * self.s0 < R0:
                # peak where the mobilisation ramp meets the falling RFT value
                g = self._ramp_minus_rft
                hi = R0 / self.K - self.s0
                self.s_cap = brentq(g, 0.0, hi, xtol=_XTOL, rtol=_RTOL, maxiter=200) if g(hi) > 0 else hi
                self.cap = self.K * (self.s0 + self.s_cap)
            else:
                self.s_cap, self.cap = 0.0, R0
        self.kinks = self._kinks()

    def _ramp_minus_rft(self, s: float) -> float:
        """Mobilisation ramp minus the RFT value at s: its root is where the two meet."""
        return self.K * (self.s0 + s) - self.R(self.theta_at(s))

    def _kinks(self) -> list:
        """Displacements where r(s) has a kink (saturation, the mobilisation ramp meeting RFT, the
        closed limit), so that the work integral splits there."""
        kin = self.law.kin
        ks = []
        if self.mode == ANCHOR:
            ks.append(self.s_sat)
            if self.mob:
                g = self._ramp_minus_rft
                hi = max(self.s_cap, 1e-12)
                if g(0.0) < 0.0 < g(hi):
                    ks.append(brentq(g, 0.0, hi, xtol=_XTOL, rtol=_RTOL, maxiter=200))
        else:
            if self.mob:
                ks.append(self.s_cap)
            x0 = kin.x_close(self.theta0) if self.theta0 > kin.theta_min else math.inf
            x_min = kin.x_close(kin.theta_min) if kin.C[3] != 0.0 else math.inf
            if math.isfinite(x0) and math.isfinite(x_min):
                ks.append(x_min - x0)
        return sorted(k for k in ks if 0.0 < k < math.inf)

    def work(self, s: float) -> float:
        """Work (J) done against this pair's resistance over [0, s]: Gauss-Legendre on each smooth piece."""
        if s <= 0.0:
            return 0.0
        edges = [0.0] + [k for k in self.kinks if k < s] + [s]
        a = np.array(edges[:-1])[:, None]
        h = 0.5 * (np.array(edges[1:])[:, None] - a)
        nodes = a + h * (_GL_X + 1.0)
        r = self.R_vec(self.theta_vec(nodes))
        if self.mob:
            r = np.minimum(r, self.K * (self.s0 + nodes))
        return float(np.sum(h * _GL_W * r))

    def force(self, s: float) -> float:
        """Resistance (N) after a displacement s in this half-stroke."""
        r = self.R(self.theta_at(s))
        if self.mob:
            r = min(r, self.K * (self.s0 + s))
        return r

    def envelope(self, s: float) -> float:
        """Running maximum of the resistance over [0, s], for s <= s_cap."""
        if self.mode == ANCHOR:
            return self.force(s)                     # non-decreasing
        return self.K * (self.s0 + s) if self.mob else self.cap

    def s_of_force(self, F: float, at_cap: bool = False) -> float:
        """Displacement at which the envelope first exceeds F (F <= cap; at the cap, the left limit)."""
        if self.mode == PENETRATE:
            return max(0.0, F / self.K - self.s0) if self.mob else 0.0
        if at_cap or F >= self.cap:
            s_R = self.s_sat
        else:
            th_F = self.law.F.pair_anchor_inverse(F)
            s_R = min(self.s_sat, self.law.kin.opening_distance_to(self.theta0, th_F)) if th_F > self.theta0 else 0.0
        if self.mob:
            s_R = max(s_R, F / self.K - self.s0)
        return max(0.0, s_R)

    def end_state(self, st: PairState, s: float) -> PairState:
        """The pair's state after a displacement s in this half-stroke (unchanged if it did not move)."""
        if s <= 0.0:
            return st
        if self.mob:
            return PairState(self.theta_at(s), self.direction, self.s0 + s, self.K)
        return PairState(self.theta_at(s), self.direction)


def split(hf, hr, u: float):
    """Exact split of an actuator travel u >= 0 between the front and rear half-strokes.

    Returns (s_front, s_rear, actuator_force_N).  ``hf``/``hr`` offer cap, s_cap, envelope(s),
    s_of_force(F) and force(s) (see RftHalfStroke; tests may pass another force law).
    """
    if u <= 0.0:
        return 0.0, 0.0, 0.0
    c = min(hf.cap, hr.cap)
    tie = abs(hf.cap - hr.cap) <= TIE_RTOL * max(abs(hf.cap), abs(hr.cap))
    sf_c = hf.s_cap if (tie or hf.cap <= hr.cap) else hf.s_of_force(c)
    sr_c = hr.s_cap if (tie or hr.cap <= hf.cap) else hr.s_of_force(c)
    if u >= sf_c + sr_c:                                 # a pair runs away at the cap
        rest = u - sf_c - sr_c
        if tie:
            sf, sr = sf_c + 0.5 * rest, sr_c + 0.5 * rest
            return sf, sr, hf.force(sf)
        if hf.cap < hr.cap:
            sf = sf_c + rest
            return sf, sr_c, hf.force(sf)
        sr = sr_c + rest
        return sf_c, sr, hr.force(sr)
    # both below the cap: the front's share solves env_f(s) = env_r(u - s), monotone in s
    g = lambda s: hf.envelope(s) - hr.envelope(u - s)
    lo, hi = max(0.0, u - sr_c), min(u, sf_c)
    if g(lo) >= 0.0:
        sf = lo
    elif g(hi) <= 0.0:
        sf = hi
    else:
        sf = brentq(g, lo, hi, xtol=_XTOL, rtol=_RTOL, maxiter=200)
    sr = u - sf
    force = hf.envelope(sf) if sf > 0.0 else hr.envelope(sr)
    return sf, sr, force


def split_compliant(hf, hr, u: float, k_s: float, F_start: float = 0.0):
    """Exact split of an actuator travel u >= 0 with a series spring k_s (N/m) between the pairs.

    Each pair sits behind its own series compliance k (mounts, actuator); in series the two are one
    spring k_s = k / 2 that takes F / k_s of the travel at an actuator force F.  F_start is the spring's
    force at the start of the half-stroke, signed in this half-stroke's sense (negative: still loaded from
    the previous half-stroke, which takes -F_start / k_s of travel to unload, no pair moving).  Returns
    (s_front, s_rear, actuator_force_N); the force is signed (negative while the spring unloads).
    Same envelopes as ``split``; every case is one bracketed monotone root, so sampling never changes
    the answer.
    """
    ue = u + F_start / k_s                       # travel beyond the spring's unloaded state
    c = min(hf.cap, hr.cap)
    tie = abs(hf.cap - hr.cap) <= TIE_RTOL * max(abs(hf.cap), abs(hr.cap))
    sf_c = hf.s_cap if (tie or hf.cap <= hr.cap) else hf.s_of_force(c)
    sr_c = hr.s_cap if (tie or hr.cap <= hf.cap) else hr.s_of_force(c)
    r0f, r0r = hf.envelope(0.0), hr.envelope(0.0)
    if ue <= 0.0 or k_s * ue <= min(r0f, r0r):  # nobody moves: the spring takes it all
        return 0.0, 0.0, k_s * ue
    if ue >= sf_c + sr_c + c / k_s:              # a pair runs away at the cap: its force may fall after it
        rest = ue - sf_c - sr_c
        if tie:
            x = brentq(lambda x: 2.0 * x + hf.force(sf_c + x) / k_s - rest, 0.0, rest, xtol=_XTOL, rtol=_RTOL,
                       maxiter=200) if rest > 0.0 else 0.0
            return sf_c + x, sr_c + x, hf.force(sf_c + x)
        run = hf if hf.cap < hr.cap else hr
        s_c = run.s_cap
        g = lambda x: x + run.force(s_c + x) / k_s - rest
        x = brentq(g, 0.0, rest, xtol=_XTOL, rtol=_RTOL, maxiter=200) if g(0.0) < 0.0 < g(rest) else (
            0.0 if g(0.0) >= 0.0 else rest)
        if run is hf:
            return s_c + x, sr_c, hf.force(s_c + x)
        return sf_c, s_c + x, hr.force(s_c + x)

    def alone(h, s_c, r_other):
        """The one pair that moves while the other stays stuck: s + env(s)/k_s = ue, or None if the force
        would pass the stuck pair's resistance (then both move)."""
        q = lambda s: s + h.envelope(s) / k_s - ue
        if q(s_c) < 0.0:
            return None
        s = 0.0 if q(0.0) >= 0.0 else brentq(q, 0.0, s_c, xtol=_XTOL, rtol=_RTOL, maxiter=200)
        F = h.envelope(s)
        return (s, F) if F <= r_other else None

    if r0f >= r0r:                               # the rear gives first
        a = alone(hr, sr_c, r0f)
        if a is not None:
            return 0.0, a[0], a[1]
    else:
        a = alone(hf, sf_c, r0r)
        if a is not None:
            return a[0], 0.0, a[1]
    # both move: the front's share solves env_f(s) = env_r(ue - s - env_f(s)/k_s), monotone in s
    def g(s):
        Ff = hf.envelope(s)
        return Ff - hr.envelope(min(sr_c, max(0.0, ue - s - Ff / k_s)))
    if g(0.0) >= 0.0:
        sf = 0.0
    elif g(sf_c) <= 0.0:
        sf = sf_c
    else:
        sf = brentq(g, 0.0, sf_c, xtol=_XTOL, rtol=_RTOL, maxiter=200)
    F = hf.envelope(sf)
    return sf, max(0.0, ue - sf - F / k_s), F


class ExternalForceHalfStroke:
    """A pair whose resistance comes from outside (the FMU's coupling input, e.g. a DEM force): along one
    half-stroke its resistance is the constant |force_N| whatever the displacement, so cap = |force_N|,
    s_cap = 0, envelope = cap, s_of_force = 0 (it does not move while the actuator force is below the cap,
    and takes all the travel beyond the other pair's resistance once reached); its foot angle is not
    modelled and keeps its value; work = cap s."""

    def __init__(self, force_N: float, state: PairState, direction: int):
        self.cap = abs(force_N)
        self.s_cap = 0.0
        self.theta0 = state.theta
        self.direction = direction
        self.kinks: list = []

    def envelope(self, s: float) -> float:
        return self.cap

    def s_of_force(self, F: float, at_cap: bool = False) -> float:
        return 0.0

    def force(self, s: float) -> float:
        return self.cap

    def theta_at(self, s: float) -> float:
        return self.theta0

    def work(self, s: float) -> float:
        return self.cap * s if s > 0 else 0.0

    def end_state(self, st: PairState, s: float) -> PairState:
        return st if s <= 0.0 else PairState(st.theta, self.direction)


class PerPairLaw:
    """A Burrower law that gives the front and the rear pair each its own law: RFT (force None) or an
    external force (ExternalForceHalfStroke).  Burrower starts the front's half-stroke first, then the
    rear's, so the calls alternate front, rear.  set_force changes one pair's external force (the
    Burrower's set_external_force closes and reopens the running half-stroke for it)."""

    def __init__(self, design: FootDesign, mobilisation_m: float = 0.0, front_force_N: float | None = None,
                 rear_force_N: float | None = None):
        self.rft = RftPairLaw(design, mobilisation_m)
        self.forces = [front_force_N, rear_force_N]
        self._next = 0

    def start(self, state: PairState, direction: int, orientation: int):
        F = self.forces[self._next]
        self._next = 1 - self._next
        if F is None:
            return self.rft.start(state, direction, orientation)
        return ExternalForceHalfStroke(F, state, direction)
