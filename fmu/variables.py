"""The FMU's one variable table (every parameter, input and output with its unit, bounds and source) and the
constants of the model, from rft_model: the source the model descriptions, headers and docs are generated from."""
from __future__ import annotations

import datetime
import json
import math
import os
import subprocess
import tomllib
from dataclasses import dataclass
from pathlib import Path

from rft_model import dem_law as DL
from rft_model import designs as D
from rft_model import locomotion as L
from rft_model.references import value

ROOT = Path(__file__).resolve().parents[1]


MODEL_NAME = "OrigamiBurrower"


DEFAULT_DESIGN = "45-FJ"


#: The paper's burrower run (Sec. 4.3, Table 1): 45-FJ, 100 mm stroke, its period and cycles (rft_model.references).
PAPER_STROKE_M = 0.100


PAPER_PERIOD_S = value("period_45FJ_100mm_s")


PAPER_CYCLES = int(value("cycles_45FJ_100mm"))


SAMPLES_PER_PERIOD = 100


SOURCES = ["burrower.c", "cosim.c", "model.c"]


HEADERS = ["burrower.h", "cosim.h", "model.h", "model_vars.h", "rft_constants.h"]


DESIGN_NAMES = list(D.DESIGNS)


#: The DesignPreset item that selects the design parameters themselves (the default): then no start value
#: is contradicted by a preset, and an importer that writes every start value gets what it wrote.
PARAMETERS_ITEM = "parameters"


#: Bounds (closed, as FMI's min/max are: every declared bound is an accepted value).  The smallest length,
#: zeta and theta_max: 1 nm, 1e-9, 1e-9 rad (below them nothing physical is left; depth 0 gives no force).
MIN_POSITIVE = 1e-9


#: The largest foot angle: 89.9 deg (the documented hard case; at pi/2 the normal speed of Eq. 4-5 is 1 and
#: atanh's argument reaches its domain's edge).
THETA_LIMIT_RAD = math.radians(89.9)


DRIVE_MODES = [("internal", "the FMU drives the actuator itself (stroke_m, period_s, waveform)"),
               ("external", "the actuator extension is the input actuator_extension_m")]


WAVEFORMS = [("triangle", "constant-speed extension and contraction: the paper's switched DC actuator, Sec. 2.2"),
             ("sine", "extension(t) = stroke (1 - cos(2 pi t / period)) / 2")]


#: The newest glibc symbol version the Linux binaries need, measured with `objdump -T` on the built library
#: (gcc 12 on Debian 12, glibc 2.36): memcpy is GLIBC_2.14; exp and log, which have new versions since glibc
#: 2.29, are bound to their GLIBC_2.2.5 versions in burrower.c; everything else is GLIBC_2.2.5, the x86_64
#: baseline.  tests/test_fmu_binaries.py measures it again on every build.
GLIBC_FLOOR = "2.14"


GLIBC_FLOOR_SYMBOLS = ("memcpy",)


#: The oldest glibc the Linux binaries are promised to load on (CentOS 7, RHEL 7): no symbol version above it
GLIBC_PROMISED = "2.17"


COUPLING_MODES = [("quasi_static", "no inertia: the exact split of the actuator travel (the default; rft_model.locomotion)"),
                  ("dynamic", "each pair a body of mass pair_mass_kg, the actuator a stiff PD element tracking the "
                   "commanded extension; force in, motion out, for coupling (one semi-implicit Euler step per substep)")]


#: Defaults of the dynamic mode (choices of this project; the paper gives no masses): a pair, with its half
#: of the actuator and body, 0.1 kg; an actuator stiffness that leaves 0.05 mm of lost travel at 5 N (about
#: the open pair's anchoring force, docs/references.md) and a damping ratio of about 0.5, where the scheme's
#: stable step h omega < 2 (sqrt(1 + zeta^2) - zeta) is 1.24 / omega.
DYN_PAIR_MASS_KG = 0.1


DYN_STIFFNESS_N_PER_M = 1e5


DYN_DAMPING_N_S_PER_M = 70.0


