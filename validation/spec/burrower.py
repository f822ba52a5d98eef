"""The whole burrower in DEM (issue 22, items 2-4): both foot pairs in one bed, driven by the quasi-static
master, as data checked whole before anything runs (Kim et al. 2023, Sec. 2.2, 3.2, 4.3).

A BurrowerScene is one run: the design, the actuator's stroke and cycles at the paper's period, the foot
("folding": the passive hinge of in.foot's overdamped law; "locked-open" / "locked-closed": both pairs held at
theta_max / theta_min), the pairs' depth, the body length (hinge to hinge), the bed and the master's settings.
``deck_vars`` gives liggghts_inputs/in.burrower its -var values (numbers only).

The derivation and the choices behind it: docs/burrower.md.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace

from rft_model.designs import DEM_BED, design
from rft_model.references import paper_period_s
from validation.spec.dem import PACKING_ESTIMATE, BedSpec, _check, _check_int

FOOTS = ("folding", "locked-open", "locked-closed")

#: The feet's centroid depth on the burrower: "Feet are then submerged in the granular media at 5 cm depth"
#: (Sec. 3.2; rft_model.designs FootDesign.depth_m carries the same figure with its source).
BURROWER_CENTROID_DEPTH_M = design("45-FJ").depth_m

#: The body length, hinge to hinge at full contraction.  THE PAPER STATES NONE: its text says only that "the
#: linear actuator ... not only generates the reciprocating motion, but also forms the body" (Sec. 2.2) and
#: shows the prototype in Fig. 5 without a dimension in the text.  So it is a choice of this project, per run
#: (BurrowerScene.body_length_m; default_body_length_m): long enough that, while the robot's net advance per
#: cycle stays below RT_BOUND_FOR_SPACING of the stroke, the rear pair (with its zone of influence) never
#: reaches grains the front pair has moved.  Each run measures whether it did (run.burrower: rear_in_front_track).
RT_BOUND_FOR_SPACING = 0.6
#: How far a pair's disturbance reaches into the bed around the volume it sweeps, in plate heights (choice of
#: this project: a buried plate's passive failure zone reaches about one to two plate heights beyond it; the
#: clearances below are stated against it).
INFLUENCE_HEIGHTS = 2.0
#: Clearances of the paper-scale bed from the pairs' swept volume, in plate heights: the floor below the feet's
#: bottom edges, the side walls beyond the open tips, the end walls beyond the excursions (choice of this
#: project: INFLUENCE_HEIGHTS, so that no wall lies inside a pair's zone of influence; issue 21's domain study
#: is what would confirm or move it).
CLEARANCE_HEIGHTS = INFLUENCE_HEIGHTS


@dataclass(frozen=True)
class BurrowerScene:
    """One DEM burrower run (in.burrower + validation.run.burrower).  SI units."""

    design_name: str = "45-FJ"
    stroke_m: float = 0.030
    n_cycles: int = 6
    foot: str = "folding"
    period_s: float | None = None             # None: the paper's period at this stroke (Sec. 4.3)
    centroid_depth_m: float = BURROWER_CENTROID_DEPTH_M
    body_length_m: float | None = None        # None: default_body_length_m
    fold: str = "closed"
    fold_clearance_m: float = 0.5e-3          # as FootScene's: room between the fold wall and the hinge
    gap_m: float | None = None                # None: the design's joint margin g (Sec. 2.1)
    hinge_damping_Nms: float = 1e-3           # in.foot's overdamped law (choice of this project)
    omega_cap_rad_s: float = 5.0
    steps_per_exchange: int = 10              # DEM steps per master exchange
    split_width_rel: float = 1e-4             # the master's regularisation (validation.run.quasi_static)
    rail_friction_N: float = 0.0              # the paper gives none
    settle_time_s: float = 0.05
    #: the run's checkpoint schedule (part of its identity): each half-stroke is cut into this many legs of
    #: equal exchanges, and at every leg's end but the run's last EVERY run writes its restart and goes on in a
    #: new LIGGGHTS process from it (a restart is not bitwise: docs/burrower.md)
    checkpoints_per_half_stroke: int = 1

    @property
    def foot_design(self):
        return design(self.design_name)

    @property
    def gap(self) -> float:
        return self.foot_design.g_m if self.gap_m is None else float(self.gap_m)

    @property
    def period(self) -> float:
        return paper_period_s(round(self.stroke_m * 1e3, 6)) if self.period_s is None else float(self.period_s)

    @property
    def drive_speed_m_s(self) -> float:
        """The actuator's extension rate: a triangle 0 -> stroke -> 0 over one period (Sec. 2.2)."""
        return 2.0 * self.stroke_m / self.period

    @property
    def theta_start_deg(self) -> float:
        f = self.foot_design
        return f.theta_max_deg if self.foot == "locked-open" else f.theta_min_deg

    @property
    def locked(self) -> bool:
        return self.foot != "folding"

    @property
    def half_span_m(self) -> float:
        """|y| of an open tip's outer face at theta_max."""
        f = self.foot_design
        return 0.5 * f.w_c_m + self.gap + f.l_m * math.sin(f.theta_max_rad) + f.t_m

    def reach_m(self) -> tuple[float, float]:
        """(back, forward) travel a pair may make from its start: back one stroke (the first anchoring
        half-stroke, R_T >= 0), forward the net advance at RT_BOUND_FOR_SPACING plus a stroke."""
        return self.stroke_m, RT_BOUND_FOR_SPACING * self.n_cycles * self.stroke_m + self.stroke_m

    def default_body_length_m(self) -> float:
        """The rear pair's hinge stays a zone of influence behind the tail of the front pair's track: the
        rear's forward reach plus the front's backward reach, a foot length and INFLUENCE_HEIGHTS plate heights."""
        back, fwd = self.reach_m()
        f = self.foot_design
        return round(fwd - self.stroke_m + back + f.l_m + INFLUENCE_HEIGHTS * f.h_m, 6)

    @property
    def body_length(self) -> float:
        return self.default_body_length_m() if self.body_length_m is None else float(self.body_length_m)

    def hinge_starts_m(self, bed: BedSpec) -> tuple[float, float]:
        """(x_front, x_rear) at the start: the rear's back reach and its foot a clearance from the x = 0 wall."""
        back, _ = self.reach_m()
        clearance = self._end_clearance_m(bed)
        x_rear = clearance + self.foot_design.l_m + back
        return round(x_rear + self.body_length, 9), round(x_rear, 9)

    def _end_clearance_m(self, bed: BedSpec) -> float:
        return max(3 * bed.grain_d_m, min(CLEARANCE_HEIGHTS * self.foot_design.h_m, 0.1 * bed.box_x_m))

    def exchanges_per_half(self, dt_s: float) -> int:
        """The master's exchanges per half-stroke at the time step dt_s (steps_per_exchange steps each)."""
        return max(1, round(self.stroke_m / (self.drive_speed_m_s * self.steps_per_exchange * dt_s)))

    def checkpoint_schedule(self, dt_s: float) -> list[int]:
        """The exchanges (counted over the run, from 1) at which every run checkpoints and restarts: the end
        of each of a half-stroke's checkpoints_per_half_stroke legs, the run's own end excluded."""
        n_half, m = self.exchanges_per_half(dt_s), self.checkpoints_per_half_stroke
        return [h * n_half + j * n_half // m for h in range(2 * self.n_cycles) for j in range(1, m + 1)][:-1]

    def foot_top_depth_m(self) -> float:
        return self.centroid_depth_m - 0.5 * self.foot_design.h_m

    def validate(self, bed: BedSpec) -> "BurrowerScene":
        f = self.foot_design                                   # ValueError for an unknown design
        if self.foot not in FOOTS:
            raise ValueError(f"foot must be one of {', '.join(FOOTS)}, got {self.foot!r}")
        if self.fold not in ("open-slot", "closed"):
            raise ValueError(f"fold must be open-slot or closed, got {self.fold!r}")
        bed.validate()
        _check("stroke_m", self.stroke_m, 1e-3, 0.2, unit=" m")
        _check_int("n_cycles", self.n_cycles, 1, 20)
        if self.period_s is not None:
            _check("period_s", self.period_s, 0.05, 100.0, unit=" s")
        else:
            try:
                self.period
            except KeyError as exc:
                raise ValueError(f"period_s must be given for a stroke the paper did not run ({exc.args[0]})") from None
        _check("centroid_depth_m", self.centroid_depth_m, 0.5 * f.h_m, 0.5, unit=" m")
        _check("gap_m", self.gap, 0.0, 0.02, unit=" m")
        if self.fold == "closed":
            _check("fold_clearance_m", self.fold_clearance_m, 1e-4, bed.d_min_m, hi_open=True,
                   unit=" m (below the finest grain diameter)")
            _check("gap_m", self.gap, self.fold_clearance_m + 0.2e-3, 0.02, unit=" m (a closed fold needs a wall)")
        _check("hinge_damping_Nms", self.hinge_damping_Nms, 1e-6, 1.0, unit=" N m s")
        _check("omega_cap_rad_s", self.omega_cap_rad_s, 0.01, 100.0, unit=" rad/s")
        _check_int("steps_per_exchange", self.steps_per_exchange, 1, 1000)
        _check("split_width_rel", self.split_width_rel, 0.0, 1.0)
        _check("rail_friction_N", self.rail_friction_N, 0.0, 100.0, unit=" N")
        _check("settle_time_s", self.settle_time_s, 0.0, 2.0, unit=" s")
        n_half, m = self.exchanges_per_half(bed.dt_s), self.checkpoints_per_half_stroke
        if isinstance(m, bool) or not isinstance(m, int) or not 1 <= m <= n_half:
            raise ValueError(f"checkpoints_per_half_stroke must be a whole number in [1, {n_half}] (the exchanges "
                             f"of a half-stroke), got {m!r}")
        _check("body_length_m", self.body_length, f.l_m + 2 * bed.grain_d_m, 1.0,
               unit=" m (the rear foot must clear the front one by two grains)")
        depth = bed.estimated_depth_m()
        if self.foot_top_depth_m() + f.h_m + bed.grain_d_m > depth:
            raise ValueError(f"the bed ({bed.n_spheres} spheres, about {depth * 1e3:.0f} mm deep) must reach a grain "
                             f"below the feet's bottom edges at {(self.foot_top_depth_m() + f.h_m) * 1e3:.0f} mm")
        if self.half_span_m + 3 * bed.grain_d_m > 0.5 * bed.box_y_m:
            raise ValueError(f"box_y_m must be at least {2 * (self.half_span_m + 3 * bed.grain_d_m):.4f} m for the "
                             f"feet open at theta_max, got {bed.box_y_m:g}")
        x_front, _ = self.hinge_starts_m(bed)
        need = x_front + self.reach_m()[1] + self._end_clearance_m(bed)
        if need > bed.box_x_m + 1e-9:
            raise ValueError(f"box_x_m must be at least {need:.4f} m for this burrower's body and reach, "
                             f"got {bed.box_x_m:g}")
        return self

    def deck_vars(self, bed: BedSpec, foot_top_z_m: float) -> dict:
        """The -var values of in.burrower (numbers only)."""
        f = self.foot_design
        x_front, x_rear = self.hinge_starts_m(bed)
        return {
            "grain_d": bed.grain_d_m, "grain_d_min": bed.d_min_m, "density": bed.density_kg_m3,
            "youngs": bed.youngs_Pa, "poisson": bed.poisson, "restitution": bed.restitution,
            "friction": bed.friction, "friction_foot": bed.friction_foot, "rolling": bed.rolling_friction,
            "dt_fraction": bed.dt_fraction, "dt_fraction_max": DEM_BED.max_time_step_fraction_of_rayleigh,
            "box_x": bed.box_x_m, "box_y": bed.box_y_m, "l": f.l_m, "h": f.h_m, "t": f.t_m, "w_c": f.w_c_m,
            "gap": self.gap, "fold": int(self.fold == "closed"), "fold_clearance": self.fold_clearance_m,
            "foot_top_z": foot_top_z_m, "theta_start_deg": self.theta_start_deg, "x_front": x_front,
            "x_rear": x_rear, "settle_time": self.settle_time_s, "steps_per_exchange": int(self.steps_per_exchange),
        }

    def fold_walls_m(self) -> list:
        """The closed fold's walls in the intruder's frame (as FootScene.fold_walls_m)."""
        if self.fold != "closed":
            return []
        f = self.foot_design
        y0, y1 = 0.5 * f.w_c_m, 0.5 * f.w_c_m + self.gap - self.fold_clearance_m
        return [((-f.t_m, y0, -f.h_m), (0.0, y1, 0.0)), ((-f.t_m, -y1, -f.h_m), (0.0, -y0, 0.0))]

    def as_dict(self) -> dict:
        out = asdict(self)
        out.update(period_s=self.period, body_length_m=self.body_length, gap_m=self.gap,
                   theta_start_deg=self.theta_start_deg)
        return out


def burrower_bed(scene: BurrowerScene, grain_d_m: float, **changes) -> BedSpec:
    """The bed of a burrower run: deep enough for the floor to lie CLEARANCE_HEIGHTS plate heights below the
    feet's bottom edges, as wide as the open feet plus that clearance each side, as long as the body, the
    reach and the end clearances (at least three grains everywhere); the paper DEM's grains and materials
    (Sec. 3.3.2) at grain_d_m, the time step at the decks' limit."""
    f = scene.foot_design
    clear = max(3 * grain_d_m, CLEARANCE_HEIGHTS * f.h_m)
    depth = scene.foot_top_depth_m() + f.h_m + clear
    up = lambda x, digits: math.ceil(x * 10 ** digits - 1e-6) / 10 ** digits   # noqa: E731 (rounded up: never less room)
    box_y = up(2 * (scene.half_span_m + clear), 4)
    back, fwd = scene.reach_m()
    box_x = up(clear + f.l_m + back + scene.body_length + fwd + clear, 4)
    n = math.ceil(depth * box_x * box_y * PACKING_ESTIMATE / (math.pi / 6 * grain_d_m ** 3) / 100) * 100
    box_z = max(depth + 0.03, n * math.pi / 6 * grain_d_m ** 3 / (0.20 * box_x * box_y))
    changes.setdefault("dt_fraction", DEM_BED.max_time_step_fraction_of_rayleigh)
    return replace(BedSpec(grain_d_m=grain_d_m), n_spheres=n, box_x_m=box_x, box_y_m=box_y, box_z_m=up(box_z, 3),
                   **changes)


#: The tiny burrower of the tests: 5 mm grains in a 12 x 9 cm box about 3.7 cm deep (3,500 spheres),
#: the feet's centroid 1.5 cm down (top edges 5 mm below the surface), a 45 mm body, 2 mm strokes at the
#: 30 mm run's drive speed (twice its stroke per period).  Choice of this project: small enough for a test (some
#: 4,600 DEM steps a cycle), both pairs buried; the rear runs in the front's wake from the start.
TINY_BURROWER_BED = BedSpec(grain_d_m=0.005, n_spheres=3500, box_x_m=0.12, box_y_m=0.09, box_z_m=0.11,
                            dt_fraction=0.2)
TINY_BURROWER = BurrowerScene(stroke_m=0.002, n_cycles=1, period_s=paper_period_s(30.0) * 2 / 30, centroid_depth_m=0.015,
                              body_length_m=0.045, steps_per_exchange=10, settle_time_s=0.01)
