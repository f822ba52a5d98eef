"""Benchmark of the RFT model (``make bench``; not a test): the work map, the translation ratios and the
DEM-calibrated prediction (rft_model.dem_law.predict, 45-FJ, the central fit and the seeds).

Prints wall times side by side in one run, and what a finer grid or denser sampling buys; the calibrated
prediction against the paper law's (``burrow`` with the same stroke and period) and against the law as it
was before its tables and split were vectorised (a copy kept here, for this bench only), wall and CPU
time (the machine is shared: the CPU time is the steadier figure).
"""
from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from . import dem_law
from .dem_law import DemLawParameters
from .dem_tables import DENSE_TO_M, GRID_NODES, TAIL_NODES
from .designs import DESIGNS
from .halfstroke import ANCHOR, PENETRATE, PairState
from .locomotion import burrow
from .references import paper_period_s
from .workmap import optimum_theta_max

_XTOL = 1e-15
_RTOL = 4 * np.finfo(float).eps


def _timed(fn, repeat=3, clock=time.perf_counter):
    best = float("inf")
    for _ in range(repeat):
        t = clock()
        out = fn()
        best = min(best, clock() - t)
    return best, out


def _timed_both(fn, repeat):
    """(best wall s, best CPU s of this process, out): on a shared machine the CPU time is the steadier."""
    wall, out = _timed(fn, repeat)
    cpu, _ = _timed(fn, repeat, time.process_time)
    return wall, cpu, out


class _BeforeLaw:
    """dem_law.DemCalibratedLaw as it was before its tables and split were vectorised (bench only)."""

    name = "dem-calibrated"

    def __init__(self, design, params: DemLawParameters):
        self.design, self.params = design, params
        self.kin = design.kinematics()

    def start(self, state: PairState, direction: int, orientation: int) -> "_BeforeHalfStroke":
        mode = PENETRATE if direction * orientation > 0 else ANCHOR
        return _BeforeHalfStroke(self, state, mode, direction)


class _BeforeHalfStroke:
    """dem_law.TabulatedHalfStroke before: the same table, scalar methods only (so ``burrow`` steps it
    sample by sample through ``split`` and brentq, as it did)."""

    def __init__(self, law: _BeforeLaw, st: PairState, mode: str, direction: int):
        self.mode, self.direction = mode, direction
        kin, P = law.kin, law.params
        self.theta0 = th0 = st.theta
        if mode == ANCHOR:
            self._theta = lambda s: kin.opened(th0, s)
            s_kin = kin.opening_distance_to(th0, kin.theta_sat) if th0 < kin.theta_sat else 0.0
        else:
            self._theta = lambda s: kin.closed(th0, s)
            s_kin = 0.01
            while s_kin < 10.0 and float(self._theta(s_kin)) - float(self._theta(2 * s_kin)) > 1e-12:
                s_kin *= 2.0
        R = lambda s: P.steady(mode, self._theta(s))
        if st.last_dir != direction:              # a reversal (or the first motion): mobilise afresh
            d = P.mobilisation_length(mode, st.s_since_rev)
            self.s0 = 0.0
            self.K = float(P.steady(mode, th0)) / d if d > 0.0 else math.inf
        else:
            self.s0, self.K = st.s_since_rev, st.K
        kinks = [s_kin] if (mode == ANCHOR and s_kin > 0.0) else []     # saturation
        s_main = max(s_kin, 1e-3)
        if math.isfinite(self.K) and self.K > 0.0:
            r_hi = max(float(R(0.0)), float(R(s_kin)))
            s_ramp = max(0.0, r_hi / self.K - self.s0)
            g = lambda s: self.K * (self.s0 + s) - float(R(s))
            if s_ramp > 0.0 and g(0.0) < 0.0 < g(s_ramp):
                kinks.append(brentq(g, 0.0, s_ramp, xtol=_XTOL, rtol=_RTOL, maxiter=200))
            s_main = max(s_main, s_ramp)
        s_a = min(s_main, max(DENSE_TO_M, s_main if mode == ANCHOR else 0.0, max(kinks, default=0.0) + 0.01))
        s = np.unique(np.concatenate([np.linspace(0.0, s_a, GRID_NODES), np.linspace(s_a, s_main, TAIL_NODES),
                                      np.array(kinks, dtype=float)]))
        r = R(s)
        if math.isfinite(self.K):
            r = np.minimum(r, self.K * (self.s0 + s))
        self.s_n, self.r_n = s, np.asarray(r, dtype=float)
        self.M_n = np.maximum.accumulate(self.r_n)             # running maximum at the nodes
        self.W_n = np.concatenate([[0.0], np.cumsum(0.5 * np.diff(s) * (self.r_n[1:] + self.r_n[:-1]))])
        self.cap = float(self.M_n[-1])
        self.s_cap = self.s_of_force(self.cap)
        self.kinks = sorted(kinks)

    def _seg(self, s: float) -> int:
        return int(min(max(np.searchsorted(self.s_n, s, side="right") - 1, 0), len(self.s_n) - 2))

    def force(self, s: float) -> float:
        """Resistance (N) after a displacement s in this half-stroke (constant beyond the table)."""
        if s >= self.s_n[-1]:
            return float(self.r_n[-1])
        i = self._seg(s)
        t = (s - self.s_n[i]) / (self.s_n[i + 1] - self.s_n[i])
        return float(self.r_n[i] + t * (self.r_n[i + 1] - self.r_n[i]))

    def envelope(self, s: float) -> float:
        """Running maximum of the resistance over [0, s]."""
        if s >= self.s_n[-1]:
            return self.cap
        i = self._seg(s)
        return max(float(self.M_n[i]), self.force(s))

    def s_of_force(self, F: float, at_cap: bool = False) -> float:
        """First displacement at which the envelope reaches F (F <= cap)."""
        F = min(F, self.cap)
        j = int(np.searchsorted(self.M_n, F, side="left"))
        if j == 0:
            return 0.0
        r0, r1 = self.r_n[j - 1], self.r_n[j]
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
        return float(self.W_n[i] + 0.5 * (s - self.s_n[i]) * (self.r_n[i] + self.force(s)))

    def end_state(self, st: PairState, s: float) -> PairState:
        if s <= 0.0:
            return st
        return PairState(self.theta_at(s), self.direction, self.s0 + s, self.K)




