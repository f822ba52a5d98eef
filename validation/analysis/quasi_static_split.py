"""The quasi-static master's split rule and its measures, pure maths (validation.run.quasi_static drives the pairs).

The derivation and the choices behind it: docs/coupling.md, section validation.run.quasi_static.
"""
from __future__ import annotations

import math


def front_share(resist_front_N: float, resist_rear_N: float, width_N: float, rail_friction_N: float = 0.0) -> float:
    """The share of the next extension increment the front pair takes, in [0, 1].

    The body's balance with the pairs rigid-plastic: the pair that resists less moves (front + rear
    resistance = rail friction, signed along the body's motion).  With D = R_rear - R_front the front
    takes all of it when D > rail friction (the rear anchors), none when D < -rail friction (the front
    anchors), half (the body stands on the rail) in between.  The regularisation: the step from one case to
    the other is smoothed over width_N, phi = (1 + tanh(S / width)) / 2, S = D less the rail friction."""
    D = resist_rear_N - resist_front_N
    S = math.copysign(max(0.0, abs(D) - rail_friction_N), D)
    if width_N <= 0.0:
        return 1.0 if S > 0.0 else (0.0 if S < 0.0 else 0.5)
    return 0.5 * (1.0 + math.tanh(S / width_N))


def chatter_step_m(width_N: float, stiffness_front_N_per_m: float, stiffness_rear_N_per_m: float) -> float:
    """The extension increment above which the lagged split rule chatters (docs/coupling.md): the loop
    D_{n+1} = D_n - (k_f + k_r) step phi'(D_n) D_n has gain below 1 where step < 4 width / (k_f + k_r),
    k the pairs' tangent stiffness |dR/ds| (N/m).  Past it the share alternates from one exchange to the next
    (it stays in [0, 1]: the master cannot diverge, its error grows with the step)."""
    k = stiffness_front_N_per_m + stiffness_rear_N_per_m
    return math.inf if k <= 0.0 else 4.0 * width_N / k


def cycle_translation_ratios(body_at_cycle_starts_m: list, stroke_m: float) -> list:
    """R_T of each cycle (Eq. 1): the body's travel from one start of extension to the next over the stroke."""
    return [(b - a) / stroke_m for a, b in zip(body_at_cycle_starts_m, body_at_cycle_starts_m[1:])]