#: LogCategories (the model descriptions and the C header's LOG_CATEGORY_NAMES come from here)
LOG_CATEGORIES = [("logEvents", "what the FMU did: the design and drive in use at initialisation"),
                  ("logStatusWarning", "a call that succeeded but did something the caller may not expect "
                   "(an input or a design parameter set that the current mode ignores)"),
                  ("logStatusError", "a call that was refused, with the variable or argument and what is allowed")]


FORCE_LAWS = [("paper", "the paper's RFT law (Eq. 2-5) with the optional mobilisation_length_m (the default)"),
              ("dem_calibrated", "the DEM-calibrated law (rft_model.dem_law): steady c0 + c1 sin(theta) per side and a "
               "mobilisation length d(s_prev) per side, from the dem_* parameters; quasi-static mode only")]


#: The DEM-calibrated law's ten constants as FMU parameters: (name, unit, key of the calibration's
#: "parameters", index, description).  Their start values come from the archived calibration
#: (rft_model/calibration/dem_calibrated.json) when it exists: one source, nothing typed here.
#: Bounds (min, max): closed, so c0 > 0 and lambda > 0 (and c0 + c1 > 0) are checked at initialisation, which
#: refuses a 0 there with one logged line (an FMU generated without a calibration has the start value 0).
DEM_FORCE_BOUNDS_N = (-1e6, 1e6)


DEM_LENGTH_BOUNDS_M = (0.0, 10.0)


DEM_PARAMETERS = [
    ("dem_anchor_c0_N", "N", "anchor_N", 0, "DEM law, anchoring: c0 of R = c0 + c1 sin(theta) (> 0)", (0.0, 1e6)),
    ("dem_anchor_c1_N", "N", "anchor_N", 1, "DEM law, anchoring: c1 of R = c0 + c1 sin(theta) (c0 + c1 > 0)",
     DEM_FORCE_BOUNDS_N),
    ("dem_penetrate_c0_N", "N", "penetrate_N", 0, "DEM law, penetrating: c0 of R = c0 + c1 sin(theta) (> 0)",
     (0.0, 1e6)),
    ("dem_penetrate_c1_N", "N", "penetrate_N", 1, "DEM law, penetrating: c1 (c0 + c1 > 0)", DEM_FORCE_BOUNDS_N),
    ("dem_anchor_d0_m", "m", "anchor_mobilisation_m", 0, "DEM law, after a reversal into anchoring: mobilisation "
     "length d_0 of d(s_prev) = d_0 + (d_inf - d_0) (1 - exp(-s_prev / lambda)) (>= 0; 0 with d_inf 0: no ramp)",
     DEM_LENGTH_BOUNDS_M),
    ("dem_anchor_d_inf_m", "m", "anchor_mobilisation_m", 1, "DEM law, anchoring: d_inf (>= 0)", DEM_LENGTH_BOUNDS_M),
    ("dem_anchor_lambda_m", "m", "anchor_mobilisation_m", 2, "DEM law, anchoring: lambda (> 0)", DEM_LENGTH_BOUNDS_M),
    ("dem_penetrate_d0_m", "m", "penetrate_mobilisation_m", 0, "DEM law, after a reversal into penetrating: d_0 (>= 0)",
     DEM_LENGTH_BOUNDS_M),
    ("dem_penetrate_d_inf_m", "m", "penetrate_mobilisation_m", 1, "DEM law, penetrating: d_inf (>= 0)",
     DEM_LENGTH_BOUNDS_M),
    ("dem_penetrate_lambda_m", "m", "penetrate_mobilisation_m", 2, "DEM law, penetrating: lambda (> 0)",
     DEM_LENGTH_BOUNDS_M),
]


def dem_calibration(path: Path | None = None) -> dict | None:
    """The archived calibration's central parameters and digest, or None when it is not there (a fresh
    machine: the FMU still builds; the law then needs its ten parameters set explicitly)."""
    path = Path(path or DL.CALIBRATION_FILE)
    if not path.exists():
        return None
    cal = json.loads(path.read_text())
    return {"parameters": cal["parameters"], "archive_digest": cal.get("archive_digest", "")}


