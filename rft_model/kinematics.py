"""Foot angle theta(x) along the displacement, with hysteresis (paper Sec. 3.3.1).

Opening (dragged in the anchoring direction): theta_open(x) = O1 x^2 + O2 x + O3, saturating at theta_max.
Closing (dragged in the penetrating direction): theta_close(x) = C1 exp(C2 x) + C3 exp(C4 x), held at the
closed limit theta_min.

Hysteresis: the state of a foot is its angle.  A displacement in either direction continues along that
direction's law from the point of the law at which the angle equals the current angle, so a reversal at
any partial angle continues from the current angle without a jump.

Angles in rad, displacements in m.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq, curve_fit

#: A foot counts as "fully closed" once the closing law is within this of theta_min (this project's
#: reading of "fully closed at about 10 deg", Sec. 4.2), and the exponential closing law is
#: calibrated so that it is reached at the design's closing distance.
CLOSED_TOLERANCE_RAD = math.radians(1.0)


def default_coefficients(theta_min, theta_max, opening_distance_m, closing_distance_m):
    """The default (O1, O2, O3) and (C1, C2, C3, C4) calibrated from the distances (scalars or arrays).

    Opening: the quadratic from theta_min with its vertex at (D_O, theta_max).  Closing: C1 = theta_max -
    theta_min, C3 = theta_min, C4 = 0 and C2 such that the angle is within CLOSED_TOLERANCE_RAD of
    theta_min at D_C.
    """
    span = np.asarray(theta_max) - np.asarray(theta_min)
    D = np.asarray(opening_distance_m)
    rate = np.log(np.maximum(span, CLOSED_TOLERANCE_RAD * math.e) / CLOSED_TOLERANCE_RAD) / np.asarray(closing_distance_m)
    return (-span / D**2, 2.0 * span / D, theta_min), (span, -rate, theta_min, 0.0)


@dataclass(frozen=True)
class FootKinematics:
    """The opening and closing laws of one foot and its stops (rad, m)."""

    theta_min: float
    theta_max: float
    O: tuple  # (O1 rad/m^2, O2 rad/m, O3 rad)
    C: tuple  # (C1 rad, C2 1/m, C3 rad, C4 1/m)

    @classmethod
    def from_design(cls, d) -> "FootKinematics":
        """Coefficients from the design's fitted values, or calibrated from its distances
        (default_coefficients)."""
        O_def, C_def = default_coefficients(d.theta_min_rad, d.theta_max_rad, d.opening_distance_m,
                                            d.closing_distance_m)
        O = tuple(float(c) for c in (d.opening_coeffs if d.opening_coeffs is not None else O_def))
        C = tuple(float(c) for c in (d.closing_coeffs if d.closing_coeffs is not None else C_def))
        k = cls(d.theta_min_rad, d.theta_max_rad, O, C)
        k._check()
        return k

    def _check(self):
        O1, O2, _ = self.O
        if not all(math.isfinite(c) for c in self.O + self.C):
            raise ValueError("kinematics coefficients must be finite")
        if self.theta_max > self.theta_min and O2 <= 0.0:
            raise ValueError(f"opening law must rise at its start: O2 must be > 0, got {O2!r}")
        C1, C2, C3, C4 = self.C
        if C1 < 0 or C2 > 0 or C4 > 0:
            raise ValueError("closing law must fall: need C1 >= 0, C2 <= 0, C4 <= 0")

    # --- opening law -------------------------------------------------------------------------
    @property
    def theta_sat(self) -> float:
        """Angle at which opening saturates: theta_max, or the quadratic's vertex if lower."""
        O1, O2, O3 = self.O
        if O1 < 0.0:
            return min(self.theta_max, O3 - O2 * O2 / (4.0 * O1))
        return self.theta_max

    @property
    def x_sat(self) -> float:
        """Displacement along the opening law at which it saturates."""
        return float(self.x_open(self.theta_sat))

    def theta_open(self, x):
        """Opening law; held at theta_sat from x_sat on (the quadratic is not followed past it)."""
        O1, O2, O3 = self.O
        x = np.minimum(np.asarray(x, dtype=float), self.x_sat)
        return np.minimum(self.theta_sat, O1 * x * x + O2 * x + O3)

    def x_open(self, theta):
        """Inverse of the rising branch of the opening quadratic (theta <= theta_sat)."""
        O1, O2, O3 = self.O
        dth = np.asarray(theta, dtype=float) - O3
        disc = np.maximum(O2 * O2 + 4.0 * O1 * dth, 0.0)
        return 2.0 * dth / (O2 + np.sqrt(disc))

    def opened(self, theta0: float, s):
        """Angle after an opening displacement s >= 0 from angle theta0 (hysteretic)."""
        sat = self.theta_sat
        if theta0 >= sat:
            return np.full_like(np.asarray(s, dtype=float), theta0)
        return self.theta_open(self.x_open(theta0) + np.asarray(s, dtype=float))

    def opened_fn(self, theta0: float, arrays: bool = False):
        """``opened(theta0, s)`` as a function of s alone, its set-up done once: the same operations in
        the same order (numpy's kernels), for one float s (arrays=False: root searches call it many
        times) or for arrays of s."""
        sat = self.theta_sat
        if theta0 >= sat:
            return (lambda s: np.full_like(s, theta0)) if arrays else (lambda s: theta0)
        O1, O2, O3 = self.O
        x0, x_sat = float(self.x_open(theta0)), self.x_sat
        least = np.minimum if arrays else min
        def theta(s):
            x = least(x0 + s, x_sat)
            return least(sat, O1 * x * x + O2 * x + O3)
        return theta

    def opening_distance_to(self, theta0: float, theta: float) -> float:
        """Opening displacement from theta0 to theta (theta0 <= theta <= theta_sat)."""
        return float(self.x_open(theta) - self.x_open(theta0))

    # --- closing law -------------------------------------------------------------------------
    def _closing_raw(self, x):
        C1, C2, C3, C4 = self.C
        return C1 * np.exp(C2 * x) + C3 * np.exp(C4 * x)

    def theta_close(self, x):
        return np.maximum(self.theta_min, self._closing_raw(np.asarray(x, dtype=float)))

    def x_close(self, theta: float) -> float:
        """Inverse of the closing law for theta above theta_min (analytic when C4 = 0)."""
        C1, C2, C3, C4 = self.C
        if C4 == 0.0:
            if C2 == 0.0 or theta - C3 <= 0.0 or C1 == 0.0:
                return math.inf
            return math.log((theta - C3) / C1) / C2
        g = lambda x: float(self._closing_raw(x)) - theta
        lo, hi = 0.0, 0.0
        step = 0.01
        while g(lo) < 0.0:
            lo -= step
            step *= 2.0
            if step > 1e6:
                return -math.inf
        step = 0.01
        while g(hi) > 0.0:
            hi += step
            step *= 2.0
            if step > 1e6:
                return math.inf
        if lo == hi:
            return lo
        return brentq(g, lo, hi, xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200)

    def closed(self, theta0: float, s):
        """Angle after a closing displacement s >= 0 from angle theta0 (hysteretic)."""
        s = np.asarray(s, dtype=float)
        if theta0 <= self.theta_min:
            return np.full_like(s, self.theta_min)
        x0 = self.x_close(theta0)
        if not math.isfinite(x0):
            return np.full_like(s, max(theta0, self.theta_min))
        return np.minimum(theta0, self.theta_close(x0 + s))

    def closed_fn(self, theta0: float, arrays: bool = False):
        """``closed(theta0, s)`` as a function of s alone (see ``opened_fn``)."""
        lo = self.theta_min
        const = (lambda v: (lambda s: np.full_like(s, v))) if arrays else (lambda v: (lambda s: v))
        if theta0 <= lo:
            return const(lo)
        x0 = self.x_close(theta0)
        if not math.isfinite(x0):
            return const(max(theta0, lo))
        C1, C2, C3, C4 = self.C
        exp = np.exp
        if arrays:
            return lambda s: np.minimum(theta0, np.maximum(lo, C1 * exp(C2 * (x0 + s)) + C3 * exp(C4 * (x0 + s))))
        def theta(s):
            x = x0 + s
            return min(theta0, max(lo, float(C1 * exp(C2 * x) + C3 * exp(C4 * x))))
        return theta


