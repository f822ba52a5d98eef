"""DEM scene parameters: the bed and the foot run, range-checked before anything runs (Kim et al. 2023,
Sec. 3.3.2).  Every number comes from rft_model.designs (DEM_BED, DESIGNS) or is a documented choice here;
``deck_vars`` turns a checked scene into the numbers passed to the decks with ``-var`` (nothing else).
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace

from rft_model.designs import DEM_BED, FootDesign, design

#: Random loose packing used to estimate a bed's depth before it is built (choice of this project).
PACKING_ESTIMATE = 0.58
#: Clearance between the foot's swept path and the box walls, in grain diameters (choice of this project;
#: docs/references.md, LIGGGHTS: grains compressed against a near wall pushed the plate shut).
WALL_CLEARANCE_GRAINS = 3.0
DRIVES = ("opening", "closing", "reversal")
HINGES = ("deck", "library-overdamped", "library-inertial")
#: The fold end of each joint's slot: "open-slot" (three separate boxes: grains pass between intruder and plate)
#: or "closed" (the film of the flexible joint, Sec. 2.1, as a fixed wall at the fold end; run.meshes).
FOLDS = ("open-slot", "closed")
#: The seeds in.zone gives its particle template and distribution (a pour seed must differ from each).
ZONE_TEMPLATE_SEEDS = (49979693, 67867967)
#: The graded bed's fields (in.zone), all 0 for a bed of in.bed alone.
ZONE_FIELDS = ("zone_grain_d_m", "zone_x_lo_m", "zone_x_hi_m", "zone_y_half_m", "zone_z_lo_m")
#: in.foot's legs: leg_0 ... leg_7.
MAX_LEGS = 8
#: The seeds in.bed gives its particle templates and distribution (a pour seed must differ from each).
DECK_TEMPLATE_SEEDS = (15485867, 32452843, 32452867)

#: The table in.foot writes, as the runner reads it: deck column -> (DataFrame column, factor to the unit in
#: its name); part of what shapes an archived run (records.dem_archive).
TABLE_COLUMNS = {
    "time_s": ("time_s", 1.0),
    "path_m": ("displacement_mm", 1e3),
    "x_m": ("x_mm", 1e3),
    "theta_left_deg": ("theta_left_deg", 1.0),
    "theta_right_deg": ("theta_right_deg", 1.0),
    "force_x_plate_left_N": ("force_x_plate_left_N", 1.0),
    "force_x_plate_right_N": ("force_x_plate_right_N", 1.0),
    "force_x_intruder_N": ("force_x_intruder_N", 1.0),
    "force_x_total_N": ("force_x_total_N", 1.0),
    "hinge_torque_left_Nm": ("hinge_torque_left_Nm", 1.0),
    "hinge_torque_right_Nm": ("hinge_torque_right_Nm", 1.0),
    "leg": ("leg", 1.0),
    "n_atoms": ("n_spheres", 1.0),
}


def _check(name: str, value, lo, hi, lo_open=False, hi_open=False, unit=""):
    """Raise ValueError naming the parameter and its allowed range."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number in {'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}"
                         f"{unit}, got {value!r}") from None
    ok = math.isfinite(v) and (v > lo if lo_open else v >= lo) and (v < hi if hi_open else v <= hi)
    if not ok:
        raise ValueError(f"{name} must be in {'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}{unit}, "
                         f"got {value!r}")
    return v


def _check_int(name: str, value, lo: int, hi: int):
    if isinstance(value, bool) or not isinstance(value, int) and not (isinstance(value, float) and value.is_integer()):
        raise ValueError(f"{name} must be an integer in [{lo}, {hi}], got {value!r}")
    _check(name, value, lo, hi)
    return int(value)


def _is_prime(n: int) -> bool:
    if n < 2:
        return False
    f = 2
    while f * f <= n:
        if n % f == 0:
            return False
        f += 1
    return True


def rayleigh_time_s(radius_m: float, density_kg_m3: float, youngs_Pa: float, poisson: float) -> float:
    """Rayleigh time of a Hertz sphere: pi r sqrt(rho/G) / (0.1631 nu + 0.8766), G = E / (2 (1 + nu))."""
    shear = youngs_Pa / (2.0 * (1.0 + poisson))
    return math.pi * radius_m * math.sqrt(density_kg_m3 / shear) / (0.1631 * poisson + 0.8766)


