"""Stage forces RF_1..RF_4 of one foot and of a foot pair with its intruder (paper Sec. 3.3.1, Eq. 2-5).

The derivation and the choices behind it: docs/locomotion.md, section rft_model.forces.
"""
from __future__ import annotations

import math

import numpy as np

from .media import F1_OVER_F23, f_1, f_23


class StageForces:
    """The RFT forces of one design (per plate, and for the pair with its intruder)."""

    def __init__(self, design):
        a = design.medium.alpha_x_N_per_m3
        self.design = design
        #: alpha_x z h, N/m: anchoring force per unit width of resistive plane.
        self.k_N_per_m = a * design.depth_m * design.h_m
        #: z l h alpha_x, N: the RFT force scale of one plate.
        self.plate_N = a * design.depth_m * design.l_m * design.h_m
        self.intruder_N = self.k_N_per_m * design.w_c_m
        #: the two strips between the intruder's faces and the hinges: part of the anchoring plane (Eq. 2 spans
        #: tip to tip), open to the grains when penetrating.  0 for the paper's geometry.
        self.hinge_strips_N = self.k_N_per_m * 2.0 * design.hinge_offset_m

    # one plate ("one foot" of the paper's Fig. 10 B1/B2, intruder subtracted) --------------------
    def plate_anchor(self, theta):
        """Eq. 2 per plate: alpha_x z h l sin(theta)."""
        return self.k_N_per_m * self.design.l_m * np.sin(theta)

    def plate_penetrate(self, theta):
        """Eq. 4 per plate, physical convention: F^_1(cos th) cos th + F^_23(sin th) sin th."""
        c, s = np.cos(theta), np.sin(theta)
        return self.plate_N * (F1_OVER_F23 * f_1(c) * c + f_23(s) * s)

    # a pair with its intruder (Fig. 10 B3) ------------------------------------------------------
    def pair_anchor(self, theta):
        """RF_1 (Eq. 2): alpha_x z h (2 l sin(theta) + w_c + 2 hinge_offset); RF_2 (Eq. 3) is its value at
        theta_max."""
        return 2.0 * self.plate_anchor(theta) + self.intruder_N + self.hinge_strips_N

    def pair_penetrate(self, theta):
        """RF_3 (Eq. 4); RF_4 (Eq. 5) is its value at theta_min."""
        return 2.0 * self.plate_penetrate(theta) + self.intruder_N

    def pair_anchor_inverse(self, force_N: float) -> float:
        """The angle at which the pair's anchoring force equals force_N (clamped to [0, pi/2])."""
        sin_th = (force_N / self.k_N_per_m - self.design.w_c_m - 2.0 * self.design.hinge_offset_m) / (
            2.0 * self.design.l_m)
        return math.asin(min(1.0, max(0.0, sin_th)))

    @property
    def RF2_N(self) -> float:
        return float(self.pair_anchor(self.design.theta_max_rad))

    @property
    def RF4_N(self) -> float:
        return float(self.pair_penetrate(self.design.theta_min_rad))

    @property
    def F_c_N(self) -> float:
        """Mean closed-foot force of one foot (a plate at theta_min penetrating), the paper's
        normalisation of Fig. 10 B1/B2."""
        return float(self.plate_penetrate(self.design.theta_min_rad))


def mobilised(force_N, s_m, theta_rev_force_N, mobilisation_m: float):
    """The optional force-mobilisation law of rft_model (off for mobilisation_m = 0): after a reversal
    (or the start of a drag) the resistance rises as K s with K = R(theta at the reversal) / d_m, capped by
    the current RFT value (rft_model.locomotion explains the law)."""
    if mobilisation_m <= 0.0:
        return force_N
    return np.minimum(force_N, theta_rev_force_N / mobilisation_m * np.asarray(s_m, dtype=float))


def stage_path(design, kind: str, distance_m: float, n: int = 201, reverse_at_m: float | None = None,
               mobilisation_m: float = 0.0, theta_start_rad: float | None = None):
    """theta(x) and the stage forces along a prescribed drag (Fig. 10).

    kind: "opening" (from theta_min, anchoring: RF_1 then RF_2), "closing" (from theta_max, penetrating:
    RF_3 then RF_4), or "reversal" (opening from theta_min for reverse_at_m, then closing from the
    reached angle for the rest: the loading reversal).  With mobilisation_m > 0 the forces follow the
    mobilisation law from the start of the drag and again from the reversal.  Returns a dict of arrays:
    x_m, theta_rad, force_plate_N (one foot), force_pair_N (pair + intruder), force_norm
    (force_plate_N / F_c).  theta_start_rad overrides the starting angle (default theta_min for opening
    and reversal, theta_max for closing), e.g. to start where a DEM run starts.
    """
    if kind not in ("opening", "closing", "reversal"):
        raise ValueError(f"kind must be opening, closing or reversal, got {kind!r}")
    if not (math.isfinite(distance_m) and distance_m > 0):
        raise ValueError(f"distance_m must be > 0, got {distance_m!r}")
    if not (math.isfinite(mobilisation_m) and mobilisation_m >= 0):
        raise ValueError(f"mobilisation_m must be >= 0 (0 = off), got {mobilisation_m!r}")
    kin = design.kinematics()
    F = StageForces(design)
    x = np.linspace(0.0, distance_m, n)
    dm = mobilisation_m
    th_start = (design.theta_max_rad if kind == "closing" else design.theta_min_rad) \
        if theta_start_rad is None else float(theta_start_rad)
    if not (math.isfinite(th_start) and 0.0 <= th_start <= design.theta_max_rad):
        raise ValueError(f"theta_start_rad must be in [0, theta_max], got {theta_start_rad!r}")
    if kind == "opening":
        th = kin.opened(th_start, x)
        plate = mobilised(F.plate_anchor(th), x, F.plate_anchor(th[0]), dm)
        pair = mobilised(F.pair_anchor(th), x, F.pair_anchor(th[0]), dm)
    elif kind == "closing":
        th = kin.closed(th_start, x)
        plate = mobilised(F.plate_penetrate(th), x, F.plate_penetrate(th[0]), dm)
        pair = mobilised(F.pair_penetrate(th), x, F.pair_penetrate(th[0]), dm)
    else:
        xr = distance_m / 2 if reverse_at_m is None else reverse_at_m
        if not (0 < xr < distance_m):
            raise ValueError(f"reverse_at_m must be in (0, {distance_m}), got {xr!r}")
        opening = x <= xr
        th = np.empty_like(x)
        th[opening] = kin.opened(th_start, x[opening])
        th_rev = float(kin.opened(th_start, xr))
        th[~opening] = kin.closed(th_rev, x[~opening] - xr)
        s_leg = np.where(opening, x, x - xr)
        th0 = th_start
        plate = np.where(opening, mobilised(F.plate_anchor(th), s_leg, F.plate_anchor(th0), dm),
                         mobilised(F.plate_penetrate(th), s_leg, F.plate_penetrate(th_rev), dm))
        pair = np.where(opening, mobilised(F.pair_anchor(th), s_leg, F.pair_anchor(th0), dm),
                        mobilised(F.pair_penetrate(th), s_leg, F.pair_penetrate(th_rev), dm))
    return {"x_m": x, "theta_rad": th, "force_plate_N": plate, "force_pair_N": pair,
            "force_norm": plate / F.F_c_N}
