"""The quasi-static master of the whole burrower: the actuator's extension prescribed, the split of each
stroke between the two foot pairs following from their forces; force in, motion out (each pair is given a
displacement increment and returns its resistance).  The pairs here are rft_model laws (the paper's RFT,
the DEM-calibrated law); a DEM pair answers the same protocol.

The derivation and the choices behind it: docs/coupling.md, section validation.run.quasi_static.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

from rft_model.halfstroke import PairState
from validation.analysis.quasi_static_split import cycle_translation_ratios, front_share

#: The master's defaults (docs/coupling.md): the extension increment of one exchange, the width of the split
#: rule relative to the larger of the two pairs' resistances, the rail friction (none: the paper states none)
DEFAULT_STEP_M = 30e-6
DEFAULT_SPLIT_WIDTH_REL = 1e-4
DEFAULT_RAIL_FRICTION_N = 0.0


@dataclass(frozen=True)
class MasterSettings:
    """The master's numerical choices (each must leave R_T unchanged) and the rail friction (physics)."""
    step_m: float = DEFAULT_STEP_M
    split_width_rel: float = DEFAULT_SPLIT_WIDTH_REL
    rail_friction_N: float = DEFAULT_RAIL_FRICTION_N

    def check(self) -> "MasterSettings":
        if not (isinstance(self.step_m, (int, float)) and math.isfinite(self.step_m) and 0.0 < self.step_m <= 0.01):
            raise ValueError(f"step_m must be in (0, 0.01] m, got {self.step_m!r}")
        if not (isinstance(self.split_width_rel, (int, float)) and math.isfinite(self.split_width_rel)
                and 0.0 <= self.split_width_rel <= 1.0):
            raise ValueError(f"split_width_rel must be in [0, 1], got {self.split_width_rel!r}")
        if not (isinstance(self.rail_friction_N, (int, float)) and math.isfinite(self.rail_friction_N)
                and self.rail_friction_N >= 0.0):
            raise ValueError(f"rail_friction_N must be finite and >= 0 N, got {self.rail_friction_N!r}")
        return self


class RftPair:
    """A foot pair of an rft_model law (``start(state, direction, orientation)`` -> a half-stroke with
    force(s), end_state) as a rigid-plastic body answering the master's protocol:

        resist(direction, dx_m) -> N   move dx_m >= 0 m along direction (+1: +x), return the resistance (N, >= 0)
                                       against further motion that way (dx_m = 0: the resistance now, no motion)

    A change of direction closes the running half-stroke and opens the law's next one (the pair's angle,
    mobilisation and last direction carry over), as rft_model.locomotion.Burrower does at a reversal."""

    def __init__(self, law, theta0_rad: float, orientation: int = +1):
        self.law, self.orientation = law, orientation
        self.state = PairState(theta0_rad)
        self.half = None
        self.direction = 0
        self.s_m = 0.0          # displacement along the running half-stroke, m
        self.x_m = 0.0          # position, m
        self.resistance_N = 0.0
        self.tangent_max_N_per_m = 0.0    # largest |dR/ds| over one increment (the chatter limit's k)

    @property
    def theta_rad(self) -> float:
        return self.half.theta_at(self.s_m) if self.half is not None else self.state.theta

    def resist(self, direction: int, dx_m: float) -> float:
        if direction != self.direction:
            if self.half is not None:
                self.state = self.half.end_state(self.state, self.s_m)
            self.half = self.law.start(self.state, direction, self.orientation)
            self.direction, self.s_m = direction, 0.0
            self.resistance_N = self.half.force(0.0)
        if dx_m > 0.0:
            self.s_m += dx_m
            self.x_m += direction * dx_m
            r = self.half.force(self.s_m)
            self.tangent_max_N_per_m = max(self.tangent_max_N_per_m, abs(r - self.resistance_N) / dx_m)
            self.resistance_N = r
        return self.resistance_N


