"""Which mobilisation length d_m, if any, reproduces a published translation ratio (Sec. 4.3)."""
from __future__ import annotations

import math

from scipy.optimize import brentq

from .locomotion import burrow
from .references import paper_rt_45FJ, value

#: Published R_T of the burrower with 45-FJ feet (Sec. 4.3, Table 1): stroke m -> R_T (rft_model.references).
PAPER_RT_45FJ = paper_rt_45FJ()


def mobilisation_for_ratio(design, stroke_m: float, target_ratio: float, period_s: float = value("period_45FJ_100mm_s"),
                           lo_m: float = 0.005, hi_m: float = 0.050) -> float | None:
    """d_m (m) in [lo_m, hi_m] at which the model's R_T equals target_ratio, or None if not bracketed.

    R_T falls with d_m over this range (it is not monotone below a few mm), so the root is unique there.
    """
    f = lambda dm: burrow(design, stroke_m, period_s, mobilisation_m=dm,
                           trajectory=False).translation_ratio - target_ratio
    flo, fhi = f(lo_m), f(hi_m)
    if not (math.isfinite(flo) and math.isfinite(fhi)) or flo * fhi > 0:
        return None
    return brentq(f, lo_m, hi_m, xtol=1e-6)