ENUMS = {
    "DesignPreset": [(n, f"the paper's design {n} (Sec. 3.1) from rft_model.designs; the design parameters are "
                         "not used") for n in DESIGN_NAMES]
                    + [(PARAMETERS_ITEM, "the design parameters as set (theta_max_rad .. C4_per_m); their start "
                        "values are the 45-FJ design's")],
    "DriveMode": DRIVE_MODES,
    "Waveform": WAVEFORMS,
    "CouplingMode": COUPLING_MODES,
    "ForceLaw": FORCE_LAWS,
}


#: The mode switches (Enumeration variable, its type), each also an Integer named <switch>_int: 0 follows
#: the Enumeration, 1..n select its item n (the same numbers as the Enumeration's values).
SWITCHES = [("design", "DesignPreset"), ("drive_mode", "DriveMode"), ("waveform", "Waveform"),
            ("coupling_mode", "CouplingMode"), ("force_law", "ForceLaw")]


INT_SUFFIX = "_int"


@dataclass
class Var:
    name: str
    type: str                # Real | Integer | Boolean | Enumeration
    causality: str           # parameter | input | output
    description: str
    unit: str = ""
    start: float | None = None
    min: float | None = None
    max: float | None = None
    declared: str = ""       # enumeration type
    display: str = ""        # display unit
    design_field: bool = False   # a design parameter (not used when design names one of the six designs)
    vr: int = 0

    @property
    def variability(self):
        if self.causality == "parameter":
            return "fixed"
        if self.causality == "independent":
            return "continuous"
        if self.type == "Real":
            return "continuous"
        return "discrete"


def _design_values(d: D.FootDesign) -> dict:
    """The values a preset gives to the design parameters (fields of the design table, plus the
    kinematics coefficients calibrated from them, informative unless use_fitted_coefficients)."""
    k = d.kinematics()
    O1, O2, O3 = k.O
    C1, C2, C3, C4 = k.C
    return {"theta_max_rad": d.theta_max_rad, "theta_min_rad": d.theta_min_rad, "l_m": d.l_m, "h_m": d.h_m,
            "w_c_m": d.w_c_m, "depth_m": d.depth_m, "zeta": d.medium.zeta,
            "opening_distance_m": d.opening_distance_m, "closing_distance_m": d.closing_distance_m,
            "O1_rad_per_m2": O1, "O2_rad_per_m": O2, "O3_rad": O3,
            "C1_rad": C1, "C2_per_m": C2, "C3_rad": C3, "C4_per_m": C4}


