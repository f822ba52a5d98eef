"""The one table of foot designs and media, each number with its source.

rft_model reads it, the FMU build generates its model-description defaults and design presets from it,
and the DEM runner fills deck variables from it.  Nothing else holds a second copy of these numbers.

Paper: Kim, Treers, Huh, Stuart, Front. Robot. AI 10:1214160 (2023); sections are the paper's.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace

from .kinematics import FootKinematics
from .media import GLASS_BEADS, Medium
from .references import theta_min_deg, value

#: Published kinematics calibration point, 45 deg with flexible joint (Sec. 4.2, experiment): the
#: distances to open fully and to close fully (rft_model.references).
OPEN_DISTANCE_45FJ_M = value("open_distance_45FJ_mm")
CLOSE_DISTANCE_45FJ_M = value("close_distance_45FJ_mm")
#: DEM, Sec. 4.2: without the joint gap the foot needs about 10 mm more translation to close.
NO_FJ_EXTRA_CLOSE_M = value("no_gap_extra_close_dem_mm")

#: ASSUMPTION (the paper gives no displacement for the other designs): the opening and closing
#: distances scale in proportion to theta_max from the 45-FJ calibration.  This makes both of the
#: paper's qualitative statements of Sec. 4.1 hold: a larger theta_max opens and closes more steeply
#: (angle range / distance grows) and needs more displacement to saturate.  Without the flexible joint
#: the closing distance is 10 mm longer (Sec. 4.2, DEM gap effect).
SCALING_ASSUMPTION = (
    "opening/closing distances of designs other than 45-FJ are scaled in proportion to theta_max from "
    f"45-FJ's {OPEN_DISTANCE_45FJ_M * 1e3:g} mm / {CLOSE_DISTANCE_45FJ_M * 1e3:g} mm (Sec. 4.2); no-FJ designs "
    f"close over {NO_FJ_EXTRA_CLOSE_M * 1e3:g} mm more (Sec. 4.2, DEM); "
    "this is an assumption of this project, not a published measurement"
)

SOURCES = {
    "l_m": "plate length 30 mm, Sec. 2.1",
    "h_m": "plate height = joint depth d = 20 mm, Sec. 2.1",
    "t_m": "plate thickness 1 mm, Sec. 2.1",
    "w_c_m": "central intruder width 5 mm, Sec. 3.3.2 (DEM)",
    "g_m": "flexible joint width 5 mm, regular joint 1 mm, Sec. 2.1",
    "dem_gap_m": "DEM emulates the flexible joint with a 2 mm gap (0 without), Sec. 3.3.2",
    "hinge_offset_m": "distance from the intruder's side face to each plate's hinge axis: 0 in the paper's "
                      "Eq. 2 (hinges on the intruder edges); a DEM comparison sets the DEM's gap, so that both "
                      "describe one resistive plane (choice of this project)",
    "theta_max_rad": "30, 45, 60 deg designs, Sec. 3.1",
    "theta_min_rad": "published closed angles, Sec. 4.1 (references theta_min_FJ_deg, theta_min_<30|45|60>noFJ_deg)",
    "depth_m": "burrower feet at 5 cm depth, Sec. 3.2",
    "body_density_kg_m3": "DEM foot body density 470 kg/m3, Sec. 3.3.2",
    "opening_distance_m": "45-FJ: published open_distance_45FJ_mm, Sec. 4.2; others scaled (assumption, "
                          "SCALING_ASSUMPTION)",
    "closing_distance_m": "45-FJ: published close_distance_45FJ_mm, Sec. 4.2; others scaled (assumption)",
    "medium": "glass beads, zeta 0.33, Treers et al. 2021",
}


def _check_range(name: str, value: float, lo: float, hi: float, lo_open=True, hi_open=False, unit=""):
    ok = math.isfinite(value) and (value > lo if lo_open else value >= lo) and (value < hi if hi_open else value <= hi)
    if not ok:
        lb = "(" if lo_open else "["
        rb = ")" if hi_open else "]"
        raise ValueError(f"{name} must be in {lb}{lo:g}, {hi:g}{rb}{unit}, got {value!r}")


@dataclass(frozen=True)
class FootDesign:
    """One origami foot pair on its central intruder, as the paper's Fig. 2 draws it.  SI units.

    Kinematics (Sec. 3.3.1): opening is a quadratic in displacement saturating at theta_max, closing a
    double exponential towards theta_min.  By default the coefficients are calibrated from
    ``opening_distance_m`` and ``closing_distance_m``; ``opening_coeffs`` (O1, O2, O3) and
    ``closing_coeffs`` (C1, C2, C3, C4), in rad and m, override them (for example from ``fit_opening``).
    """

    name: str
    flexible_joint: bool
    theta_max_rad: float
    theta_min_rad: float
    l_m: float = 0.030
    h_m: float = 0.020
    t_m: float = 0.001
    w_c_m: float = 0.005
    g_m: float = 0.005
    dem_gap_m: float = 0.002
    hinge_offset_m: float = 0.0
    depth_m: float = 0.050
    body_density_kg_m3: float = 470.0
    opening_distance_m: float = OPEN_DISTANCE_45FJ_M
    closing_distance_m: float = CLOSE_DISTANCE_45FJ_M
    medium: Medium = GLASS_BEADS
    opening_coeffs: tuple | None = None
    closing_coeffs: tuple | None = None
    sources: dict = field(default_factory=lambda: dict(SOURCES), compare=False, repr=False)

    def __post_init__(self):
        for name in ("l_m", "h_m", "t_m", "opening_distance_m", "closing_distance_m"):
            _check_range(name, getattr(self, name), 0.0, 10.0, unit=" m")
        _check_range("w_c_m", self.w_c_m, 0.0, 10.0, lo_open=False, unit=" m")
        _check_range("g_m", self.g_m, 0.0, 10.0, lo_open=False, unit=" m")
        _check_range("dem_gap_m", self.dem_gap_m, 0.0, 10.0, lo_open=False, unit=" m")
        _check_range("hinge_offset_m", self.hinge_offset_m, 0.0, 10.0, lo_open=False, unit=" m")
        _check_range("depth_m", self.depth_m, 0.0, 100.0, unit=" m")
        _check_range("body_density_kg_m3", self.body_density_kg_m3, 0.0, 1e5, unit=" kg/m3")
        _check_range("theta_max_deg", math.degrees(self.theta_max_rad), 0.0, 90.0, hi_open=True, unit=" deg")
        _check_range("theta_min_deg", math.degrees(self.theta_min_rad), 0.0, math.degrees(self.theta_max_rad),
                     lo_open=False, unit=" deg (theta_min <= theta_max)")

    @property
    def theta_max_deg(self) -> float:
        return math.degrees(self.theta_max_rad)

    @property
    def theta_min_deg(self) -> float:
        return math.degrees(self.theta_min_rad)

    def with_(self, **changes) -> "FootDesign":
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)

    def with_deg(self, theta_max_deg: float | None = None, theta_min_deg: float | None = None, **changes):
        """A copy with angles given in degrees; the calibrated distances are rescaled with theta_max."""
        if theta_max_deg is not None:
            changes["theta_max_rad"] = math.radians(theta_max_deg)
            changes.setdefault("opening_distance_m", scaled_opening_distance_m(theta_max_deg))
            changes.setdefault("closing_distance_m", scaled_closing_distance_m(theta_max_deg, self.flexible_joint))
        if theta_min_deg is not None:
            changes["theta_min_rad"] = math.radians(theta_min_deg)
        return replace(self, **changes)

    def kinematics(self):
        return FootKinematics.from_design(self)

    def as_dict(self) -> dict:
        out = {f.name: getattr(self, f.name) for f in fields(self) if f.name not in ("medium", "sources")}
        out["medium"] = self.medium.name
        out["zeta"] = self.medium.zeta
        return out


def scaled_opening_distance_m(theta_max_deg: float) -> float:
    """Opening distance by the scaling assumption (SCALING_ASSUMPTION)."""
    return OPEN_DISTANCE_45FJ_M * theta_max_deg / 45.0


def scaled_closing_distance_m(theta_max_deg: float, flexible_joint: bool) -> float:
    """Closing distance by the scaling assumption (SCALING_ASSUMPTION)."""
    return CLOSE_DISTANCE_45FJ_M * theta_max_deg / 45.0 + (0.0 if flexible_joint else NO_FJ_EXTRA_CLOSE_M)


def _paper_design(theta_max_deg: int, fj: bool) -> FootDesign:
    return FootDesign(
        name=f"{theta_max_deg}-{'FJ' if fj else 'noFJ'}",
        flexible_joint=fj,
        theta_max_rad=math.radians(theta_max_deg),
        theta_min_rad=math.radians(theta_min_deg(theta_max_deg, fj)),   # published, Sec. 4.1
        g_m=0.005 if fj else 0.001,
        dem_gap_m=0.002 if fj else 0.0,
        opening_distance_m=scaled_opening_distance_m(theta_max_deg),
        closing_distance_m=scaled_closing_distance_m(theta_max_deg, fj),
    )


#: The paper's six designs by name (Sec. 3.1).
DESIGNS: dict[str, FootDesign] = {
    d.name: d for d in (_paper_design(a, fj) for a in (30, 45, 60) for fj in (True, False))
}


def design(name: str) -> FootDesign:
    """One of the paper's six designs by name (30-FJ, 30-noFJ, 45-FJ, 45-noFJ, 60-FJ, 60-noFJ)."""
    try:
        return DESIGNS[name]
    except KeyError:
        raise ValueError(f"design must be one of {', '.join(DESIGNS)}, got {name!r}") from None


