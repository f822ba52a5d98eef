"""Every published point of the paper this suite validates against, as one checked data set.

Kim, Treers, Huh, Stuart, "Efficient reciprocating burrowing with anisotropic origami feet",
Front. Robot. AI 10:1214160 (2023).  Sections are the paper's.  The authors' raw curves and fit
coefficients are not published, so the references are the stated points, each with the sentence it
comes from (quoted, shortened with "..." where the sentence carries more than the point).

Pure data and a lookup: ``published(id)``.  No other module types one of these numbers; they import it
(tests/test_references.py searches the tree for stray copies).  rft_model imports this module, so it
imports nothing from the project.

Each point carries a tolerance: the paper's own where it gives one (it gives none for these points), else
a *reading tolerance* stated here with its reason (``tolerance_source`` says which).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from decimal import Decimal

KINDS = ("experiment", "paper-DEM", "paper-RFT")
#: value: a number with a unit; ordering: a ranking the paper states; statement: a checkable sentence
#: (its value, if any, is the distance it names); shape: a property of a fitted curve's coefficients.
FORMS = ("value", "ordering", "statement", "shape")
TOLERANCE_SOURCES = ("paper", "reading", "none")

#: Factor from each unit to SI (``Reference.si``): decimal factors are applied in decimal, so that 46.8 %
#: becomes exactly the float 0.468; degrees go to radians.
_SI = {"mm": "0.001", "m": "1", "deg": None, "%": "0.01", "s": "1", "Hz": "1", "W": "1",
       "mm/s": "0.001", "cycles": "1", "": "1"}


def _to_si(x: float, unit: str) -> float:
    if _SI[unit] is None:
        return math.radians(x)
    return float(Decimal(repr(float(x))) * Decimal(_SI[unit]))


@dataclass(frozen=True)
class Reference:
    """One published point: what, how much, how sure, whose, and where the paper says it."""

    id: str
    quantity: str
    value: float | None
    unit: str
    tolerance: float | None
    tolerance_source: str
    tolerance_reason: str
    kind: str
    section: str
    sentence: str
    form: str = "value"
    conditions: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"{self.id}: kind must be one of {', '.join(KINDS)}, got {self.kind!r}")
        if self.form not in FORMS:
            raise ValueError(f"{self.id}: form must be one of {', '.join(FORMS)}, got {self.form!r}")
        if self.tolerance_source not in TOLERANCE_SOURCES:
            raise ValueError(f"{self.id}: tolerance_source must be one of {', '.join(TOLERANCE_SOURCES)}")
        if self.unit not in _SI:
            raise ValueError(f"{self.id}: unit must be one of {', '.join(repr(u) for u in _SI)}, got {self.unit!r}")
        if self.form == "value" and (self.value is None or self.tolerance is None):
            raise ValueError(f"{self.id}: a value point needs a value and a tolerance")
        if not self.sentence or not self.section:
            raise ValueError(f"{self.id}: every point needs its sentence and section")

    @property
    def si(self) -> float:
        """The value in SI units (m, rad, fraction, s)."""
        if self.value is None:
            raise ValueError(f"{self.id} is a {self.form}, it has no value")
        return _to_si(self.value, self.unit)

    @property
    def tolerance_si(self) -> float:
        if self.tolerance is None:
            raise ValueError(f"{self.id} has no tolerance")
        return _to_si(self.tolerance, self.unit)

    def within(self, observed: float) -> bool:
        """|observed - value| <= tolerance, observed in the point's own unit."""
        return self.value is not None and self.tolerance is not None and abs(observed - self.value) <= self.tolerance

    def label(self) -> str:
        """Short text for a figure legend or a table cell, e.g. '47 mm (exp., Sec. 4.2)'."""
        who = {"experiment": "exp.", "paper-DEM": "paper's DEM", "paper-RFT": "paper's RFT"}[self.kind]
        v = "" if self.value is None else f"{self.value:g} {self.unit}".strip() + " "
        return f"{v}({who}, Sec. {self.section})"


_R = "reading"
_ROUND = "the figure is stated to its last digit only: half a unit of it"


def _ref(id, quantity, value, unit, tolerance, reason, kind, section, sentence, form="value", source=_R, **cond):
    return Reference(id, quantity, value, unit, tolerance, source if tolerance is not None else "none", reason,
                     kind, section, sentence, form, cond)


