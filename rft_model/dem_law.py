"""The DEM-calibrated force law of a foot pair, beside the paper's RFT law (``RftPairLaw``; the burrower of Sec. 5).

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
for it.  The table's nodes are computed from its start as far as the half-stroke uses them (the same
values as the whole table at once), and ``split_tables`` splits all of a half-stroke's samples at once
(``Burrower.sweep``): the same cases as ``halfstroke.split``, whose brentq root it replaces by the exact
root of the two piecewise-linear envelopes.  The fitted parameters live in one generated file,
``calibration/dem_calibrated.json`` (written by ``python -m validation calibrate --write``, ``make
dem-calibration``), with the DEM archive's digest.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rft_model.dem_fit import CALIBRATION_CASES
from rft_model.dem_tables import TabulatedHalfStroke, split_tables
from rft_model.halfstroke import ANCHOR, PENETRATE, PairState
from rft_model.locomotion import burrow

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
        #: the kinematics' saturation angle and displacement, computed once (every anchoring table starts from them)
        self.theta_sat, self.x_sat = self.kin.theta_sat, self.kin.x_sat
        self._recent: dict = {}

    def start(self, state: PairState, direction: int, orientation: int) -> "TabulatedHalfStroke":
        """The half-stroke's table.  It depends only on the state, the mode and the direction, so the last
        few are kept: a half-stroke opened and closed without travel (a cycle's turning point) is reopened
        from the same table."""
        mode = PENETRATE if direction * orientation > 0 else ANCHOR
        key = (state.theta, state.last_dir, state.s_since_rev, state.K, mode, direction)
        h = self._recent.get(key)
        if h is None:
            if len(self._recent) >= 4:
                self._recent.clear()
            h = self._recent[key] = TabulatedHalfStroke(self, state, mode, direction)
        return h

    @staticmethod
    def split_many(hf, hr, u):
        """``split`` over an array of travels (see ``split_tables``)."""
        return split_tables(hf, hr, u)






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
    cal = calibration if calibration is not None else load_calibration()
    central, per_seed = law_sets(cal, design)
    run = lambda law, trajectory: burrow(design, stroke_m, period_s, law=law, compliance_n_per_m=compliance_n_per_m,
                                         trajectory=trajectory)
    res = run(central, True)
    seeds = [run(law, False) for law in per_seed]            # their R_T only: no trajectories
    rt = np.array([r.translation_ratio for r in seeds])
    pw = np.array([r.translation_ratio_paper_window for r in seeds])
    n = len(seeds)
    u = lambda a: float(np.std(a, ddof=1) / math.sqrt(n)) if n >= 2 else None     # one seed: no uncertainty
    return res, {"translation_ratio_u": u(rt), "translation_ratio_paper_window_u": u(pw),
                 "translation_ratio_per_seed": rt.tolist(), "calibration_archive_digest": cal["archive_digest"],
                 "calibration_seeds": cal["seeds"], "calibration_provisional": bool(cal.get("provisional", False))}