def variables() -> list[Var]:
    d0 = D.DESIGNS[DEFAULT_DESIGN]
    dv = _design_values(d0)
    src = D.SOURCES
    V = [
        Var("time", "Real", "independent", "Simulation time", "s"),
        Var("design", "Enumeration", "parameter", "Design: one of the paper's six (Sec. 3.1), whose table values "
            "are then used instead of the design parameters, or 'parameters' (default): the design parameters "
            "as set", start=len(DESIGN_NAMES) + 1, declared="DesignPreset"),
        Var("theta_max_rad", "Real", "parameter", f"Maximum (fully open) foot angle; {src['theta_max_rad']}",
            "rad", min=MIN_POSITIVE, max=THETA_LIMIT_RAD, display="deg", design_field=True),
        Var("theta_min_rad", "Real", "parameter", f"Minimum (closed) foot angle, <= theta_max_rad; "
            f"{src['theta_min_rad']}", "rad", min=0.0, max=THETA_LIMIT_RAD, display="deg", design_field=True),
        Var("l_m", "Real", "parameter", f"Foot plate length; {src['l_m']}", "m", min=MIN_POSITIVE, max=10.0,
            design_field=True),
        Var("h_m", "Real", "parameter", f"Foot plate height; {src['h_m']}", "m", min=MIN_POSITIVE, max=10.0,
            design_field=True),
        Var("w_c_m", "Real", "parameter", f"Central intruder width; {src['w_c_m']}", "m", min=0.0, max=10.0,
            design_field=True),
        Var("depth_m", "Real", "parameter", f"Depth of the feet below the surface; {src['depth_m']}; "
            "0 gives no resistance and is refused", "m", min=MIN_POSITIVE, max=100.0, design_field=True),
        Var("zeta", "Real", "parameter", f"RFT scaling factor of the medium (Li et al. 2013 generic coefficients "
            f"times zeta); {src['medium']}", "1", min=MIN_POSITIVE, max=10.0, design_field=True),
        Var("opening_distance_m", "Real", "parameter", f"Displacement to open fully (calibrates the opening "
            f"quadratic); {src['opening_distance_m']}", "m", min=MIN_POSITIVE, max=10.0, design_field=True),
        Var("closing_distance_m", "Real", "parameter", f"Displacement to close to within 1 deg of theta_min "
            f"(calibrates the closing exponential); {src['closing_distance_m']}", "m", min=MIN_POSITIVE, max=10.0,
            design_field=True),
        Var("use_fitted_coefficients", "Boolean", "parameter", "Use O1..O3, C1..C4 below instead of the "
            "calibration from the opening/closing distances (Sec. 3.3.1)", start=0),
        Var("O1_rad_per_m2", "Real", "parameter", "Opening law theta = O1 x^2 + O2 x + O3 (Sec. 3.3.1), O1",
            "rad/m2", design_field=True),
        Var("O2_rad_per_m", "Real", "parameter", "Opening law O2 (> 0 unless theta_max = theta_min)", "rad/m",
            min=0.0, design_field=True),
        Var("O3_rad", "Real", "parameter", "Opening law O3", "rad", design_field=True),
        Var("C1_rad", "Real", "parameter", "Closing law theta = C1 exp(C2 x) + C3 exp(C4 x) (Sec. 3.3.1), C1 >= 0",
            "rad", min=0.0, design_field=True),
        Var("C2_per_m", "Real", "parameter", "Closing law C2 <= 0", "1/m", max=0.0, design_field=True),
        Var("C3_rad", "Real", "parameter", "Closing law C3", "rad", design_field=True),
        Var("C4_per_m", "Real", "parameter", "Closing law C4 <= 0 (0: analytic inverse)", "1/m", max=0.0,
            design_field=True),
        Var("orientation", "Integer", "parameter", "+1: feet penetrate forward (+x); -1: both pairs turned round",
            start=1, min=-1, max=1),
        Var("mobilisation_length_m", "Real", "parameter", "Force-mobilisation length after a reversal "
            "(rft_model's mobilisation_m; 0 = off)", "m", start=0.0, min=0.0, max=10.0),
        Var("drive_mode", "Enumeration", "parameter", "internal: the FMU drives the actuator; external: the input "
            "actuator_extension_m does", start=1, declared="DriveMode"),
        Var("waveform", "Enumeration", "parameter", "Internal drive waveform: triangle (switched DC actuator, "
            "Sec. 2.2) or sine", start=1, declared="Waveform"),
        Var("stroke_m", "Real", "parameter", "Internal drive: stroke (max - min extension); Sec. 4.3 uses 30 and "
            "100 mm", "m", start=PAPER_STROKE_M, min=MIN_POSITIVE, max=10.0),
        Var("period_s", "Real", "parameter", "Internal drive: period of one extension + contraction cycle; "
            f"Sec. 4.3: {PAPER_PERIOD_S:g} s at 100 mm", "s", start=PAPER_PERIOD_S, min=1e-3, max=1e6),
        Var("front_force_external", "Boolean", "parameter", "Front pair resistance: false = internal RFT, "
            "true = the input front_force_input_N", start=0),
        Var("rear_force_external", "Boolean", "parameter", "Rear pair resistance: false = internal RFT, "
            "true = the input rear_force_input_N", start=0),
        Var("actuator_extension_m", "Real", "input", "External drive: actuator extension (0 at the start), "
            "held over each communication step", "m", start=0.0, min=-10.0, max=10.0),
        Var("front_force_input_N", "Real", "input", "External resistance magnitude of the front pair "
            "(front_force_external), direction-independent, held over each step; |value| is used", "N", start=0.0),
        Var("rear_force_input_N", "Real", "input", "External resistance magnitude of the rear pair "
            "(rear_force_external), direction-independent, held over each step; |value| is used", "N", start=0.0),
        Var("x_front_m", "Real", "output", "Front pair position (0 at the start, +x forward)", "m"),
        Var("x_rear_m", "Real", "output", "Rear pair position", "m"),
        Var("x_body_m", "Real", "output", "Body position, (x_front + x_rear) / 2", "m"),
        Var("theta_front_rad", "Real", "output", "Front foot angle", "rad", display="deg"),
        Var("theta_rear_rad", "Real", "output", "Rear foot angle", "rad", display="deg"),
        Var("force_front_N", "Real", "output", "Front pair resistive force (magnitude)", "N"),
        Var("force_rear_N", "Real", "output", "Rear pair resistive force (magnitude)", "N"),
        Var("actuator_force_N", "Real", "output", "Actuator force (pushes both pairs, equal and opposite)", "N"),
        Var("extension_m", "Real", "output", "Actuator extension", "m"),
        Var("net_displacement_m", "Real", "output", "Cumulative net body displacement since the start", "m"),
        Var("translation_ratio", "Real", "output", "R_T of the last complete cycle (Eq. 1), 0 before the first",
            "1"),
        Var("cycle_count", "Integer", "output", "Complete cycles (start of extension to the next)"),
        Var("actuator_work_J", "Real", "output", "Cumulative actuator work against the medium", "J"),
        Var("cycle_work_J", "Real", "output", "Actuator work of the last complete cycle", "J"),
        Var("mean_power_W", "Real", "output", "Mean actuator power of the last complete cycle", "W"),
        # the dynamic coupling mode (appended: the value references above are unchanged)
        Var("coupling_mode", "Enumeration", "parameter", "quasi_static (default): no inertia, the exact stroke "
            "split; dynamic: pairs with mass, the actuator a PD element, for coupling (force in, motion out)",
            start=1, declared="CouplingMode"),
        Var("pair_mass_kg", "Real", "parameter", "Dynamic mode: mass of each pair (with its share of actuator "
            "and body); choice of this project, the paper gives none", "kg", start=DYN_PAIR_MASS_KG, min=1e-6,
            max=1e3),
        Var("actuator_stiffness_N_per_m", "Real", "parameter", "Dynamic mode: actuator stiffness k of "
            "F = k (e - (x_front - x_rear)) + c (de/dt - (v_front - v_rear))", "N/m", start=DYN_STIFFNESS_N_PER_M,
            min=1e-3, max=1e12),
        Var("actuator_damping_N_s_per_m", "Real", "parameter", "Dynamic mode: actuator damping c of the PD law",
            "N.s/m", start=DYN_DAMPING_N_S_PER_M, min=0.0, max=1e9),
        Var("substeps", "Integer", "parameter", "Dynamic mode: integration steps per communication step (1 for "
            "coupling: the velocity output is then the velocity over the step just taken)", start=1, min=1,
            max=1000000),
        Var("v_front_m_per_s", "Real", "output", "Dynamic mode: front pair velocity (over the last substep: "
            "x(t) = x(t - h) + h v(t)); 0 in the quasi-static mode", "m/s"),
        Var("v_rear_m_per_s", "Real", "output", "Dynamic mode: rear pair velocity; 0 in the quasi-static mode",
            "m/s"),
        Var("medium_force_front_N", "Real", "output", "Force of the medium on the front pair along +x over the last "
            "(sub)step, signed (RFT or the input)", "N"),
        Var("medium_force_rear_N", "Real", "output", "Force of the medium on the rear pair along +x, signed", "N"),
        Var("kinetic_energy_J", "Real", "output", "Dynamic mode: kinetic energy of the two pairs", "J"),
        Var("medium_work_J", "Real", "output", "Cumulative work absorbed by the media of both pairs (dynamic: "
            "-sum F_medium dx; quasi-static: actuator_work_J)", "J"),
        Var("lost_travel_m", "Real", "output", "Dynamic mode: commanded extension - (x_front - x_rear), the "
            "actuator's lost travel", "m"),
        Var("stable_step_s", "Real", "output", "Dynamic mode: the largest stable communication step, substeps x "
            "2 (sqrt(1 + zeta^2) - zeta) / omega with omega = sqrt(2 k / m), zeta = c / (2 sqrt(k m / 2)); "
            "0 in the quasi-static mode (no limit)", "s"),
        # the DEM-calibrated law and the optional effects (appended: the references above stay)
        Var("force_law", "Enumeration", "parameter", "Resistance law of the internal (non-external) pairs: paper "
            "(default, Eq. 2-5) or dem_calibrated (the dem_* constants below)", start=1, declared="ForceLaw"),
    ]
    cal = dem_calibration()
    for name, unit, key, i, desc, (lo, hi) in DEM_PARAMETERS:
        src = (f"; start value from the archived calibration (digest {cal['archive_digest'][:12]})" if cal else
               "; no calibration was archived when this FMU was generated (start 0): set it, or build the "
               "calibration (make dem-calibration) and regenerate")
        V.append(Var(name, "Real", "parameter", desc + src, unit, start=float(cal["parameters"][key][i]) if cal else 0.0,
                     min=lo, max=hi))
    V += [
        Var("compliance_n_per_m", "Real", "parameter", "Series compliance behind each pair (mounts, actuator), "
            "N/m; 0 = rigid (the paper's model); rft_model's compliance_n_per_m; quasi-static mode only", "N/m",
            start=0.0, min=0.0, max=1e9),
        Var("translation_ratio_paper_window", "Real", "output", "Mean R_T of the cycles from rest in the paper's "
            f"window (cycles 1..{L.PAPER_WINDOW_CYCLES}, Sec. 4.3): total body displacement over total stroke of "
            "the cycles completed so far, frozen after the window; 0 before the first", "1"),
    ]
    # the mode switches as Integers too (appended): FMI-Library-based importers drop Enumeration variables
    V += [Var(name + INT_SUFFIX, "Integer", "parameter", f"Integer form of {name}, for importers without "
              f"Enumeration variables: 0 (default) follows {name}; n > 0 selects item n instead: "
              f"{_items_text(ENUMS[declared])} ({name} must then be left at its start value or name the same item)", start=0, min=0,
              max=len(ENUMS[declared]))
          for name, declared in SWITCHES]
    for i, v in enumerate(V, start=1):
        v.vr = i
        if v.design_field:
            v.start = dv[v.name]
    return V


