"""Command line of the RFT model: ``python -m rft_model {work-map,burrow,pair-motion} ... [--json]``.

Bad input gets one line on stderr and exit status 2.
"""
from __future__ import annotations

import argparse
import json
import math
import sys

import numpy as np

from .dem_law import DESIGN_TRANSFER_ASSUMPTION, predict
from .designs import DESIGNS, SCALING_ASSUMPTION, design
from .locomotion import burrow, pair_motion

LAWS = ("paper", "dem-calibrated")
from .references import published, value
from .workmap import PAPER_OPTIMUM_60MM_DEG, optimum_theta_max

_PERIOD_S = value("period_45FJ_100mm_s")


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message}\n")


def _finite(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"must be finite, got {text!r}")
    return v


def _burrow_arguments(b):
    """The burrower's options, shared by burrow and pair-motion."""
    b.add_argument("--design", default="45-FJ", help=f"one of {', '.join(DESIGNS)} (default 45-FJ)")
    b.add_argument("--stroke-mm", type=_finite, required=True, help="actuator stroke, mm (> 0)")
    b.add_argument("--period-s", type=_finite, default=_PERIOD_S,
                   help=f"drive period, s (default {_PERIOD_S:g}, the paper's run, Sec. 4.3)")
    b.add_argument("--mobilisation-mm", type=_finite, default=0.0,
                   help="force mobilisation length after a reversal, mm (default 0 = off)")
    b.add_argument("--law", choices=LAWS, default="paper",
                   help="pair force law: paper (the paper's RFT, Eq. 2-5; default) or dem-calibrated (fitted to the "
                        "archived DEM calibration runs, rft_model/calibration/dem_calibrated.json)")
    b.add_argument("--compliance-n-per-m", type=_finite, default=None,
                   help="series stiffness behind each foot pair, N/m (default: rigid)")


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="python -m rft_model", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True, parser_class=_Parser)
    w = sub.add_parser("work-map", help="net work per cycle of one foot; optimum theta_max (paper Fig. 11)")
    w.add_argument("--stroke-mm", type=_finite, required=True, help="stroke, mm (> 0)")
    w.add_argument("--theta-max-from-deg", type=_finite, default=20.0, help="grid start, deg (default 20)")
    w.add_argument("--theta-max-to-deg", type=_finite, default=80.0, help="grid end, deg (default 80)")
    w.add_argument("--n", type=int, default=121, help="grid points in theta_max (default 121)")
    w.add_argument("--json", action="store_true", help="print JSON")
    b = sub.add_parser("burrow", help="quasi-static free locomotion; translation ratio R_T")
    _burrow_arguments(b)
    b.add_argument("--json", action="store_true", help="print JSON")
    m = sub.add_parser("pair-motion", help="one pair's legs over the last cycles of a burrow run (for driving "
                       "a DEM foot pair through the motion the model predicts)")
    _burrow_arguments(m)
    m.add_argument("--pair", choices=("front", "rear"), default="front", help="which pair (default front)")
    m.add_argument("--cycles", type=int, default=3, help="cycles of legs, from the end of the run (default 3)")
    m.add_argument("--json", action="store_true", help="print JSON")
    return p


def _work_map(a) -> dict:
    if a.n < 3 or a.n > 100_000:
        raise ValueError(f"--n must be in [3, 100000], got {a.n}")
    if not (0 < a.theta_max_from_deg < a.theta_max_to_deg < 90):
        raise ValueError("theta_max grid must satisfy 0 < --theta-max-from-deg < --theta-max-to-deg < 90 deg")
    if a.stroke_mm <= 0:
        raise ValueError(f"--stroke-mm must be > 0 mm, got {a.stroke_mm:g}")
    th = np.linspace(a.theta_max_from_deg, a.theta_max_to_deg, a.n)
    best, interior, W = optimum_theta_max(th, [a.stroke_mm])
    out = {
        "stroke_mm": a.stroke_mm,
        "optimal_theta_max_deg": float(best[0]),
        "optimum_inside_grid": bool(interior[0]),
        "net_work_at_optimum_J": float(W[:, 0].max()),
        "assumption": SCALING_ASSUMPTION,
    }
    if a.stroke_mm == 60:
        out["paper_optimal_theta_max_deg"] = PAPER_OPTIMUM_60MM_DEG
        out["paper_source"] = "Kim et al. 2023, Sec. 4.2 / Fig. 11: " + published("workmap_optimum_60mm_deg").sentence
    return out


def _burrow(a, keep_result: bool = False):
    if a.stroke_mm <= 0:
        raise ValueError(f"--stroke-mm must be > 0 mm, got {a.stroke_mm:g}")
    if a.mobilisation_mm < 0:
        raise ValueError(f"--mobilisation-mm must be >= 0 mm (0 = off), got {a.mobilisation_mm:g}")
    if a.compliance_n_per_m is not None and not 0 < a.compliance_n_per_m <= 1e9:
        raise ValueError(f"--compliance-n-per-m must be in (0, 1e9] N/m, got {a.compliance_n_per_m:g}")
    d = design(a.design)
    extra = {"translation_ratio_u": None}
    if a.law == "dem-calibrated":
        if a.mobilisation_mm != 0:
            raise ValueError("--mobilisation-mm belongs to --law paper (the DEM-calibrated law has its own "
                             "mobilisation); drop it or use --law paper")
        r, extra = predict(d, a.stroke_mm * 1e-3, a.period_s, a.compliance_n_per_m)
        if a.design != "45-FJ":
            extra["law_assumption"] = DESIGN_TRANSFER_ASSUMPTION
    else:
        r = burrow(d, a.stroke_mm * 1e-3, a.period_s, mobilisation_m=a.mobilisation_mm * 1e-3,
                   compliance_n_per_m=a.compliance_n_per_m)
    if keep_result:
        return r
    out = r.summary()
    out.update(extra)
    out["periodic"] = r.cycles_to_periodic is not None
    if a.design != "45-FJ" or a.stroke_mm not in (30, 100):
        out["assumption"] = SCALING_ASSUMPTION
    return out


def _pair_motion(a) -> dict:
    if not 1 <= a.cycles <= 4:
        raise ValueError(f"--cycles must be in [1, 4] (a DEM deck takes up to 8 legs), got {a.cycles}")
    r = _burrow(a, keep_result=True)
    out = pair_motion(r, a.pair, a.cycles)
    out.update(design=a.design, stroke_mm=a.stroke_mm, law=a.law, compliance_n_per_m=a.compliance_n_per_m,
               translation_ratio=r.translation_ratio, periodic=r.cycles_to_periodic is not None)
    return out


def main(argv=None) -> int:
    a = _parser().parse_args(argv)
    try:
        out = {"work-map": _work_map, "burrow": _burrow, "pair-motion": _pair_motion}[a.cmd](a)
    except ValueError as e:
        print(f"python -m rft_model {a.cmd}: error: {e}", file=sys.stderr)
        return 2
    if a.json:
        print(json.dumps(out, indent=2))
    else:
        for k, v in out.items():
            print(f"{k}: {v}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
