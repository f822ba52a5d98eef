"""The DEM-calibrated force law of a foot pair, beside the paper's RFT law (``RftPairLaw``).

Per side (anchoring: the pair moves against its feet and they open; penetrating: with them, they close)
the law has two parts, both fitted to the archived DEM calibration runs by ``rft_model.dem_fit``:

* the steady force against the foot angle, from feet locked at fixed angles:
  R_side(theta) = c0 + c1 sin(theta), N (the form of the paper's Eq. 2: a projected width);
* the mobilisation after a reversal, with a length that depends on how far the pair travelled the other
  way before it reversed (s_prev): d(s_prev) = d_0 + (d_inf - d_0) (1 - exp(-s_prev / lambda)), and
  r = min(K s, R_side(theta(s))) with K = R_side(theta at the reversal) / d (d = 0: no ramp).
  The first motion from rest counts as a reversal after s_prev = 0 (a bed without a wake).

The foot angle theta(s) is the design's kinematics (rft_model.kinematics, calibrated to the paper's
experiment), as in the paper's law.  The calibration runs are made with 45-FJ feet; the law serves every
design under DESIGN_TRANSFER_ASSUMPTION (its one wording; the README quotes it).  The stroke split stays exact: along one half-stroke r(s) is
tabulated once, at the half-stroke's start, on a fixed grid of displacements that depends only on the
pair's state (never on the drive's sampling), with the kinks as nodes; the law is the linear interpolant
of that table, and its running-maximum envelope, the envelope's inverse and the work integral are exact
for it.  The fitted parameters live in one generated file, ``calibration/dem_calibrated.json`` (written by
``python -m validation calibrate --write``, ``make dem-calibration``), with the DEM archive's digest.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from .dem_fit import CALIBRATION_CASES
from .locomotion import ANCHOR, PENETRATE, PairState

CALIBRATION_FILE = Path(__file__).resolve().parent / "calibration" / "dem_calibrated.json"
#: The one design the DEM calibration runs are made with (45-FJ geometry).
CALIBRATED_DESIGN = "45-FJ"
#: ASSUMPTION (the one wording; README "rft_model" section): why the 45-FJ calibration serves all designs.
DESIGN_TRANSFER_ASSUMPTION = (
    f"the calibrated force curves and mobilisation are fitted on {CALIBRATED_DESIGN} DEM runs and used with "
    "each design's own kinematics: in the paper's law the force against the angle (Eq. 2, hinges on the "
    "intruder edges) does not depend on the design, the designs differ only in their kinematics; this is "
    "an assumption of this project, not a DEM result for the other designs"
)
#: Nodes of the per-half-stroke table of r(s) (plus the kinks).
GRID_NODES = 4001
#: ... dense up to this displacement (or the last kink) and TAIL_NODES more beyond, where the closing
#: angle creeps to its limit
DENSE_TO_M = 0.15
TAIL_NODES = 401
_XTOL = 1e-15
_RTOL = 4 * np.finfo(float).eps


class CalibrationMissing(ValueError):
    """The DEM calibration is not archived (or not fitted) yet: the message says what is missing and how
    to build it."""


@dataclass(frozen=True)
class DemLawParameters:
    """The fitted constants of the law (SI: N, m)."""

    anchor_N: tuple          # (c0, c1): R_anchor(theta) = c0 + c1 sin(theta)
    penetrate_N: tuple       # (c0, c1): R_penetrate(theta) = c0 + c1 sin(theta)
    anchor_mobilisation_m: tuple     # (d_0, d_inf, lambda) after a reversal into anchoring
    penetrate_mobilisation_m: tuple  # (d_0, d_inf, lambda) after a reversal into penetrating

    @classmethod
    def from_dict(cls, d: dict) -> "DemLawParameters":
        p = cls(tuple(map(float, d["anchor_N"])), tuple(map(float, d["penetrate_N"])),
                tuple(map(float, d["anchor_mobilisation_m"])), tuple(map(float, d["penetrate_mobilisation_m"])))
        p.check()
        return p

    def as_dict(self) -> dict:
        return {"anchor_N": list(self.anchor_N), "penetrate_N": list(self.penetrate_N),
                "anchor_mobilisation_m": list(self.anchor_mobilisation_m),
                "penetrate_mobilisation_m": list(self.penetrate_mobilisation_m)}

    def check(self):
        vals = self.anchor_N + self.penetrate_N + self.anchor_mobilisation_m + self.penetrate_mobilisation_m
        if len(vals) != 10 or not all(math.isfinite(v) for v in vals):
            raise ValueError("DEM law parameters must be 2 + 2 force and 3 + 3 mobilisation values, all finite")
        for name, (c0, c1) in (("anchor", self.anchor_N), ("penetrate", self.penetrate_N)):
            if c0 <= 0 or c0 + c1 <= 0:
                raise ValueError(f"the {name} steady force c0 + c1 sin(theta) must be > 0 N over 0-90 deg "
                                 f"(c0 > 0, c0 + c1 > 0), got c0 = {c0!r}, c1 = {c1!r}")
        for name, (d0, dinf, lam) in (("anchor", self.anchor_mobilisation_m), ("penetrate", self.penetrate_mobilisation_m)):
            if d0 < 0 or dinf < 0 or lam <= 0:
                raise ValueError(f"{name} mobilisation needs d_0 >= 0, d_inf >= 0, lambda > 0 (m), got "
                                 f"{d0!r}, {dinf!r}, {lam!r}")

    def steady(self, mode: str, theta):
        c0, c1 = self.anchor_N if mode == ANCHOR else self.penetrate_N
        return np.maximum(0.0, c0 + c1 * np.sin(theta))

    def mobilisation_length(self, mode: str, s_prev_m: float) -> float:
        """d(s_prev) = d_0 + (d_inf - d_0) (1 - exp(-s_prev / lambda)), m."""
        d0, dinf, lam = self.anchor_mobilisation_m if mode == ANCHOR else self.penetrate_mobilisation_m
        return d0 + (dinf - d0) * (1.0 - math.exp(-max(0.0, s_prev_m) / lam))


def load_calibration(path: Path | None = None) -> dict:
    """The generated calibration file as a dict; CalibrationMissing (one line: what is missing, which
    commands build it) if it is not there.  What the DEM archive holds is the caller's to say
    (validation.records.dem_archive.load_calibration)."""
    path = Path(path or CALIBRATION_FILE)
    if not path.exists():
        raise CalibrationMissing(f"the DEM calibration is not fitted: {path.name} is absent; archive its runs "
                                 f"({', '.join(CALIBRATION_CASES)}) with `make dem-reference`, then fit them "
                                 "with `make dem-calibration`")
    return json.loads(path.read_text())


class DemCalibratedLaw:
    """A Burrower law (``start`` -> a half-stroke) with the DEM-calibrated force law."""

    name = "dem-calibrated"

    def __init__(self, design, params: DemLawParameters):
        self.design, self.params = design, params
        self.kin = design.kinematics()

    def start(self, state: PairState, direction: int, orientation: int) -> "TabulatedHalfStroke":
        mode = PENETRATE if direction * orientation > 0 else ANCHOR
        return TabulatedHalfStroke(self, state, mode, direction)


class TabulatedHalfStroke:
    """r(s) of one pair over one half-stroke as a fixed table (see the module docstring): cap, s_cap,
    envelope, s_of_force, force, theta_at, work and end_state, as ``split`` needs them."""

    def __init__(self, law: DemCalibratedLaw, st: PairState, mode: str, direction: int):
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


def law_sets(calibration: dict, design) -> tuple:
    """(the central law, [one law per seed]) from the generated calibration."""
    central = DemCalibratedLaw(design, DemLawParameters.from_dict(calibration["parameters"]))
    per_seed = [DemCalibratedLaw(design, DemLawParameters.from_dict(p)) for p in calibration["per_seed"].values()]
    return central, per_seed


def predict(design, stroke_m: float, period_s: float, compliance_n_per_m: float | None = None,
            calibration: dict | None = None):
    """The burrower with the DEM-calibrated law: (the central run's BurrowResult, a dict of the seeds'
    standard uncertainties: translation_ratio_u, translation_ratio_paper_window_u, the seeds' R_T, the
    calibration's archive digest).  u = the sample standard deviation of the runs with each seed's
    parameters over sqrt(n)."""
    from .locomotion import burrow
    cal = calibration if calibration is not None else load_calibration()
    central, per_seed = law_sets(cal, design)
    run = lambda law: burrow(design, stroke_m, period_s, law=law, compliance_n_per_m=compliance_n_per_m)
    res = run(central)
    seeds = [run(law) for law in per_seed]
    rt = np.array([r.translation_ratio for r in seeds])
    pw = np.array([r.translation_ratio_paper_window for r in seeds])
    n = len(seeds)
    u = lambda a: float(np.std(a, ddof=1) / math.sqrt(n)) if n >= 2 else None     # one seed: no uncertainty
    return res, {"translation_ratio_u": u(rt), "translation_ratio_paper_window_u": u(pw),
                 "translation_ratio_per_seed": rt.tolist(), "calibration_archive_digest": cal["archive_digest"],
                 "calibration_seeds": cal["seeds"], "calibration_provisional": bool(cal.get("provisional", False))}