_POINTS = [
    # --- foot kinematics, Sec. 4.1-4.2 -----------------------------------------------------------------
    _ref("open_distance_45FJ_mm", "displacement to open fully, 45-FJ", 47.0, "mm", 5.0,
         "read from one stated value with no spread; +-5 mm is this project's band (about 10 %)",
         "experiment", "4.2", "However, in experiment, it takes 47 mm to reach a fully \"open\" state at 45°, ...",
         design="45-FJ"),
    _ref("close_distance_45FJ_mm", "displacement to close fully (to about 10 deg), 45-FJ", 90.0, "mm", 15.0,
         "\"approximately\" in the paper; +-15 mm is this project's band",
         "experiment", "4.2", "... while it takes approximately 90 mm to reach the fully \"closed\" state at 10°.",
         design="45-FJ"),
    _ref("open_close_distance_dem_mm", "displacement to open or close fully, the paper's DEM", 40.0, "mm", 10.0,
         "\"approximately\" in the paper; +-10 mm is this project's band",
         "paper-DEM", "4.2", "In simulation, we find that it takes approximately 40 mm to reach fully closed or fully open states.",
         design="45-FJ"),
    _ref("no_gap_extra_close_dem_mm", "extra displacement to close without the joint gap, the paper's DEM", 10.0, "mm",
         5.0, "\"approximately 10 additional mm\"; +-5 mm is this project's band",
         "paper-DEM", "4.2", "Notably, the no gap case (δc = 0) resulted in a longer translation (approximately 10 "
         "additional mm) to reach steady-state \"closed\" position, ..."),
    _ref("theta_min_FJ_deg", "closed angle theta_min with the flexible joint (30, 45 and 60 deg designs)", 10.0,
         "deg", 3.0, "\"approaches 10°\" read from Fig. 9; +-3 deg is this project's band",
         "experiment", "4.1", "Across all three θmax designs, the flexible joint results in a smaller value for "
         "θmin that approaches 10°."),
    _ref("theta_min_30noFJ_deg", "closed angle theta_min without the flexible joint, theta_max 30 deg", 20.0, "deg",
         3.0, "a round figure read from Fig. 9; +-3 deg is this project's band",
         "experiment", "4.1", "In contrast, cases without the FJ result in θmin values of 20° for θmax = 30°, ...",
         design="30-noFJ"),
    _ref("theta_min_45noFJ_deg", "closed angle theta_min without the flexible joint, theta_max 45 deg", 30.0, "deg",
         3.0, "a round figure read from Fig. 9; +-3 deg is this project's band",
         "experiment", "4.1", "... and θmin = 30° for both θmax = 45° and 60°.", design="45-noFJ"),
    _ref("theta_min_60noFJ_deg", "closed angle theta_min without the flexible joint, theta_max 60 deg", 30.0, "deg",
         3.0, "a round figure read from Fig. 9; +-3 deg is this project's band",
         "experiment", "4.1", "... and θmin = 30° for both θmax = 45° and 60°.", design="60-noFJ"),
    # --- forces, Sec. 4.2 / Fig. 10 B ------------------------------------------------------------------
    _ref("reversal_convergence_mm", "after the loading reversal RFT starts above DEM and experiment and converges",
         20.0, "mm", 5.0, "\"about 20 mm\"; +-5 mm is this project's band",
         "experiment", "4.2", "In the closing trials (B2), the RFT-predicted forces start substantially higher "
         "than the DEM and experimental results, before converging at about 20 mm.", form="statement"),
    _ref("opening_force_agreement_mm", "opening force: RFT matches experiment up to this displacement, then the "
         "experiment keeps rising", 45.0, "mm", 5.0, "the paper gives the range 40-50 mm: its centre and half-width",
         "experiment", "4.2", "In the opening trials (B1), the experimental results match the RFT model until 40–50 mm "
         "of displacement, after which the measured forces continue growing, ...", form="statement"),
    # --- work map, Fig. 11 ------------------------------------------------------------------------------
    _ref("workmap_optimum_60mm_deg", "theta_max of largest net work per cycle at a 60 mm stroke", 47.0, "deg", 3.0,
         "\"≈47°\" read from Fig. 11; +-3 deg is this project's band",
         "paper-RFT", "4.2", "For example, a stroke of 60 mm results in an optimum θmax of ≈47°.", stroke_mm=60.0),
    _ref("workmap_60_beats_45_mm", "stroke above which theta_max 60 deg gives more net work than 45 deg", 70.0, "mm",
         5.0, "a round figure read from Fig. 11; +-5 mm is this project's band",
         "paper-RFT", "4.3", "Note that the RFT model, as depicted in Figure 11, implies that θmax = 60° feet would "
         "provide higher positive work than θmax = 45° feet for strokes larger than 70 mm."),
    # --- the burrower, Sec. 4.3 / Table 1 ----------------------------------------------------------------
    _ref("RT_45FJ_100mm_pct", "translation ratio R_T, 45-FJ, 100 mm stroke, 8 cycles", 46.8, "%", 1.1,
         "the paper's own 0.383 m over 8 x 100 mm is 47.9 %, 1.1 points above its stated 46.8 %",
         "experiment", "4.3", "After 8 cycles of reciprocating motion with the average period of 6.1 s, the robot "
         "has traveled 0.383 m along the horizontal axis with 46.8% of RT and average speed of 7.8 mm/s.",
         design="45-FJ", stroke_mm=100.0),
    _ref("distance_45FJ_100mm_m", "distance travelled in 8 cycles, 45-FJ, 100 mm stroke", 0.383, "m", 0.0005,
         _ROUND, "experiment", "4.3", "... the robot has traveled 0.383 m along the horizontal axis ...",
         design="45-FJ", stroke_mm=100.0),
    _ref("cycles_45FJ_100mm", "cycles of the reported run, 45-FJ, 100 mm stroke", 8.0, "cycles", 0.0,
         "a count", "experiment", "4.3", "After 8 cycles of reciprocating motion with the average period of 6.1 s, ...",
         design="45-FJ", stroke_mm=100.0),
    _ref("period_45FJ_100mm_s", "average drive period, 45-FJ, 100 mm stroke", 6.1, "s", 0.05, _ROUND,
         "experiment", "4.3", "After 8 cycles of reciprocating motion with the average period of 6.1 s, ...",
         design="45-FJ", stroke_mm=100.0),
    _ref("speed_45FJ_100mm_mm_s", "average speed, 45-FJ, 100 mm stroke", 7.8, "mm/s", 0.05, _ROUND,
         "experiment", "4.3", "... with 46.8% of RT and average speed of 7.8 mm/s.", design="45-FJ", stroke_mm=100.0),
    _ref("power_45FJ_100mm_W", "power consumption of the burrower, 45-FJ, 100 mm stroke", 1.32, "W", 0.005, _ROUND,
         "experiment", "4.3", "The power consumption of the burrower is 1.32 W.", design="45-FJ", stroke_mm=100.0),
    _ref("RT_45FJ_30mm_pct", "translation ratio R_T, 45-FJ, 30 mm stroke", 26.8, "%", 0.05,
         _ROUND + " (the paper gives no cycle count to cross-check it)",
         "experiment", "4.3", "As shown in Figure 13B, the robot driven by the shorter stroke actuator travels only "
         "0.083 m along the horizontal axis with 26.8 % of RT and average speed of 2.3 mm/s (average period is 3.5 s).",
         design="45-FJ", stroke_mm=30.0),
    _ref("distance_45FJ_30mm_m", "distance travelled, 45-FJ, 30 mm stroke", 0.083, "m", 0.0005, _ROUND,
         "experiment", "4.3", "... the robot driven by the shorter stroke actuator travels only 0.083 m ...",
         design="45-FJ", stroke_mm=30.0),
    _ref("period_45FJ_30mm_s", "average drive period, 45-FJ, 30 mm stroke", 3.5, "s", 0.05, _ROUND,
         "experiment", "4.3", "... (average period is 3.5 s).", design="45-FJ", stroke_mm=30.0),
    _ref("speed_45FJ_30mm_mm_s", "average speed, 45-FJ, 30 mm stroke", 2.3, "mm/s", 0.05, _ROUND,
         "experiment", "4.3", "... with 26.8 % of RT and average speed of 2.3 mm/s ...", design="45-FJ", stroke_mm=30.0),
    # --- how the single-foot measurements were taken, Sec. 3.1 (for the importers) -----------------------
    _ref("single_foot_depth_mm", "centroid depth of the foot in the single-foot force tests", 40.0, "mm", 0.0,
         "a set-up value", "experiment", "3.1", "The feet are submerged to 40 mm depth (depth of the vertical center "
         "of the foot) and tested over 5 cycles of reciprocating motion."),
    _ref("single_foot_cycles", "cycles per single-foot test", 5.0, "cycles", 0.0, "a count", "experiment", "3.1",
         "The feet are submerged to 40 mm depth (depth of the vertical center of the foot) and tested over 5 cycles "
         "of reciprocating motion."),
    _ref("single_foot_stroke_mm", "stroke of the single-foot tests", 100.0, "mm", 0.0, "a set-up value",
         "experiment", "3.1", "As the linear actuator expands and retracts, we record the position of the probe as "
         "(dx, dy) over five cycles ... with a stroke length of Ds = 100 mm ..."),
    _ref("force_sensor_rate_Hz", "sampling rate of the wrist F/T sensor", 150.0, "Hz", 0.0, "a set-up value",
         "experiment", "3.1", "A 6 degree of freedom robot arm (universal Robots, UR-10) equipped with a wrist F/T "
         "sensor (ATI, Axia80, sampling rate 150 Hz) measures the x̂ force component throughout foot translation."),
    # --- orderings the paper states -------------------------------------------------------------------
    _ref("order_45FJ_best", "45-FJ has the largest R_T of the six designs (100 mm stroke)", None, "", None, "",
         "experiment", "4.3", "As predicted from trajectory analysis in 4.1, the burrower with the θmax = 45° and "
         "flexible joint feet shows the greatest locomotion translation ratio.", form="ordering", stroke_mm=100.0),
    _ref("order_FJ_beats_noFJ", "at every theta_max the FJ design has the larger R_T (100 mm stroke)", None, "", None,
         "", "experiment", "4.3", "For all three different θmax values, feet with flexible joints provide larger "
         "efficiencies than those without flexible joints.", form="ordering", stroke_mm=100.0),
    _ref("order_longer_stroke_larger_theta_max", "the optimum theta_max grows with the stroke", None, "", None, "",
         "paper-RFT", "4.2", "Conversely, systems with longer strokes will generally benefit from larger values of θmax.",
         form="ordering"),
    _ref("order_longer_stroke_larger_RT", "the 100 mm stroke gives a larger R_T than the 30 mm stroke (45-FJ)", None,
         "", None, "", "experiment", "4.3", "Therefore, the longer stroke leads to faster burrowing with greater "
         "translation ratio for this particular foot design.", form="ordering", design="45-FJ"),
    # --- shapes the paper names (checks on fitted coefficients, never invented curves) -------------------
    _ref("shape_opening_quadratic", "opening: a quadratic that saturates at theta_max, rising fast at first (O1 < 0, "
         "O2 > 0)", None, "", None, "", "experiment", "3.3.1", "The proposed geometric model for the opening of a foot "
         "is a quadratic fit, where the foot angular position saturates once it reaches θmax.", form="shape"),
    _ref("shape_opening_rapid_start", "opening rises fastest at the start (concave: O1 < 0)", None, "", None, "",
         "experiment", "4.1", "The foot angle during opening (Figure 9A1) shows a rapid increase during the initial "
         "stages of the stroke (t1–t2).", form="shape"),
    _ref("shape_closing_exponential", "closing: an exponential decay towards theta_min (C2 < 0)", None, "", None, "",
         "experiment", "3.3.1", "We first propose a model for foot closing as an exponential fit to the mean of the "
         "experimental profiles.", form="shape"),
]