@dataclass(frozen=True)
class BedSpec:
    """Everything that shapes a poured and settled bed (in.bed).  SI units.  Defaults: the paper's DEM bed
    (DEM_BED, Sec. 3.3.2); the experiments' 1 mm / 2 mm mixture is ``BedSpec.mixture()``."""

    grain_d_m: float = DEM_BED.grain_diameter_m
    grain_d_small_m: float = 0.0               # 0 = monodisperse
    small_mass_pct: float = 50.0               # mixture: mass-% of small grains (choice of this project)
    n_spheres: int = DEM_BED.n_spheres
    box_x_m: float = DEM_BED.box_x_m
    box_y_m: float = DEM_BED.box_y_m
    box_z_m: float = DEM_BED.box_z_m
    density_kg_m3: float = DEM_BED.grain_density_kg_m3
    youngs_Pa: float = DEM_BED.young_modulus_Pa          # SOFTENED (see DemBed)
    poisson: float = DEM_BED.poisson_ratio
    restitution: float = DEM_BED.restitution
    friction: float = DEM_BED.friction
    friction_foot: float = DEM_BED.foot_friction
    rolling_friction: float = DEM_BED.rolling_friction
    dt_fraction: float = DEM_BED.time_step_fraction_of_rayleigh
    seed: int = 15485863
    pour_friction: float = -1.0                # < 0: the bed settles with `friction` only; >= 0: it first
                                               # settles with this friction (denser), then with `friction`
    # a graded bed (in.zone): the grains of the settled bed with centres in the zone (x, |y|, z from zone_z_lo_m
    # up) are replaced by grains of zone_grain_d_m of the same solid volume, poured into it and settled
    zone_grain_d_m: float = 0.0                # 0 = no zone (the bed of in.bed alone)
    zone_x_lo_m: float = 0.0
    zone_x_hi_m: float = 0.0
    zone_y_half_m: float = 0.0
    zone_z_lo_m: float = 0.0

    @classmethod
    def paper_reading(cls, **changes) -> "BedSpec":
        """The paper's bed with "2 mm" read as the radius, so that 10,000 spheres are about 3 cm deep
        (DemBed.paper_reading_grain_diameter_m explains why)."""
        return replace(cls(grain_d_m=DEM_BED.paper_reading_grain_diameter_m), **changes)

    @classmethod
    def mixture(cls, **changes) -> "BedSpec":
        """The experiments' 1 mm / 2 mm glass-bead mixture (Sec. 3.1)."""
        small, big = sorted(DEM_BED.mixture_diameters_m)
        return replace(cls(grain_d_m=big, grain_d_small_m=small), **changes)

    @property
    def d_min_m(self) -> float:
        d = self.grain_d_small_m if self.grain_d_small_m > 0 else self.grain_d_m
        return min(d, self.zone_grain_d_m) if self.zone_grain_d_m > 0 else d

    @property
    def graded(self) -> bool:
        return self.zone_grain_d_m > 0

    def base(self) -> "BedSpec":
        """The bed in.bed pours (a graded bed is this one with its zone regraded by in.zone)."""
        return replace(self, **{k: 0.0 for k in ZONE_FIELDS})

    @property
    def t_rayleigh_s(self) -> float:
        return rayleigh_time_s(0.5 * self.d_min_m, self.density_kg_m3, self.youngs_Pa, self.poisson)

    @property
    def dt_s(self) -> float:
        return self.dt_fraction * self.t_rayleigh_s

    def estimated_depth_m(self) -> float:
        """Depth the bed will settle to, from its solid volume at PACKING_ESTIMATE (before building it)."""
        if self.grain_d_small_m > 0:
            # mass-% is volume-% for one density: mean sphere volume of the mixture by number
            fs = self.small_mass_pct / 100.0
            v_s, v_b = (math.pi / 6 * d ** 3 for d in (self.grain_d_small_m, self.grain_d_m))
            n_s, n_b = fs / v_s, (1 - fs) / v_b
            v_mean = (n_s * v_s + n_b * v_b) / (n_s + n_b)
        else:
            v_mean = math.pi / 6 * self.grain_d_m ** 3
        return self.n_spheres * v_mean / (PACKING_ESTIMATE * self.box_x_m * self.box_y_m)

    def validate(self) -> "BedSpec":
        _check("grain_d_m", self.grain_d_m, 0.5e-3, 10e-3, unit=" m")
        if self.grain_d_small_m != 0:
            _check("grain_d_small_m", self.grain_d_small_m, 0.5e-3, self.grain_d_m, hi_open=True,
                   unit=" m (0 = monodisperse)")
        _check("small_mass_pct", self.small_mass_pct, 0.0, 100.0, lo_open=True, hi_open=True, unit=" %")
        _check_int("n_spheres", self.n_spheres, 100, 300_000)
        for name in ("box_x_m", "box_y_m", "box_z_m"):
            _check(name, getattr(self, name), 0.02, 1.0, unit=" m")
        _check("density_kg_m3", self.density_kg_m3, 100.0, 20_000.0, unit=" kg/m3")
        _check("youngs_Pa", self.youngs_Pa, 1e5, 1e11, unit=" Pa")
        _check("poisson", self.poisson, 0.0, 0.5, hi_open=True)
        _check("restitution", self.restitution, 0.05, 1.0)
        _check("friction", self.friction, 0.0, 2.0)
        _check("friction_foot", self.friction_foot, 0.0, 2.0)
        _check("rolling_friction", self.rolling_friction, 0.0, 1.0)
        if self.pour_friction != -1.0:
            _check("pour_friction", self.pour_friction, 0.0, self.friction,
                   unit=" (-1 = no dense pour; else at most the grain friction)")
        _check("dt_fraction", self.dt_fraction, 0.0, DEM_BED.max_time_step_fraction_of_rayleigh, lo_open=True,
               unit=" of the Rayleigh time (time step refused above 20 %)")
        seed = _check_int("seed", self.seed, 10_001, 2 ** 31 - 1)
        if not _is_prime(seed):
            raise ValueError(f"seed must be a prime in [10001, 2147483647] (LIGGGHTS insertion), got {seed}")
        if seed in DECK_TEMPLATE_SEEDS:
            raise ValueError(f"seed must differ from in.bed's own template seeds {DECK_TEMPLATE_SEEDS} (LIGGGHTS "
                             f"requires all seeds of one insertion to differ), got {seed}")
        if self.graded:
            _check("zone_grain_d_m", self.zone_grain_d_m, 0.5e-3, self.grain_d_m, hi_open=True,
                   unit=" m (0 = no zone; else finer than grain_d_m)")
            if self.grain_d_small_m != 0:
                raise ValueError("zone_grain_d_m needs a monodisperse bed (grain_d_small_m = 0), got "
                                 f"grain_d_small_m={self.grain_d_small_m!r}")
            _check("zone_x_lo_m", self.zone_x_lo_m, 0.0, self.box_x_m, unit=" m")
            _check("zone_x_hi_m", self.zone_x_hi_m, self.zone_x_lo_m + 4 * self.grain_d_m, self.box_x_m,
                   unit=" m (at least four grains beyond zone_x_lo_m)")
            _check("zone_y_half_m", self.zone_y_half_m, 2 * self.grain_d_m, 0.5 * self.box_y_m, unit=" m")
            _check("zone_z_lo_m", self.zone_z_lo_m, 0.0, self.box_z_m, hi_open=True, unit=" m")
            if seed in ZONE_TEMPLATE_SEEDS:
                raise ValueError(f"seed must differ from in.zone's template seeds {ZONE_TEMPLATE_SEEDS}, got {seed}")
        elif any(getattr(self, k) != 0 for k in ZONE_FIELDS[1:]):
            raise ValueError("the zone's box needs zone_grain_d_m > 0 (0 = no zone)")
        fill = self.n_spheres * math.pi / 6 * self.grain_d_m ** 3 / (self.box_x_m * self.box_y_m * self.box_z_m)
        if fill > 0.30:
            raise ValueError(f"n_spheres must fill at most 30 % of the box volume for the pour, "
                             f"got {fill:.0%} ({self.n_spheres} spheres)")
        return self

    def deck_vars(self) -> dict:
        """The -var values of in.bed (numbers only)."""
        return {
            "grain_d": self.grain_d_m, "grain_d_small": self.grain_d_small_m, "small_mass_pct": self.small_mass_pct,
            "n_spheres": int(self.n_spheres), "density": self.density_kg_m3, "youngs": self.youngs_Pa,
            "poisson": self.poisson, "restitution": self.restitution, "friction": self.friction,
            "friction_foot": self.friction_foot, "rolling": self.rolling_friction, "dt_fraction": self.dt_fraction,
            "dt_fraction_max": DEM_BED.max_time_step_fraction_of_rayleigh, "seed": int(self.seed),
            "box_x": self.box_x_m, "box_y": self.box_y_m, "box_z": self.box_z_m,
            "pour_friction": self.pour_friction,
        }

    def zone_deck_vars(self) -> dict:
        """The -var values of in.zone beyond the bed's own (numbers only); empty for an ungraded bed."""
        if not self.graded:
            return {}
        return {"zone_grain_d": self.zone_grain_d_m, "zone_x_lo": self.zone_x_lo_m, "zone_x_hi": self.zone_x_hi_m,
                "zone_y": self.zone_y_half_m, "zone_z_lo": self.zone_z_lo_m}

    def as_dict(self) -> dict:
        out = asdict(self)
        if not self.graded:          # an ungraded bed reads as it did before the zone existed
            for k in ZONE_FIELDS:
                out.pop(k)
        return out


