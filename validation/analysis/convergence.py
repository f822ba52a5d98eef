"""Resolution studies: observed order and Roache's grid convergence index (GCI) from three resolutions.

The procedure is the one the ASME V&V 20 standard and Celik et al. (2008, J. Fluids Eng. 130:078001) state
for three grids with a non-constant refinement ratio: the observed order p solves
p = |ln|e32/e21| + q(p)| / ln r21 with q(p) = ln((r21^p - s) / (r32^p - s)), s = sign(e32/e21), and
GCI_fine = Fs |(f1 - f2)/f1| / (r21^p - 1) with the safety factor Fs = 1.25.  Here the "grid size" is the
DEM grain diameter: f1 is the finest resolution's value.
"""
from __future__ import annotations

import math

SAFETY_FACTOR = 1.25        # three resolutions (Roache)


def convergence(h: tuple[float, float, float], f: tuple[float, float, float], max_iter: int = 200) -> dict:
    """``h`` = (fine, medium, coarse) sizes, ``f`` their values.  Returns the trend ("monotone",
    "oscillatory" or "flat"), the observed order p, the extrapolated value and GCI_fine (relative), each None
    where the trend does not allow it."""
    h1, h2, h3 = (float(x) for x in h)
    f1, f2, f3 = (float(x) for x in f)
    if not (0 < h1 < h2 < h3) or not all(math.isfinite(x) for x in (f1, f2, f3)):
        raise ValueError(f"convergence needs finite values on sizes fine < medium < coarse, got h={h}, f={f}")
    r21, r32 = h2 / h1, h3 / h2
    e21, e32 = f2 - f1, f3 - f2
    out = {"h": [h1, h2, h3], "f": [f1, f2, f3], "r21": r21, "r32": r32, "trend": None, "observed_order": None,
           "extrapolated": None, "gci_fine_rel": None, "gci_fine_abs": None}
    if e21 == 0 or e32 == 0:
        out["trend"] = "flat"
        return out
    ratio = e32 / e21
    s = 1.0 if ratio > 0 else -1.0
    out["trend"] = "monotone" if s > 0 else "oscillatory"
    if s < 0:
        return out
    p = abs(math.log(abs(ratio))) / math.log(r21)
    for _ in range(max_iter):
        q = math.log((r21 ** p - s) / (r32 ** p - s))
        p_new = abs(math.log(abs(ratio)) + q) / math.log(r21)
        if abs(p_new - p) < 1e-13:
            p = p_new
            break
        p = p_new
    f_ext = (r21 ** p * f1 - f2) / (r21 ** p - 1)
    out.update(observed_order=p, extrapolated=f_ext)
    if f1 != 0:
        rel = SAFETY_FACTOR * abs((f1 - f2) / f1) / (r21 ** p - 1)
        out.update(gci_fine_rel=rel, gci_fine_abs=rel * abs(f1))
    return out
