"""Quasi-static free locomotion of the two-pair burrower (the paper's future work, Sec. 5; Fig. 4).

The derivation and the choices behind it: docs/locomotion.md, section rft_model.locomotion.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rft_model.halfstroke import (
    ANCHOR,
    PENETRATE,
    PairState,
    PerPairLaw,
    RftPairLaw,
    split,
    split_compliant,
)

from .designs import FootDesign
from .references import value

WAVEFORMS = ("triangle", "sine")


def extension_at(waveform: str, stroke_m: float, sign: int, x: float) -> float:
    """The internal drive: actuator extension at fraction x in [0, 1] of a half-stroke (sign +1 extension,
    -1 contraction).  triangle: constant speed (the paper's switched DC actuator, Sec. 2.2);
    sine: extension(t) = stroke (1 - cos(2 pi t / period)) / 2."""
    if waveform == "sine":
        c = math.cos(math.pi * x)
        return stroke_m * (1 - c) / 2 if sign > 0 else stroke_m * (1 + c) / 2
    if waveform != "triangle":
        raise ValueError(f"waveform must be one of {', '.join(WAVEFORMS)}, got {waveform!r}")
    return stroke_m * x if sign > 0 else stroke_m * (1 - x)


class Burrower:
    """The quasi-static burrower as a stepper: feed it actuator extensions, read its state.

    A change of the actuator's direction starts a new half-stroke; within one, the split of the travel
    since its start is solved exactly (``split``), so the state at an extension does not depend on the
    steps taken to get there.  Cycles are counted from one start of extension to the next; the
    translation ratio of a cycle is its body displacement over its stroke (max - min extension).
    This is the reference the FMU's C core reproduces.
    """

    def __init__(self, design: FootDesign, mobilisation_m: float = 0.0, orientation: int = +1, law=None,
                 compliance_n_per_m: float | None = None):
        if not (isinstance(mobilisation_m, (int, float)) and math.isfinite(mobilisation_m) and 0 <= mobilisation_m <= 10):
            raise ValueError(f"mobilisation_m must be in [0, 10] m, got {mobilisation_m!r}")
        if orientation not in (1, -1):
            raise ValueError(f"orientation must be +1 or -1, got {orientation!r}")
        check_compliance(compliance_n_per_m)
        self.design, self.orientation = design, orientation
        #: series stiffness of each pair's mounting, N/m (None: rigid, the paper's model)
        self.compliance_n_per_m = compliance_n_per_m
        self.k_s = None if compliance_n_per_m is None else 0.5 * float(compliance_n_per_m)
        self.F_start = 0.0              # spring force at the start of the half-stroke (its sense), N
        self.law = law or RftPairLaw(design, mobilisation_m)
        self.front = PairState(design.theta_min_rad)
        self.rear = PairState(design.theta_min_rad)
        self.ext = 0.0                  # actuator extension, m
        self.sign = 0                   # +1 extending, -1 contracting, 0 not yet moved
        self.hf = self.hr = None
        self.u = self.sf = self.sr = self.force = 0.0
        self.xf0 = self.xr0 = 0.0       # pair positions at the start of the half-stroke, m
        self.work0 = 0.0                # actuator work before this half-stroke, J
        self.cycles: list[dict] = []    # completed cycles: displacement_m, stroke_m, work_J
        self._cyc = None                # (body_x, work, ext_min, ext_max) at the cycle's start

    # state --------------------------------------------------------------------------------------
    @property
    def x_front(self) -> float:
        return self.xf0 + self.sign * self.sf

    @property
    def x_rear(self) -> float:
        return self.xr0 - self.sign * self.sr

    @property
    def x_body(self) -> float:
        return 0.5 * (self.x_front + self.x_rear)

    @property
    def theta_front(self) -> float:
        return self.hf.theta_at(self.sf) if self.hf else self.front.theta

    @property
    def theta_rear(self) -> float:
        return self.hr.theta_at(self.sr) if self.hr else self.rear.theta

    @property
    def force_front(self) -> float:
        return self.hf.force(self.sf) if self.hf else 0.0

    @property
    def force_rear(self) -> float:
        return self.hr.force(self.sr) if self.hr else 0.0

    @property
    def work(self) -> float:
        """Actuator work since the start, J (= the work against both pairs' resistance; a series spring's
        elastic energy is not counted: it is returned as the spring unloads)."""
        if self.hf is None:
            return self.work0
        return self.work0 + self.hf.work(self.sf) + self.hr.work(self.sr)

    def _spring_force(self) -> float:
        """The series spring's force now, signed in the running half-stroke's sense, N."""
        return self.force if self.u > 0.0 else self.F_start

    # driving ------------------------------------------------------------------------------------
    def begin_half(self, sign: int):
        """Start a half-stroke in direction sign (+1 extension) at the current extension."""
        if self.hf is not None:
            self.work0 = self.work
            self.front = self.hf.end_state(self.front, self.sf)
            self.rear = self.hr.end_state(self.rear, self.sr)
            self.xf0, self.xr0 = self.x_front, self.x_rear
        body = 0.5 * (self.xf0 + self.xr0)
        if sign > 0:
            if self._cyc is not None and self.sign < 0:
                x0, w0, lo, hi = self._cyc
                self.cycles.append({"displacement_m": body - x0, "stroke_m": hi - lo,
                                    "work_J": self.work0 - w0})
            self._cyc = (body, self.work0, self.ext, self.ext)
        if self.k_s is not None:
            F_now = self._spring_force()
            self.F_start = -F_now if self.sign != sign else F_now
        self.sign = sign
        self.hf = self.law.start(self.front, +sign, self.orientation)
        self.hr = self.law.start(self.rear, -sign, self.orientation)
        self.u = self.sf = self.sr = self.force = 0.0

    def move_to(self, ext_m: float):
        """Set the actuator extension (m); a change of direction begins a new half-stroke."""
        self.advance((ext_m,))

    def advance(self, ext_m):
        """``move_to`` each extension of ext_m in turn, the split solved only where it must be: after the last
        one and before a change of direction (the split is exact, so the state after a travel does not depend
        on the steps taken to it; the travel is summed step by step, as move_to sums it)."""
        moved = False
        for e in ext_m:
            if not math.isfinite(e):
                raise ValueError(f"actuator extension must be finite, got {e!r}")
            du = e - self.ext
            if du == 0.0:
                continue
            sign = 1 if du > 0 else -1
            if sign != self.sign:
                if moved:
                    self._solve()
                self.begin_half(sign)
            self.ext = e
            if self._cyc is not None:
                x0, w0, lo, hi = self._cyc
                self._cyc = (x0, w0, min(lo, e), max(hi, e))
            self.u += abs(du)
            moved = True
        if moved:
            self._solve()

    def _solve(self):
        """The split of the running half-stroke's travel u."""
        if self.k_s is None:
            self.sf, self.sr, self.force = split(self.hf, self.hr, self.u)
        else:
            self.sf, self.sr, self.force = split_compliant(self.hf, self.hr, self.u, self.k_s, self.F_start)

    def sweep(self, ext_m, rows: bool = True) -> np.ndarray | None:
        """``move_to`` each extension of ext_m in turn, all at once where the law splits arrays of travel
        (its ``split_many``, and its half-strokes' ``rows_many``: theta, force and work at arrays of
        displacement; rigid pairs, a running half-stroke, ext_m monotone in its direction): returns the
        rows (extension, x_front, x_rear, theta_front, theta_rear, force_front, force_rear, force, work)
        after each, or None (nothing done: call move_to).  rows=False: the state after the last extension
        only (the split is exact, so it does not depend on the ones before; the travel is summed as
        move_to sums it), and an empty array of rows."""
        split_many = getattr(self.law, "split_many", None)
        ext = np.asarray(ext_m, dtype=float)
        if split_many is None or self.k_s is not None or self.hf is None or ext.size == 0:
            return None
        du = np.diff(np.concatenate([[self.ext], ext]))
        if not np.isfinite(ext).all() or (du * self.sign < 0.0).any():
            return None
        u = np.cumsum(np.concatenate([[self.u], np.abs(du)]))[1:]    # as move_to adds them, one by one
        sf, sr, F = split_many(self.hf, self.hr, u if rows else u[-1:])
        if rows:
            (th_f, f_f, w_f), (th_r, f_r, w_r) = self.hf.rows_many(sf), self.hr.rows_many(sr)
            out = np.column_stack([ext, self.xf0 + self.sign * sf, self.xr0 - self.sign * sr, th_f, th_r, f_f,
                                   f_r, F, self.work0 + w_f + w_r])
        else:
            out = np.empty((0, 9))
        if self._cyc is not None:
            x0, w0, lo, hi = self._cyc
            self._cyc = (x0, w0, min(lo, float(ext.min())), max(hi, float(ext.max())))
        self.ext, self.u = float(ext[-1]), float(u[-1])
        self.sf, self.sr, self.force = float(sf[-1]), float(sr[-1]), float(F[-1])
        return out

    def set_external_force(self, pair: str, force_N: float):
        """Change the external force of pair "front" or "rear" (law: a PerPairLaw where that pair is
        external): the running half-stroke is closed and a new one opened at the current state (positions,
        angles, mobilisation and work carry over; no cycle bookkeeping), so the new force applies from here
        on.  The FMU does this when its force input changes between two communication steps."""
        i = ("front", "rear").index(pair)
        law = self.law
        if not isinstance(law, PerPairLaw) or law.forces[i] is None:
            raise ValueError(f"the {pair} pair has no external force (use PerPairLaw with {pair}_force_N)")
        if abs(force_N) == abs(law.forces[i]):
            return
        if self.hf is not None:
            self.work0 = self.work
            self.front = self.hf.end_state(self.front, self.sf)
            self.rear = self.hr.end_state(self.rear, self.sr)
            self.xf0, self.xr0 = self.x_front, self.x_rear
        law.forces[i] = abs(force_N)
        if self.k_s is not None:
            self.F_start = self._spring_force()
        if self.hf is not None:
            self.hf = law.start(self.front, +self.sign, self.orientation)
            self.hr = law.start(self.rear, -self.sign, self.orientation)
            self.u = self.sf = self.sr = self.force = 0.0

    @property
    def translation_ratio(self) -> float:
        """R_T of the last complete cycle (Eq. 1), NaN before the first."""
        if not self.cycles or self.cycles[-1]["stroke_m"] <= 0.0:
            return math.nan
        c = self.cycles[-1]
        return c["displacement_m"] / c["stroke_m"]


@dataclass
class BurrowResult:
    """Trajectories (arrays, SI) and the translation ratio of a free-locomotion run."""

    design: str
    stroke_m: float
    period_s: float
    mobilisation_m: float
    t_s: np.ndarray
    actuator_extension_m: np.ndarray
    x_front_m: np.ndarray
    x_rear_m: np.ndarray
    theta_front_rad: np.ndarray
    theta_rear_rad: np.ndarray
    force_front_N: np.ndarray
    force_rear_N: np.ndarray
    actuator_force_N: np.ndarray
    work_J: np.ndarray
    cycles: list = field(default_factory=list)
    cycles_to_periodic: int | None = None
    translation_ratio: float = math.nan
    #: per sample: complete cycles so far, and R_T of the last of them (NaN before the first); at a turning
    #: point the cycle that closes there is counted
    cycle_count: np.ndarray | None = None
    last_cycle_translation_ratio: np.ndarray | None = None
    waveform: str = "triangle"
    compliance_n_per_m: float | None = None
    law: str = "paper"

    @property
    def translation_ratio_paper_window(self) -> float:
        """R_T as the experiment reports it: the mean over its cycle window from rest (``paper_window``)."""
        return paper_window(self.cycles, self.cycles_to_periodic)

    @property
    def x_body_m(self):
        return 0.5 * (self.x_front_m + self.x_rear_m)

    @property
    def mean_power_W(self) -> float:
        """Mean actuator power of the last cycle (mechanical, against the medium), W."""
        return self.cycles[-1]["work_J"] / self.period_s if self.cycles else math.nan

    def summary(self) -> dict:
        last = self.cycles[-1]
        return {
            "design": self.design,
            "stroke_mm": self.stroke_m * 1e3,
            "period_s": self.period_s,
            "mobilisation_mm": self.mobilisation_m * 1e3,
            "law": self.law,
            "compliance_n_per_m": self.compliance_n_per_m,
            "translation_ratio": self.translation_ratio,
            "translation_ratio_paper_window": self.translation_ratio_paper_window,
            "paper_window_cycles": PAPER_WINDOW_CYCLES,
            "cycles_to_periodic": self.cycles_to_periodic,
            "cycles_run": len(self.cycles),
            "net_displacement_per_cycle_mm": last["displacement_m"] * 1e3,
            "actuator_work_per_cycle_J": last["work_J"],
            "mean_power_W": self.mean_power_W,
        }


#: The experiment's cycle window from rest: the 8 cycles of the 100 mm run (Sec. 4.3).  The paper gives no
#: count for the 30 mm run; the same window is used there (choice of this project).
PAPER_WINDOW_CYCLES = int(value("cycles_45FJ_100mm"))


def paper_window(cycles: list, cycles_to_periodic: int | None, n: int = PAPER_WINDOW_CYCLES) -> float:
    """Mean R_T of cycles 1..n from rest: total body displacement over n strokes.  A run that turned periodic
    before n cycles repeats its last cycle (it is periodic); NaN if it stopped short without being periodic."""
    if not cycles:
        return math.nan
    if len(cycles) < n and cycles_to_periodic is None:
        return math.nan
    cyc = list(cycles[:n]) + [cycles[-1]] * max(0, n - len(cycles))
    stroke = sum(c["stroke_m"] for c in cyc)
    return sum(c["displacement_m"] for c in cyc) / stroke if stroke > 0 else math.nan


#: The series-compliance band (N/m per pair, mounts and actuator): the paper gives no
#: stiffness, so R_T is shown at both ends of a stated band (choice of this project), never fitted.
COMPLIANCE_BAND_N_PER_M = (2_000.0, 10_000.0)


def check_compliance(compliance_n_per_m):
    """None (rigid) or a series stiffness per pair in (0, 1e9] N/m."""
    if compliance_n_per_m is None:
        return
    if not (isinstance(compliance_n_per_m, (int, float)) and math.isfinite(compliance_n_per_m)
            and 0.0 < compliance_n_per_m <= 1e9):
        raise ValueError(f"compliance_n_per_m must be in (0, 1e9] N/m (or None: rigid), got {compliance_n_per_m!r}")


def _check_positive(name, value, hi, unit):
    if not (isinstance(value, (int, float)) and math.isfinite(value) and 0.0 < value <= hi):
        raise ValueError(f"{name} must be in (0, {hi:g}] {unit}, got {value!r}")


def burrow(design: FootDesign, stroke_m: float, period_s: float = value("period_45FJ_100mm_s"), mobilisation_m: float = 0.0,
           n_cycles: int | None = None, max_cycles: int = 500, periodic_tol: float = 1e-10,
           samples_per_half: int = 50, orientation: int = +1, law=None, waveform: str = "triangle",
           front_force_N: float | None = None, rear_force_N: float | None = None,
           compliance_n_per_m: float | None = None, trajectory: bool = True) -> BurrowResult:
    """Run the quasi-static burrower with the paper's triangle drive until its cycle repeats.

    The actuator follows a triangle wave (the switched DC actuator of Sec. 2.2): extension by the
    stroke over the first half period, contraction over the second; or, with waveform="sine", the
    sine of ``extension_at``.  front_force_N / rear_force_N (N, constant) make that pair's resistance
    the external force instead of RFT (``PerPairLaw``, the FMU's coupling inputs).  Both pairs start closed
    (theta_min).  orientation = -1 turns both pairs' feet around.  The cycle is periodic once the
    per-cycle net displacement (relative) and both pairs' end angles (rad) change by less than
    periodic_tol from one cycle to the next; R_T is then net forward displacement per cycle / stroke
    (Eq. 1).  With n_cycles set, exactly that many cycles are run.  compliance_n_per_m (N/m, optional)
    puts a series spring behind each pair (``split_compliant``); law picks the pair law (default: the
    paper's RFT, ``RftPairLaw``; e.g. ``rft_model.dem_law.DemCalibratedLaw``).
    Samples are taken at samples_per_half equal fractions of each half period (t = k T / (2 n)).
    trajectory=False keeps the cycles and R_T only (the result's sample arrays are empty): the same cycles,
    with the split solved at each half-stroke's end alone (``Burrower.sweep`` rows=False, ``Burrower.advance``).
    """
    _check_positive("stroke_m", stroke_m, 10.0, "m")
    _check_positive("period_s", period_s, 1e6, "s")
    if n_cycles is not None and not (isinstance(n_cycles, int) and 1 <= n_cycles <= 100_000):
        raise ValueError(f"n_cycles must be an integer in [1, 100000], got {n_cycles!r}")
    if waveform not in WAVEFORMS:
        raise ValueError(f"waveform must be one of {', '.join(WAVEFORMS)}, got {waveform!r}")
    if front_force_N is not None or rear_force_N is not None:
        if law is not None:
            raise ValueError("give either law or front_force_N / rear_force_N, not both")
        law = PerPairLaw(design, mobilisation_m, front_force_N, rear_force_N)
    b = Burrower(design, mobilisation_m, orientation, law, compliance_n_per_m)
    blocks = [np.array([(0.0, 0.0, 0.0, 0.0, b.theta_front, b.theta_rear, 0.0, 0.0, 0.0, 0.0)])]
    counts, ratios = [0], [math.nan]
    limit = n_cycles if n_cycles is not None else max_cycles
    periodic_at, prev = None, None
    n = samples_per_half
    for k in range(limit):
        for half, sign in ((0, +1), (1, -1)):
            b.begin_half(sign)
            if waveform == "triangle":        # exactly these samples (kept bit-for-bit from before the sine)
                exts = [stroke_m * j / n if sign > 0 else stroke_m * (n - j) / n for j in range(1, n + 1)]
            else:
                exts = [extension_at(waveform, stroke_m, sign, j / n) for j in range(1, n + 1)]
            rows = b.sweep(exts, rows=trajectory)    # the whole half-stroke at once, if the law can
            if rows is None and not trajectory:
                b.advance(exts)                      # no rows: the split at the half-stroke's end alone
            elif rows is None:
                rows = []
                for ext in exts:
                    b.move_to(ext)
                    rows.append((b.ext, b.x_front, b.x_rear, b.theta_front, b.theta_rear, b.force_front,
                                 b.force_rear, b.force, b.work))
            if trajectory:
                t = [period_s * (2 * k + half + j / n) / 2 for j in range(1, n + 1)]
                blocks.append(np.column_stack([t, rows]))
                counts += [len(b.cycles)] * n
                ratios += [b.translation_ratio] * n
        b.begin_half(+1)                      # closes the cycle at the turning point t = (k+1) T
        if trajectory:
            counts[-1], ratios[-1] = len(b.cycles), b.translation_ratio
        cyc = b.cycles[-1]
        cur = (cyc["displacement_m"], b.front.theta, b.rear.theta)
        if prev is not None and periodic_at is None:
            scale = max(abs(cur[0]), 1e-12 * stroke_m)
            if (abs(cur[0] - prev[0]) <= periodic_tol * scale and abs(cur[1] - prev[1]) <= periodic_tol
                    and abs(cur[2] - prev[2]) <= periodic_tol):
                periodic_at = k + 1
                if n_cycles is None:
                    break
        prev = cur
    a = np.vstack(blocks) if trajectory else np.empty((0, 10))
    if not trajectory:
        counts, ratios = [], []
    res = BurrowResult(design.name, stroke_m, period_s, mobilisation_m, *a.T, cycles=b.cycles,
                       cycles_to_periodic=periodic_at, translation_ratio=b.translation_ratio,
                       cycle_count=np.array(counts), last_cycle_translation_ratio=np.array(ratios),
                       waveform=waveform, compliance_n_per_m=compliance_n_per_m,
                       law=getattr(b.law, "name", "paper"))
    return res


def pair_motion(result: BurrowResult, pair: str = "front", cycles: int = 3) -> dict:
    """The motion of one pair over the last ``cycles`` cycles of a run, as legs for a DEM drag of one foot
    pair (to drive DEM through the motion the model predicts): per half-stroke the pair's
    displacement (it moves one way only within a half-stroke), the legs' lengths (m, a leg of zero length
    merges its neighbours), the first leg's direction in the pair's own frame (+1 with its feet, i.e.
    penetrating; -1 anchoring), each leg's mode, and the pair's angle where the legs start.  Samples at the
    turning points are exact (t = k T / 2)."""
    if pair not in ("front", "rear"):
        raise ValueError(f"pair must be front or rear, got {pair!r}")
    n_half = 2 * cycles
    if not (isinstance(cycles, int) and cycles >= 1) or len(result.cycles) < cycles:
        raise ValueError(f"cycles must be an integer in [1, {len(result.cycles)}] (the run's cycles), got {cycles!r}")
    x = result.x_front_m if pair == "front" else result.x_rear_m
    th = result.theta_front_rad if pair == "front" else result.theta_rear_rad
    per_half = (len(x) - 1) // (2 * len(result.cycles))
    turns = np.arange(len(x))[::per_half][-(n_half + 1):]
    steps = np.diff(x[turns])
    legs, dirs = [], []
    for d in steps:
        if d == 0.0:
            continue
        sgn = 1 if d > 0 else -1
        if dirs and dirs[-1] == sgn:
            legs[-1] += abs(float(d))
        else:
            legs.append(abs(float(d)))
            dirs.append(sgn)
    return {"pair": pair, "cycles": cycles, "legs_m": legs, "first_dir": dirs[0] if dirs else 0,
            "modes": [PENETRATE if s > 0 else ANCHOR for s in dirs],
            "theta_start_deg": math.degrees(float(th[turns[0]])), "half_stroke_displacements_m": steps.tolist()}


def drive(design: FootDesign, extension_m, mobilisation_m: float = 0.0, orientation: int = +1, law=None,
          compliance_n_per_m: float | None = None) -> dict:
    """Follow an arbitrary actuator extension path (the FMU's external drive); returns arrays of the
    state after each sample."""
    b = Burrower(design, mobilisation_m, orientation, law, compliance_n_per_m)
    keys = ("x_front_m", "x_rear_m", "theta_front_rad", "theta_rear_rad", "force_front_N", "force_rear_N",
            "actuator_force_N", "work_J")
    out = {k: [] for k in keys}
    for e in np.asarray(extension_m, dtype=float):
        b.move_to(float(e))
        for k, v in zip(keys, (b.x_front, b.x_rear, b.theta_front, b.theta_rear, b.force_front,
                               b.force_rear, b.force, b.work)):
            out[k].append(v)
    out = {k: np.array(v) for k, v in out.items()}
    out["cycles"] = b.cycles
    return out