REFERENCES: dict[str, Reference] = {}
for _p in _POINTS:
    if _p.id in REFERENCES:
        raise ValueError(f"duplicate reference id {_p.id!r}")
    REFERENCES[_p.id] = _p
del _p

#: The paper's burrower runs, stroke (mm) -> (R_T id, period id), Sec. 4.3.
BURROWER_RUNS = {100.0: ("RT_45FJ_100mm_pct", "period_45FJ_100mm_s"), 30.0: ("RT_45FJ_30mm_pct", "period_45FJ_30mm_s")}


def published(id: str) -> Reference:
    """The published point named id; a KeyError naming the known ids otherwise."""
    try:
        return REFERENCES[id]
    except KeyError:
        raise KeyError(f"no published point {id!r}; known: {', '.join(REFERENCES)}") from None


def value(id: str) -> float:
    """The published value in SI units (m, rad, fraction, s, Hz, W)."""
    return published(id).si


def theta_min_deg(theta_max_deg: float, flexible_joint: bool) -> float:
    """The published closed angle of a design (Sec. 4.1)."""
    if flexible_joint:
        return published("theta_min_FJ_deg").value
    return published(f"theta_min_{theta_max_deg:.0f}noFJ_deg").value


def paper_rt_45FJ() -> dict[float, float]:
    """stroke (m) -> published R_T (fraction) of the burrower with 45-FJ feet (Sec. 4.3)."""
    return {s_mm * 1e-3: value(rt) for s_mm, (rt, _) in BURROWER_RUNS.items()}


def paper_period_s(stroke_mm: float) -> float:
    """The published drive period of the burrower run at that stroke (Sec. 4.3)."""
    try:
        return value(BURROWER_RUNS[float(stroke_mm)][1])
    except KeyError:
        raise KeyError(f"the paper reports burrower runs at {', '.join(f'{s:g}' for s in BURROWER_RUNS)} mm only, "
                       f"not {stroke_mm!r}") from None


def as_records() -> list[dict]:
    """All points as plain dicts (for summary.json and the report)."""
    out = []
    for r in REFERENCES.values():
        out.append({"id": r.id, "quantity": r.quantity, "value": r.value, "unit": r.unit, "tolerance": r.tolerance,
                    "tolerance_source": r.tolerance_source, "tolerance_reason": r.tolerance_reason, "kind": r.kind,
                    "form": r.form, "section": r.section, "sentence": r.sentence, "conditions": dict(r.conditions)})
    return out