def _items_text(items) -> str:
    """'1 = triangle, 2 = sine': an enumeration's items by value."""
    return ", ".join(f"{i} = {n}" for i, (n, _) in enumerate(items, start=1))


#: FMI `quantity` of the variables of each unit (physical variables only)
QUANTITY = {"kg": "Mass", "N/m": "TranslationalSpringConstant", "N.s/m": "TranslationalDampingConstant",
            "m/s": "Velocity", "m": "Length", "rad": "Angle", "N": "Force", "J": "Energy", "W": "Power", "s": "Time",
            "rad/m": "AngularWavenumber", "rad/m2": "AngleCurvature", "1/m": "Wavenumber"}


def metadata() -> dict:
    """Model-description metadata: the project's version (pyproject.toml), the time of the commit the FMU
    is built from (SOURCE_DATE_EPOCH when set, for reproducible builds; else now), author, license."""
    version = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    when = None
    if os.environ.get("SOURCE_DATE_EPOCH"):
        when = datetime.datetime.fromtimestamp(int(os.environ["SOURCE_DATE_EPOCH"]), datetime.timezone.utc)
    else:
        try:
            out = subprocess.run(["git", "-C", str(ROOT), "log", "-1", "--format=%ct"], capture_output=True,
                                 text=True, check=True).stdout.strip()
            when = datetime.datetime.fromtimestamp(int(out), datetime.timezone.utc)
        except (OSError, subprocess.CalledProcessError, ValueError):
            when = datetime.datetime.now(datetime.timezone.utc)
    return {"version": version, "author": COPYRIGHT_HOLDER, "copyright": f"Copyright (c) {COPYRIGHT_YEAR} {COPYRIGHT_HOLDER}",
            "license": LICENSE_TEXT, "generationDateAndTime": when.strftime("%Y-%m-%dT%H:%M:%SZ")}