@dataclass(frozen=True)
class FootScene:
    """One foot run: a design from rft_model.designs, a drive and the hinge law (Sec. 3.3.2).

    drive: "opening" (from theta_start, dragged in -x, the anchoring direction), "closing" (from theta_max,
    dragged in +x, the penetrating direction) or "reversal" (opening, then n_reversals reversals).
    hinge: "deck" (the overdamped law inside in.foot), "library-overdamped" (the same law stepped from
    Python through libliggghts) or "library-inertial" (plate inertia from its density, with damping).
    """

    design_name: str = "45-FJ"
    drive: str = "opening"
    stroke_m: float = DEM_BED.drag_distance_m
    speed_m_s: float = DEM_BED.drag_speed_m_s
    n_reversals: int | None = None             # None: 1 for "reversal", else 0
    theta_start_deg: float | None = None       # None: 10 deg for opening (about the closed angle, Sec. 4.1),
                                               # theta_max for closing
    theta_closed_deg: float = 0.0              # closed limit (plate parallel to the intruder)
    plates: bool = True                        # False = bare intruder
    gap_m: float | None = None                 # None: the design's dem_gap_m
    foot_top_depth_m: float = 0.0              # 0 = top edges level with the surface (Sec. 3.3.2)
    hinge: str = "deck"
    hinge_damping_Nms: float = 1e-3            # overdamped law, choice of this project
    omega_cap_rad_s: float = 5.0               # choice of this project
    out_every_m: float = 0.25e-3               # a row every 0.25 mm (<= 0.5 mm required)
    vtk_every_m: float = 0.0                   # 0 = no VTK dumps
    settle_time_s: float = 0.05
    x_offset_m: float = 0.0
    steps_per_call: int = 1                    # library loop: steps between hinge updates
    legs_m: tuple | None = None                # lengths of the legs (at most MAX_LEGS); None: every leg stroke_m
    hinge_locked: bool = False                 # True: the plates stay at theta_start (a locked foot, deck hinge)
    active_margin_m: float = 0.0               # > 0: only grains within this of the swept volume move (an
                                               # effect a scene may call for: "active-zone"); 0 = all move
    active_wall_strip_m: float = 0.0           # active zone: a frozen strip at a side wall narrower than this is
                                               # integrated too (in.foot active_wall_strip; liggghts_inputs/README.md
                                               # "Sphere loss"); 0 = the zone as active_margin_m gives it
    fold: str = "open-slot"                    # FOLDS: "closed" = a fixed wall closes each slot at its fold end
    fold_clearance_m: float = 0.5e-3           # closed fold: room left between the wall and the plate's hinge
                                               # edge (no pinching), less than the finest grain (none passes)

    @property
    def foot(self) -> FootDesign:
        return design(self.design_name)

    @property
    def first_dir(self) -> int:
        return +1 if self.drive == "closing" else -1

    @property
    def reversals(self) -> int:
        if self.legs_m is not None:
            return len(self.legs_m) - 1
        return self.n_reversals if self.n_reversals is not None else (1 if self.drive == "reversal" else 0)

    @property
    def legs(self) -> tuple:
        """The length of each leg, m."""
        if self.legs_m is not None:
            return tuple(float(x) for x in self.legs_m)
        return (float(self.stroke_m),) * (self.reversals + 1)

    @property
    def excursion_m(self) -> tuple[float, float]:
        """(lowest, highest) hinge position relative to its start over the path (lo <= 0 <= hi)."""
        pos, lo, hi = 0.0, 0.0, 0.0
        for k, leg in enumerate(self.legs):
            pos += self.first_dir * (1 if k % 2 == 0 else -1) * leg
            lo, hi = min(lo, pos), max(hi, pos)
        return lo, hi

    @property
    def theta_start(self) -> float:
        if self.theta_start_deg is not None:
            return float(self.theta_start_deg)
        return self.foot.theta_max_deg if self.drive == "closing" else 10.0

    @property
    def gap(self) -> float:
        return self.foot.dem_gap_m if self.gap_m is None else float(self.gap_m)

    @property
    def path_m(self) -> float:
        return sum(self.legs)

    def hinge_start_x_m(self, bed: BedSpec) -> float:
        """x of the hinges at the start: the path centred in the box (in.foot's x_h0)."""
        lo, hi = self.excursion_m
        return 0.5 * bed.box_x_m - 0.5 * (lo + hi) + 0.5 * self.foot.l_m + self.x_offset_m

    def fold_walls_m(self) -> list[tuple[tuple, tuple]]:
        """The closed fold's two walls as boxes (lo, hi) in the intruder's frame (validation.run.meshes): at
        the fold end (x from -t to 0, the plate thickness t of Sec. 2.1), across each slot from the intruder's
        side (|y| = w_c/2) to fold_clearance_m short of the hinge axis (|y| = w_c/2 + gap), over the foot's
        height.  The 25 um Kapton film of Sec. 2.1 closes the margin g there; a fixed, rigid wall is the start
        (no film stiffness, stretch or tearing).  Empty for the open slot."""
        if self.fold != "closed":
            return []
        f = self.foot
        y0, y1 = 0.5 * f.w_c_m, 0.5 * f.w_c_m + self.gap - self.fold_clearance_m
        return [((-f.t_m, y0, -f.h_m), (0.0, y1, 0.0)), ((-f.t_m, -y1, -f.h_m), (0.0, -y0, 0.0))]

    def validate(self, bed: BedSpec) -> "FootScene":
        foot = design(self.design_name)                      # ValueError for an unknown design
        if self.drive not in DRIVES:
            raise ValueError(f"drive must be one of {', '.join(DRIVES)}, got {self.drive!r}")
        if self.hinge not in HINGES:
            raise ValueError(f"hinge must be one of {', '.join(HINGES)}, got {self.hinge!r}")
        bed.validate()
        d = bed.grain_d_m
        clearance = WALL_CLEARANCE_GRAINS * d
        if self.legs_m is None:
            _check("stroke_m", self.stroke_m, 1e-3, bed.box_x_m - foot.l_m - 2 * clearance, unit=" m (the path must "
                   f"stay {WALL_CLEARANCE_GRAINS:g} grain diameters from the walls)")
        _check("speed_m_s", self.speed_m_s, 1e-4, 0.5, unit=" m/s")
        if self.legs_m is not None:
            if self.n_reversals is not None and self.n_reversals != len(self.legs_m) - 1:
                raise ValueError(f"n_reversals must be len(legs_m) - 1 = {len(self.legs_m) - 1} when legs_m is "
                                 f"given, got {self.n_reversals}")
            if not isinstance(self.legs_m, (tuple, list)) or not 1 <= len(self.legs_m) <= MAX_LEGS:
                raise ValueError(f"legs_m must be a list of 1 to {MAX_LEGS} leg lengths in m, got {self.legs_m!r}")
            for k, leg in enumerate(self.legs_m):
                _check(f"legs_m[{k}]", leg, 1e-3, bed.box_x_m, unit=" m")
        _check_int("n_reversals", self.reversals, 0, MAX_LEGS - 1)
        lo, hi = self.excursion_m
        room = bed.box_x_m - foot.l_m - 2 * clearance
        if hi - lo > room:
            raise ValueError(f"the path's excursion must be at most {room * 1e3:.1f} mm (the box less the foot and "
                             f"{WALL_CLEARANCE_GRAINS:g} grain diameters at each wall), got {(hi - lo) * 1e3:.1f} mm")
        if self.fold not in FOLDS:
            raise ValueError(f"fold must be one of {', '.join(FOLDS)}, got {self.fold!r}")
        if self.fold == "closed":
            _check("fold_clearance_m", self.fold_clearance_m, 1e-4, bed.d_min_m, hi_open=True,
                   unit=" m (below the finest grain diameter, so that no grain passes)")
            _check("gap_m", self.gap, self.fold_clearance_m + 0.2e-3, 0.02,
                   unit=" m (a closed fold needs a wall of at least 0.2 mm besides fold_clearance_m)")
            if not self.plates:
                raise ValueError("fold 'closed' needs the plates (plates=True)")
        if not isinstance(self.hinge_locked, bool):
            raise ValueError(f"hinge_locked must be true or false, got {self.hinge_locked!r}")
        if self.hinge_locked and self.hinge != "deck":
            raise ValueError(f"hinge_locked needs the deck hinge, got hinge {self.hinge!r}")
        _check("theta_closed_deg", self.theta_closed_deg, 0.0, foot.theta_max_deg, hi_open=True, unit=" deg")
        _check("theta_start_deg", self.theta_start, self.theta_closed_deg, foot.theta_max_deg,
               unit=" deg (between the closed limit and theta_max)")
        _check("gap_m", self.gap, 0.0, 0.02, unit=" m")
        _check("hinge_damping_Nms", self.hinge_damping_Nms, 1e-6, 1.0, unit=" N m s")
        _check("omega_cap_rad_s", self.omega_cap_rad_s, 0.01, 100.0, unit=" rad/s")
        _check("out_every_m", self.out_every_m, 1e-6, 0.5e-3, unit=" m (a row every <= 0.5 mm)")
        if self.vtk_every_m != 0:
            _check("vtk_every_m", self.vtk_every_m, self.out_every_m, self.path_m, unit=" m (0 = no VTK)")
        _check("settle_time_s", self.settle_time_s, 0.0, 2.0, unit=" s")
        _check_int("steps_per_call", self.steps_per_call, 1, 1000)
        if self.active_margin_m != 0:
            _check("active_margin_m", self.active_margin_m, 2 * d, 0.2, unit=" m (0 = every grain moves; else at "
                   "least two grain diameters)")
        if self.active_wall_strip_m != 0:
            if self.active_margin_m == 0:
                raise ValueError(f"active_wall_strip_m must be 0 without an active zone (active_margin_m 0), "
                                 f"got {self.active_wall_strip_m!r}")
            _check("active_wall_strip_m", self.active_wall_strip_m, d, 0.2, unit=" m (0 = off; else at least a grain)")
        depth = bed.estimated_depth_m()
        _check("foot_top_depth_m", self.foot_top_depth_m, 0.0, max(0.0, depth - foot.h_m - d),
               unit=" m below the surface (the foot must stay a grain above the floor)")
        if depth < foot.h_m + d:
            need = math.ceil(bed.n_spheres * (foot.h_m + d) / depth)
            raise ValueError(f"n_spheres must be at least {need} for grain_d_m={bed.grain_d_m:g}: {bed.n_spheres} "
                             f"spheres settle about {depth * 1e3:.1f} mm deep, less than the foot height "
                             f"{foot.h_m * 1e3:.0f} mm plus a grain")
        half_span = 0.5 * foot.w_c_m + self.gap + foot.l_m * math.sin(foot.theta_max_rad) + foot.t_m
        if half_span + clearance > 0.5 * bed.box_y_m:
            raise ValueError(f"box_y_m must be at least {2 * (half_span + clearance):.4f} m for this foot open at "
                             f"theta_max, got {bed.box_y_m:g}")
        x_room = bed.box_x_m - (hi - lo + foot.l_m) - 2 * clearance
        _check("x_offset_m", self.x_offset_m, -0.5 * x_room, 0.5 * x_room, unit=" m")
        return self

    def deck_vars(self, bed: BedSpec, foot_top_z_m: float) -> dict:
        """The -var values of in.foot (numbers only)."""
        foot = self.foot
        return {
            "grain_d": bed.grain_d_m, "grain_d_min": bed.d_min_m, "density": bed.density_kg_m3,
            "youngs": bed.youngs_Pa, "poisson": bed.poisson, "restitution": bed.restitution,
            "friction": bed.friction, "friction_foot": bed.friction_foot, "rolling": bed.rolling_friction,
            "dt_fraction": bed.dt_fraction, "dt_fraction_max": DEM_BED.max_time_step_fraction_of_rayleigh,
            "box_x": bed.box_x_m, "box_y": bed.box_y_m,
            "l": foot.l_m, "h": foot.h_m, "t": foot.t_m, "w_c": foot.w_c_m, "gap": self.gap,
            "body_density": foot.body_density_kg_m3, "foot_top_z": foot_top_z_m,
            "plates": int(self.plates), "theta_max_deg": foot.theta_max_deg,
            "theta_closed_deg": self.theta_closed_deg, "theta_start_deg": self.theta_start,
            "external_hinge": int(self.hinge != "deck"), "hinge_damping": self.hinge_damping_Nms,
            "omega_cap": self.omega_cap_rad_s, "speed": self.speed_m_s, "stroke": self.stroke_m,
            "first_dir": self.first_dir, "n_reversals": self.reversals, "x_offset": self.x_offset_m,
            "settle_time": self.settle_time_s, "out_every": self.out_every_m, "vtk_every": self.vtk_every_m,
            "active_margin": self.active_margin_m, "hinge_locked": int(self.hinge_locked),
            **{f"leg_{k}": leg for k, leg in enumerate(self.legs)},
            # only where it is used: a scene without it passes the -var values it passed before it existed
            **({"active_wall_strip": self.active_wall_strip_m} if self.active_wall_strip_m > 0 else {}),
        }

    def as_dict(self) -> dict:
        out = asdict(self)
        if self.fold == "open-slot":  # an open-slot scene reads as it did before the fold existed
            out.pop("fold")
            out.pop("fold_clearance_m")
        if self.active_wall_strip_m == 0:   # likewise a scene without the wall strip
            out.pop("active_wall_strip_m")
        out.update(first_dir=self.first_dir, n_reversals=self.reversals, theta_start_deg=self.theta_start,
                   gap_m=self.gap, legs_m=list(self.legs))
        return out