def _opening_model(x, O1, O2, O3, theta_max):
    if O1 < 0.0:
        x = np.minimum(x, -O2 / (2.0 * O1))      # held at the vertex, as FootKinematics.theta_open
    return np.minimum(theta_max, O1 * x * x + O2 * x + O3)


def _closing_model(x, C1, C2, C3, C4):
    return C1 * np.exp(C2 * x) + C3 * np.exp(C4 * x)


def fit_opening(x_m, theta_rad, theta_max_rad: float):
    """Re-fit (O1, O2, O3) of the saturating opening quadratic to theta(x) data (experiment or DEM).

    Returns (coeffs, rms_residual_rad).
    """
    x = np.asarray(x_m, dtype=float)
    th = np.asarray(theta_rad, dtype=float)
    if x.shape != th.shape or x.size < 3 or not (np.all(np.isfinite(x)) and np.all(np.isfinite(th))):
        raise ValueError("fit_opening needs at least 3 finite (x, theta) points of equal length")
    span = max(theta_max_rad - th.min(), 1e-6)
    reach = max(np.ptp(x), 1e-6)
    p0 = (-span / reach**2, 2 * span / reach, float(th[0]))
    popt, _ = curve_fit(lambda xx, a, b, c: _opening_model(xx, a, b, c, theta_max_rad), x, th, p0=p0, maxfev=20000)
    res = th - _opening_model(x, *popt, theta_max_rad)
    return tuple(float(p) for p in popt), float(np.sqrt(np.mean(res**2)))


def fit_closing(x_m, theta_rad):
    """Re-fit (C1, C2, C3, C4) of the double-exponential closing law to theta(x) data.

    Returns (coeffs, rms_residual_rad).
    """
    x = np.asarray(x_m, dtype=float)
    th = np.asarray(theta_rad, dtype=float)
    if x.shape != th.shape or x.size < 4 or not (np.all(np.isfinite(x)) and np.all(np.isfinite(th))):
        raise ValueError("fit_closing needs at least 4 finite (x, theta) points of equal length")
    reach = max(np.ptp(x), 1e-6)
    lo = float(th.min())
    p0 = (float(th[0]) - lo, -3.0 / reach, lo, -0.01 / reach)
    bounds = ([0.0, -1e4, -np.pi, -1e4], [np.pi, 0.0, np.pi, 0.0])
    popt, _ = curve_fit(_closing_model, x, th, p0=p0, bounds=bounds, maxfev=20000)
    res = th - _closing_model(x, *popt)
    return tuple(float(p) for p in popt), float(np.sqrt(np.mean(res**2)))