#: The project's licence (LICENSE at the repository's root, copied into every archive as LICENSE_FILE)
LICENSE_ID = "BSD-2-Clause"


COPYRIGHT_HOLDER = "The burrower validation suite authors"


COPYRIGHT_YEAR = 2026


LICENSE_FILE = "documentation/licenses/LICENSE.txt"


LICENSE_TEXT = f"{LICENSE_ID} (the 2-clause BSD licence; full text in {LICENSE_FILE})"


#: The coupling example's second component (fmu/src/signal/model.c behind the same cosim.c): a force that
#: varies in time, to drive one pair's force input.  Its default: 3 N +- 1.5 N over 4 s (about the RFT
#: forces of the 45-FJ pairs, 2-5 N, and a period unrelated to the paper's drive period).
SIGNAL_NAME = "ForceSignal"


SIGNAL_DESCRIPTION = ("A force that varies in time, force_N = offset_N + amplitude_N sin(2 pi (t - t0) / period_s), "
                      "the value at each communication point: the second component of the burrower's coupling "
                      "example (one pair's force input driven by it)")


SIGNAL_SOURCES = ["cosim.c", "model.c", "fmi2.c"]


#: ForceSignal's log categories: the names cosim.c knows, with what they mean for this model
SIGNAL_LOG_CATEGORIES = [("logEvents", "what the FMU did (ForceSignal logs no events)"),
                         ("logStatusWarning", "a call that succeeded with a warning"),
                         ("logStatusError", "a call that was refused, with the variable or argument and what is "
                          "allowed")]