def _predict_before(design, stroke_m, period_s, calibration):
    """dem_law.predict's runs and R_T with the law as it was (``_BeforeLaw``): (R_T central, [R_T per seed])."""
    laws = [_BeforeLaw(design, DemLawParameters.from_dict(calibration["parameters"]))]
    laws += [_BeforeLaw(design, DemLawParameters.from_dict(p)) for p in calibration["per_seed"].values()]
    rts = [burrow(design, stroke_m, period_s, law=law).translation_ratio for law in laws]
    return rts[0], rts[1:]


def calibrated_rows(repeat=5, repeat_before=2) -> dict:
    """The calibrated prediction (45-FJ, 100 and 30 mm, central fit and seeds) beside the paper law's
    ``burrow`` and beside the law before vectorising, in this one run (best of ``repeat`` each)."""
    try:
        cal = dem_law.load_calibration()
    except dem_law.CalibrationMissing as e:
        return {"calibrated_prediction": {"skipped": str(e)}}
    d, rows = DESIGNS["45-FJ"], {}
    for mm in (100.0, 30.0):
        s, T = mm / 1000.0, paper_period_s(mm)
        t_new, c_new, (res, u) = _timed_both(lambda: dem_law.predict(d, s, T, calibration=cal), repeat)
        t_paper, c_paper, paper = _timed_both(lambda: burrow(d, s, T), repeat)
        t_old, c_old, (rt0, rts0) = _timed_both(lambda: _predict_before(d, s, T, cal), repeat_before)
        now = [res.translation_ratio] + u["translation_ratio_per_seed"]
        rel = max(abs(a - b) / abs(b) for a, b in zip(now, [rt0] + rts0))
        rows[f"calibrated_prediction_45FJ_{mm:g}mm"] = {
            "wall_s": t_new, "cpu_s": c_new, "runs": 1 + len(rts0), "paper_law_burrow_wall_s": t_paper,
            "paper_law_burrow_cpu_s": c_paper, "ratio_to_paper_law": t_new / t_paper,
            "ratio_to_paper_law_cpu": c_new / c_paper, "before_vectorising_wall_s": t_old,
            "before_vectorising_cpu_s": c_old, "speedup_over_before": t_old / t_new,
            "speedup_over_before_cpu": c_old / c_new, "RT_central": res.translation_ratio,
            "RT_paper_law": paper.translation_ratio, "max_rel_diff_RT_to_before": rel}
    return rows


def main(out: Path | None = None):
    rows = {}
    for n in (60, 120, 240):
        th, st = np.linspace(20, 80, n), np.linspace(10, 150, n)
        dt, (best, _, _) = _timed(lambda: optimum_theta_max(th, st))
        j = int(np.argmin(abs(st - 60)))
        rows[f"work_map_{n}x{n}"] = {"wall_s": dt, "cells_per_s": n * n / dt, "optimum_at_60mm_deg": float(best[j])}
    for spp in (10, 50, 200):
        def run():
            return {(name, s): burrow(d, s, samples_per_half=spp).translation_ratio
                    for name, d in DESIGNS.items() for s in (0.03, 0.1)}
        dt, rts = _timed(run, repeat=1)
        rows[f"RT_6designs_x_2strokes_samples{spp}"] = {"wall_s": dt, "RT_45FJ_100mm": rts[("45-FJ", 0.1)],
                                                        "RT_45FJ_30mm": rts[("45-FJ", 0.03)]}
    base = rows["work_map_60x60"]["wall_s"]
    print(f"{'case':42s} {'wall_s':>9s} {'ratio':>7s}  figures")
    for k, v in rows.items():
        ref = base if k.startswith("work_map") else rows["RT_6designs_x_2strokes_samples10"]["wall_s"]
        extra = {a: round(b, 6) for a, b in v.items() if a != "wall_s"}
        print(f"{k:42s} {v['wall_s']:9.4f} {v['wall_s']/ref:7.2f}  {json.dumps(extra)}")
        v["ratio_to_coarsest"] = v["wall_s"] / ref
    cal = calibrated_rows()
    print(f"{'calibrated prediction (45-FJ, 1 + seeds runs)':42s} {'wall_s':>9s} {'/paper':>7s} {'before_s':>9s} "
          f"{'speedup':>8s}  (CPU s, /paper, before, speedup)")
    for k, v in cal.items():
        if "skipped" in v:
            print(f"{k:42s} skipped: {v['skipped']}")
            continue
        print(f"{k:42s} {v['wall_s']:9.4f} {v['ratio_to_paper_law']:7.2f} {v['before_vectorising_wall_s']:9.4f} "
              f"{v['speedup_over_before']:8.1f}  ({v['cpu_s']:.4f}, {v['ratio_to_paper_law_cpu']:.2f}, "
              f"{v['before_vectorising_cpu_s']:.4f}, {v['speedup_over_before_cpu']:.1f}); max rel diff of R_T to "
              f"before {v['max_rel_diff_RT_to_before']:.1e}")
    rows.update(cal)
    if out is not None:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(rows, indent=1) + "\n")
    return rows


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=None, help="also write the rows as JSON here")
    a = ap.parse_args()
    main(Path(a.out) if a.out else None)