@dataclass
class MasterResult:
    """What a master run measured: R_T per cycle, each half-stroke's travel of both pairs (the anchoring
    pair's is its backslip), the settings, the exchanges and the pairs' largest tangent stiffness."""
    stroke_m: float
    settings: dict
    translation_ratio_per_cycle: list = field(default_factory=list)
    half_strokes: list = field(default_factory=list)
    exchanges: int = 0
    tangent_max_N_per_m: float = 0.0

    @property
    def translation_ratio(self) -> float:
        """R_T of the last complete cycle (Eq. 1)."""
        return self.translation_ratio_per_cycle[-1] if self.translation_ratio_per_cycle else math.nan

    def as_dict(self) -> dict:
        out = asdict(self)
        out["translation_ratio"] = self.translation_ratio
        return out


def run_master(front, rear, stroke_m: float, n_cycles: int, settings: MasterSettings = MasterSettings()) -> MasterResult:
    """Drive the two pairs through n_cycles of the prescribed triangle extension (0 -> stroke -> 0; the
    paper's switched actuator, Sec. 2.2), one exchange per extension increment of at most settings.step_m.

    Each exchange: the share phi of the increment de the front takes follows from the resistances both
    pairs returned at the last exchange (validation.analysis.quasi_static_split.front_share); the front is
    moved phi de forward in extension (back in contraction), the rear (1 - phi) de the other way, and each
    returns its new resistance.  At every reversal both are asked their resistance in the new direction
    (dx = 0) before the first increment."""
    settings = settings.check()
    if not (isinstance(stroke_m, (int, float)) and math.isfinite(stroke_m) and 0.0 < stroke_m <= 10.0):
        raise ValueError(f"stroke_m must be in (0, 10] m, got {stroke_m!r}")
    if not (isinstance(n_cycles, int) and 1 <= n_cycles <= 10_000):
        raise ValueError(f"n_cycles must be an integer in [1, 10000], got {n_cycles!r}")
    n = max(1, math.ceil(stroke_m / settings.step_m - 1e-9))
    de = stroke_m / n
    res = MasterResult(stroke_m, asdict(settings))
    body = [0.5 * (front.x_m + rear.x_m)]
    for c in range(n_cycles):
        for sign in (+1, -1):
            r_f, r_r = front.resist(sign, 0.0), rear.resist(-sign, 0.0)
            s_f = s_r = 0.0
            for _ in range(n):
                width = settings.split_width_rel * max(r_f, r_r)
                phi = front_share(r_f, r_r, width, settings.rail_friction_N)
                r_f = front.resist(sign, phi * de)
                r_r = rear.resist(-sign, (1.0 - phi) * de)
                s_f += phi * de
                s_r += (1.0 - phi) * de
            res.exchanges += n
            anchoring = "rear" if sign > 0 else "front"
            res.half_strokes.append({"cycle": c, "extension": sign > 0, "front_travel_m": s_f, "rear_travel_m": s_r,
                                     "anchoring_pair": anchoring, "backslip_m": s_r if sign > 0 else s_f})
        body.append(0.5 * (front.x_m + rear.x_m))
    res.translation_ratio_per_cycle = cycle_translation_ratios(body, stroke_m)
    res.tangent_max_N_per_m = max(front.tangent_max_N_per_m, rear.tangent_max_N_per_m)
    return res


def run_rft_master(design, law, stroke_m: float, n_cycles: int, settings: MasterSettings = MasterSettings(),
                   orientation: int = +1) -> MasterResult:
    """Both pairs the same rft_model law (e.g. RftPairLaw(design), DemCalibratedLaw), closed at theta_min
    at the start, as rft_model.locomotion.burrow starts them."""
    front = RftPair(law, design.theta_min_rad, orientation)
    rear = RftPair(law, design.theta_min_rad, orientation)
    return run_master(front, rear, stroke_m, n_cycles, settings)
