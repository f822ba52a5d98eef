"""Net work per cycle of one foot over a theta_max x stroke grid (paper Fig. 11, Sec. 4.2).

One cycle, as the paper assumes (D_O = D_C = stroke): a foot (one plate, the intruder cancels) starts
closed at theta_min, is dragged the stroke in the anchoring direction (opening, Eq. 2-3), then the stroke
in the penetrating direction (closing from the angle it reached, Eq. 4-5).  Net work = anchoring work -
penetrating work.  The opening and closing distances of each theta_max follow the design table's scaling
assumption (designs.SCALING_ASSUMPTION).  Vectorised over the grid with Gauss-Legendre quadrature.
"""
from __future__ import annotations

import numpy as np

from .designs import design, scaled_closing_distance_m, scaled_opening_distance_m
from .forces import StageForces
from .kinematics import default_coefficients
from .references import published

_GL_X, _GL_W = np.polynomial.legendre.leggauss(48)

#: Paper's reading of Fig. 11: the optimum theta_max for a 60 mm stroke (Sec. 4.2; rft_model.references).
PAPER_OPTIMUM_60MM_DEG = published("workmap_optimum_60mm_deg").value


def _gl(a, b):
    """Nodes and weights of Gauss-Legendre on [a, b] (arrays broadcast; nodes on the last axis)."""
    a = np.asarray(a)[..., None]
    b = np.asarray(b)[..., None]
    half = 0.5 * (b - a)
    return a + half * (_GL_X + 1.0), half * _GL_W


def work_map(theta_max_deg, stroke_mm, base: str = "45-FJ"):
    """Net work per cycle (J) of one foot, array of shape (len(theta_max_deg), len(stroke_mm)).

    base: the design whose geometry, depth, medium and theta_min are used (FJ by default, as Fig. 11).
    """
    th_deg = np.atleast_1d(np.asarray(theta_max_deg, dtype=float))
    s_mm = np.atleast_1d(np.asarray(stroke_mm, dtype=float))
    if np.any(~np.isfinite(th_deg)) or np.any(th_deg <= 0) or np.any(th_deg >= 90):
        raise ValueError("theta_max_deg must lie in (0, 90) deg")
    if np.any(~np.isfinite(s_mm)) or np.any(s_mm <= 0):
        raise ValueError("stroke_mm must be > 0")
    d = design(base)
    F = StageForces(d)
    th_min = d.theta_min_rad
    if np.any(np.radians(th_deg) < th_min):
        raise ValueError(f"theta_max_deg must be >= the base design's theta_min ({d.theta_min_deg:g} deg)")
    th_max = np.radians(th_deg)[:, None]                       # (T, 1)
    s = (s_mm * 1e-3)[None, :]                                # (1, S)
    D_O = scaled_opening_distance_m(th_deg)[:, None] * np.ones_like(s)
    D_C = np.vectorize(lambda a: scaled_closing_distance_m(a, d.flexible_joint))(th_deg)[:, None] * np.ones_like(s)
    (O1, O2, O3), (C1, C2, C3, _) = default_coefficients(th_min, th_max, D_O, D_C)   # kinematics' defaults
    # opening along O1 x^2 + O2 x + O3 up to its vertex at D_O, then held at th_max
    x_sat = np.minimum(s, D_O)
    xq, wq = _gl(np.zeros_like(x_sat), x_sat)
    th_open = O1[..., None] * xq**2 + O2[..., None] * xq + O3
    w_open = np.sum(wq * F.plate_anchor(th_open), axis=-1) + (s - x_sat) * F.plate_anchor(th_max)
    th_reached = O1 * x_sat**2 + O2 * x_sat + O3
    # closing from th_reached along C1 exp(C2 x) + C3, continued from that angle (the hysteresis rule)
    yq, vq = _gl(np.zeros_like(s), s)
    th_close = C3 + (th_reached - C3)[..., None] * np.exp(C2[..., None] * yq)
    w_close = np.sum(vq * F.plate_penetrate(th_close), axis=-1)
    return w_open - w_close


def optimum_theta_max(theta_max_deg, stroke_mm, base: str = "45-FJ"):
    """theta_max (deg) of largest net work for each stroke, refined by a parabola through the best
    grid point and its neighbours; also returns whether the optimum lies strictly inside the grid."""
    th = np.asarray(theta_max_deg, dtype=float)
    W = work_map(th, stroke_mm, base)
    i = np.argmax(W, axis=0)
    interior = (i > 0) & (i < len(th) - 1)
    best = th[i].astype(float)
    for j in np.nonzero(interior)[0]:
        k = i[j]
        y0, y1, y2 = W[k - 1, j], W[k, j], W[k + 1, j]
        den = y0 - 2 * y1 + y2
        if den < 0:
            h = th[k + 1] - th[k]
            best[j] = th[k] + 0.5 * h * (y0 - y2) / den
    return best, interior, W


def optimum_at(stroke_mm: float, theta_max_deg=np.linspace(20.0, 80.0, 601), base: str = "45-FJ") -> float:
    """The optimum theta_max (deg) at one stroke on a 0.1 deg grid, NaN if it is at the grid's edge."""
    best, interior, _ = optimum_theta_max(theta_max_deg, [stroke_mm], base)
    return float(best[0]) if interior[0] else float("nan")


def crossover_stroke_mm(theta_a_deg: float, theta_b_deg: float, stroke_mm=np.linspace(10.0, 150.0, 1401),
                        base: str = "45-FJ") -> float:
    """The smallest stroke (mm, on a 0.1 mm grid) at which theta_max b gives more net work than a (Fig. 11;
    Sec. 4.3 for 60 against 45 deg), NaN if none on the grid."""
    s = np.asarray(stroke_mm, dtype=float)
    w = work_map([theta_a_deg, theta_b_deg], s, base)
    beats = s[w[1] > w[0]]
    return float(beats.min()) if beats.size else float("nan")