#: The tiny scene of the tests and `make dem-smoke`: 2,000 spheres of 5 mm in a 10 x 8.5 cm box (about 2.7 cm
#: deep), the time step at the 20 % limit.  Choice of this project: big enough to bury the 20 mm foot with
#: the walls three grains from its path, small enough to run in seconds.
TINY_BED = BedSpec(grain_d_m=0.005, n_spheres=2000, box_x_m=0.10, box_y_m=0.085, box_z_m=0.08, dt_fraction=0.2)


# ---- a foot-drag scene's DEM run -------------------------------------------------------------------------
def dem_theta_start_deg(scene) -> float | None:
    """The angle the DEM foot starts at, so that RFT starts there too (None for an RFT-only scene)."""
    if "dem" not in scene.fidelities:
        return scene.dem.get("theta_start_deg")
    return dem_specs(scene)[0].theta_start


def dem_hinge_offset_m(scene) -> float:
    """The DEM foot's gap between intruder and hinge when DEM is in the scene, so that the RFT drag describes
    the same resistive plane (0, the paper's Eq. 2 geometry, for an RFT-only scene)."""
    return dem_specs(scene)[0].gap if "dem" in scene.fidelities else 0.0


def drag_depth_m(scene) -> float:
    """Centroid depth of the foot in a drag scene: the scene's, or top edges level with the surface
    (the paper's DEM, Sec. 3.3.2), so that RFT and DEM see one depth."""
    h = design(scene.design).h_m
    return 0.5 * h if scene.depth_mm is None else scene.depth_mm * 1e-3


def dem_specs(scene) -> tuple["FootScene", "BedSpec"]:
    """The DEM foot and bed of a foot-drag scene (validation.spec.scenes.Scene)."""
    bed = {"tiny": TINY_BED, "paper": BedSpec(), "paper-reading": BedSpec.paper_reading()}[scene.dem["bed"]]
    kw = dict(design_name=scene.design, drive=scene.drag, stroke_m=scene.stroke_mm * 1e-3,
              speed_m_s=scene.speed_mm_s * 1e-3, hinge=scene.dem["hinge"], vtk_every_m=scene.vtk_every_mm * 1e-3,
              foot_top_depth_m=drag_depth_m(scene) - 0.5 * design(scene.design).h_m)
    if "theta_start_deg" in scene.dem:
        kw["theta_start_deg"] = scene.dem["theta_start_deg"]
    return FootScene(**kw), bed