def signal_variables() -> list[Var]:
    V = [Var("time", "Real", "independent", "Simulation time", "s"),
         Var("offset_N", "Real", "parameter", "Mean force", "N", start=3.0, min=-1e6, max=1e6),
         Var("amplitude_N", "Real", "parameter", "Amplitude of the sine", "N", start=1.5, min=-1e6, max=1e6),
         Var("period_s", "Real", "parameter", "Period of the sine", "s", start=4.0, min=1e-3, max=1e6),
         Var("force_N", "Real", "output", "The force at the communication point", "N")]
    for i, v in enumerate(V, start=1):
        v.vr = i
    return V


UNITS = {  # name -> (SI base unit exponents, display units {name: factor})
    "m": ({"m": 1}, {"mm": 1000.0}), "rad": ({"rad": 1}, {"deg": 180.0 / math.pi}), "N": ({"kg": 1, "m": 1, "s": -2}, {}),
    "J": ({"kg": 1, "m": 2, "s": -2}, {}), "W": ({"kg": 1, "m": 2, "s": -3}, {}), "s": ({"s": 1}, {}),
    "1": ({}, {}), "kg": ({"kg": 1}, {}), "N/m": ({"kg": 1, "s": -2}, {}), "N.s/m": ({"kg": 1, "s": -1}, {}),
    "m/s": ({"m": 1, "s": -1}, {}), "rad/m": ({"rad": 1, "m": -1}, {}), "rad/m2": ({"rad": 1, "m": -2}, {}), "1/m": ({"m": -1}, {}),
}


def dyn_stable_step_s(k=DYN_STIFFNESS_N_PER_M, m=DYN_PAIR_MASS_KG, c=DYN_DAMPING_N_S_PER_M) -> float:
    """The dynamic mode's stable step (the C core's bur_dyn_stable_step, for the documentation page)."""
    omega = math.sqrt(2.0 * k / m)
    zeta = c / (2.0 * math.sqrt(k * m / 2.0))
    return 2.0 * (math.sqrt(1.0 + zeta * zeta) - zeta) / omega