@dataclass(frozen=True)
class DemBed:
    """The DEM granular bed of the paper (Sec. 3.3.2) and the experiments' media (Sec. 3.1), for the
    LIGGGHTS decks.  SI units."""

    grain_diameter_m: float = 0.002        # Sec. 3.3.2, monodisperse 2 mm
    n_spheres: int = 10_000                # Sec. 3.3.2
    box_x_m: float = 0.20                  # Sec. 3.3.2, 20 x 10 x 10 cm
    box_y_m: float = 0.10
    box_z_m: float = 0.10
    bed_depth_m: float = 0.035             # Sec. 3.3.2, about 3.5 cm deep
    friction: float = 0.73                 # Sec. 3.3.2, from a 24.6 deg tilt-bed angle
    grain_density_kg_m3: float = 1930.0    # Sec. 3.3.2
    cohesion: float = 0.0                  # Sec. 3.3.2, none
    drag_speed_m_s: float = 0.020          # Sec. 3.3.2, 20 mm/s
    drag_distance_m: float = 0.100         # Sec. 3.3.2, 10 cm
    mixture_diameters_m: tuple = (0.001, 0.002)   # Sec. 3.1, experiments' 1 mm / 2 mm mixture
    mixture_bulk_density_kg_m3: float = 1430.0    # Sec. 3.1
    # --- DEM contact model (LIGGGHTS decks, liggghts_inputs/); fields added for the DEM runner ---
    young_modulus_Pa: float = 5.0e6        # SOFTENED (glass is about 63 GPa): choice of this project, usual
                                           # practice for quasi-static drag (docs/references.md); sets the time step
    poisson_ratio: float = 0.25            # glass, about 0.2-0.25: choice of this project
    restitution: float = 0.5               # choice of this project (the paper's Chrono NSC run gives none)
    rolling_friction: float = 0.0          # paper gives none (Sec. 3.3.2); CDT rolling friction coefficient
    foot_friction: float = 0.73            # grain-foot friction: choice of this project (= grain friction,
                                           # the paper gives one coefficient only, Sec. 3.3.2)
    time_step_fraction_of_rayleigh: float = 0.15   # choice of this project (10-20 % is usual, docs/references.md)
    max_time_step_fraction_of_rayleigh: float = 0.20   # refused above this (requirement of this project)
    #: 10,000 spheres of 2 mm diameter fill a 20 x 10 cm floor only about 3.5 MM deep, not 3.5 cm (Sec. 3.3.2
    #: is inconsistent by a factor 10 in depth); 10,000 spheres of 4 mm (i.e. "2 mm" read as the radius) give
    #: about 3 cm.  Paper-scale runs use this reading: choice of this project, said so in every report.
    paper_reading_grain_diameter_m: float = 0.004


DEM_BED = DemBed()
