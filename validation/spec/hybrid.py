"""The coupled burrower's run, as data: the burrower, the DEM bed of its front pair and the coupling
(docs/coupling.md), checked against the bed and built from a hybrid-burrow scene."""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from rft_model.designs import design
from validation.spec.dem import TINY_BED, WALL_CLEARANCE_GRAINS, BedSpec, FootScene

#: The checks' tolerances are the scenes' gates (validation/scenes/hybrid-*.json); a run is stopped as
#: diverged when a pair passes this many times the drive speed, or the DEM foot and the FMU's front pair
#: part by more than POSITION_TOL_M, or the foot leaves its planned path.
SPEED_LIMIT_FACTOR = 10.0
POSITION_TOL_M = 1e-9              # DEM foot against the FMU's front pair
#: The DEM foot's planned path (the box is placed around it): forward (n_cycles + FORWARD_MARGIN_STROKES)
#: strokes (the front pair moves forward by at most one stroke per cycle); backward whatever room the bed
#: leaves, at most n_cycles strokes and at least MIN_BACK_STROKES (a burrower that walks backwards).  A run
#: that leaves the path is stopped as diverged.
FORWARD_MARGIN_STROKES = 0.1
MIN_BACK_STROKES = 0.1


#: The beds a coupled run may use.  "long-4mm" (the heavy scenes): the paper-reading bed's grains and depth
#: (4 mm spheres, about 31 mm deep, validation.spec.dem.BedSpec.paper_reading) in a box 30 cm long, 15,000
#: spheres, so that the front pair's path of two 100 mm cycles fits with three grains to each wall; the
#: time step at the decks' 20 % limit, as the buried reference beds use (validation.studies.dem_reference).
BEDS = {"tiny": TINY_BED, "paper-reading": BedSpec.paper_reading(),
        "long-4mm": BedSpec.paper_reading(box_x_m=0.30, n_spheres=15_000, dt_fraction=0.2)}


@dataclass(frozen=True)
class HybridSpec:
    """One coupled run: the burrower (design, stroke, period, cycles), the DEM bed of its front pair, the
    coupling (DEM steps per communication step, the FMU's pair mass and actuator), the FMU's FMI version."""
    design_name: str = "45-FJ"
    stroke_m: float = 0.010
    period_s: float = 1.0
    n_cycles: int = 2
    bed: BedSpec = TINY_BED
    steps_per_exchange: int = 10
    pair_mass_kg: float = 0.1
    stiffness_N_per_m: float = 2e4
    damping_ratio: float = 0.5
    fmi_version: int = 2
    timeout_s: float = 900.0
    theta_start_deg: float | None = None       # the DEM foot's start angle; None: the design's theta_min
    active_margin_m: float = 0.0               # > 0: grains farther than this from the foot's path frozen
    hinge_damping_Nms: float = 1e-3            # the foot's overdamped hinge (in.foot's default law)
    omega_cap_rad_s: float = 5.0

    @property
    def damping_N_s_per_m(self) -> float:
        """c of the damping ratio for two equal pairs (reduced mass m / 2), as the FMU defines zeta."""
        return 2.0 * self.damping_ratio * math.sqrt(self.stiffness_N_per_m * self.pair_mass_kg / 2.0)

    @property
    def drive_speed_m_s(self) -> float:
        return 2.0 * self.stroke_m / self.period_s

    def foot_scene(self) -> FootScene:
        """The front pair's DEM foot: closed at the design's theta_min, first moved forward (+x, the
        penetrating direction), top edges level with the surface (Sec. 3.3.2); legs give its planned path."""
        d = design(self.design_name)
        fwd, back = self.planned_path_m
        th0 = d.theta_min_deg if self.theta_start_deg is None else self.theta_start_deg
        return FootScene(design_name=self.design_name, drive="closing", theta_start_deg=th0,
                         legs_m=(fwd, fwd + back), speed_m_s=self.drive_speed_m_s, hinge="library-overdamped",
                         hinge_damping_Nms=self.hinge_damping_Nms, omega_cap_rad_s=self.omega_cap_rad_s,
                         out_every_m=0.5e-3, active_margin_m=self.active_margin_m)

    @property
    def planned_path_m(self) -> tuple[float, float]:
        """(forward, backward) extent of the DEM foot's planned path from its start, m."""
        room = self.bed.box_x_m - design(self.design_name).l_m - 2 * WALL_CLEARANCE_GRAINS * self.bed.grain_d_m
        fwd = (self.n_cycles + FORWARD_MARGIN_STROKES) * self.stroke_m
        back = min(self.n_cycles * self.stroke_m, room - fwd - 1e-6)      # 1 um: roundoff at the walls
        return fwd, max(back, MIN_BACK_STROKES * self.stroke_m)

    def validate(self) -> "HybridSpec":
        foot = self.foot_scene()
        foot.validate(self.bed)
        return self

    def as_dict(self) -> dict:
        out = asdict(self)
        out["bed"] = self.bed.as_dict()
        return out


def comm_step_s(spec: HybridSpec) -> float:
    return spec.steps_per_exchange * spec.bed.dt_s


def spec_of_scene(scene) -> HybridSpec:
    bed = BEDS[scene.dem["bed"]]
    c = scene.coupling
    return HybridSpec(design_name=scene.design, stroke_m=scene.stroke_mm * 1e-3, period_s=scene.period_s,
                      n_cycles=scene.n_cycles, bed=bed, steps_per_exchange=c["steps_per_exchange"],
                      pair_mass_kg=c["pair_mass_kg"], stiffness_N_per_m=c["actuator_stiffness_N_per_m"],
                      damping_ratio=c["damping_ratio"], timeout_s=scene.dem["timeout_s"],
                      theta_start_deg=scene.dem.get("theta_start_deg"),
                      active_margin_m=scene.dem.get("active_margin_grains", 0.0) * bed.grain_d_m)
