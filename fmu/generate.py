"""Generate the FMU's model descriptions (FMI 2.0 and 3.0), its C header and its documentation page.

ONE variable table (VARIABLES below) feeds both model descriptions, the C header (value references,
bounds, start values, the design presets) and the variable table of documentation/index.html, so the two
FMI versions cannot drift.  Design defaults and presets are read from rft_model.designs (the one table
of foot designs); the physical constants of the C core (Treers 2021, Li 2013, Gauss-Legendre nodes,
split tolerances) are read from rft_model, so no number is copied by hand.

    python -m fmu.generate OUTDIR     # writes OUTDIR/{fmi2,fmi3}/modelDescription.xml, OUTDIR/include/*.h, ...
"""
from __future__ import annotations

import datetime
import hashlib
import html
import json
import math
import os
import re
import subprocess
import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from rft_model import dem_law as DL
from rft_model import designs as D
from rft_model import kinematics as K
from rft_model import locomotion as L
from rft_model import media as M
from rft_model.references import value

from . import make_golden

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
        # the DEM-calibrated law and the optional effects of issue 10 (appended: the references above stay)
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


def _fmt_start(v: Var) -> str:
    if v.type == "Boolean":
        return "true" if v.start else "false"
    if v.type in ("Integer", "Enumeration"):
        return str(int(v.start))
    return repr(float(v.start))


def _guid(V) -> str:
    """A hash of everything the binary depends on: the variable table and the design presets."""
    presets = [_design_values(D.DESIGNS[n]) for n in DESIGN_NAMES]
    h = hashlib.md5(repr(([vars(v) for v in V], presets, UNITS)).encode()).hexdigest()
    return "{%s-%s-%s-%s-%s}" % (h[:8], h[8:12], h[12:16], h[16:20], h[20:])


def _attrs(**kw) -> str:
    return "".join(f" {k}={quoteattr(str(v))}" for k, v in kw.items() if v is not None and v != "")


def _units_xml(ind, V=None) -> str:
    """UnitDefinitions: every unit of UNITS, or, given the variables V, the units they use."""
    used = None if V is None else {v.unit for v in V if v.unit}
    out = [f"{ind}<UnitDefinitions>"]
    for u, (base, disp) in UNITS.items():
        if used is not None and u not in used:
            continue
        out.append(f"{ind}  <Unit name={quoteattr(u)}>")
        out.append(f"{ind}    <BaseUnit{_attrs(**{k: v for k, v in base.items()})}/>")
        for dn, f in disp.items():
            out.append(f"{ind}    <DisplayUnit name={quoteattr(dn)} factor={quoteattr(repr(f))}/>")
        out.append(f"{ind}  </Unit>")
    out.append(f"{ind}</UnitDefinitions>")
    return "\n".join(out)


def _log_categories_xml(categories=None) -> str:
    return "\n".join(["  <LogCategories>"] + [f"    <Category{_attrs(name=n, description=d)}/>"
                                               for n, d in categories or LOG_CATEGORIES] + ["  </LogCategories>"])


def _bounds(v: Var):
    return (repr(float(v.min)) if v.min is not None else None, repr(float(v.max)) if v.max is not None else None)


BURROWER_DESCRIPTION = ("Quasi-static two-pair burrower with passive origami feet (Kim et al. 2023, RFT, exact "
                        "stroke split)")


def fmi2_xml(V, guid, name: str = MODEL_NAME, description: str = BURROWER_DESCRIPTION, enums: dict | None = None,
             sources: list | None = None, stop_s: float = PAPER_CYCLES * PAPER_PERIOD_S,
             step_s: float = PAPER_PERIOD_S / SAMPLES_PER_PERIOD, log_categories=None) -> str:
    """FMI 2.0 modelDescription.xml.  The independent variable (time) is not declared: it is optional in FMI
    2.0, and the FMI Library (libcosim, ecos) refuses its declaration without a start value."""
    enums = ENUMS if enums is None else enums
    V = [v for v in V if v.causality != "independent"]
    sources = SOURCES + ["fmi2.c"] if sources is None else sources
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             f'<fmiModelDescription fmiVersion="2.0" modelName="{name}" guid="{guid}"'
             f' description={quoteattr(description)} generationTool="fmu/generate.py" variableNamingConvention="flat"'
             f' numberOfEventIndicators="0"{_attrs(**metadata())}>',
             f'  <CoSimulation modelIdentifier="{name}" canHandleVariableCommunicationStepSize="true"'
             ' canGetAndSetFMUstate="true" canSerializeFMUstate="true" canNotUseMemoryManagementFunctions="true"'
             ' canInterpolateInputs="false" maxOutputDerivativeOrder="0">',
             '    <SourceFiles>'] + [f'      <File name="{s}"/>' for s in sources] + [
             '    </SourceFiles>', '  </CoSimulation>', _units_xml("  ", V)]
    if enums:
        lines.append('  <TypeDefinitions>')
    for tname, items in enums.items():
        lines.append(f'    <SimpleType name="{tname}">')
        lines.append('      <Enumeration>')
        for i, (n, desc) in enumerate(items, start=1):
            lines.append(f'        <Item{_attrs(name=n, value=i, description=desc)}/>')
        lines += ['      </Enumeration>', '    </SimpleType>']
    lines += (['  </TypeDefinitions>'] if enums else []) + [
        _log_categories_xml(log_categories), f'  <DefaultExperiment startTime="0" stopTime="{stop_s!r}" stepSize="{step_s!r}"/>',
        '  <ModelVariables>']
    for v in V:
        lines.append(f'    <!-- {v.vr} -->')
        initial = "exact" if v.causality == "parameter" else None
        lines.append(f'    <ScalarVariable{_attrs(name=v.name, valueReference=v.vr, description=v.description, causality=v.causality, variability=v.variability, initial=initial)}>')
        start = _fmt_start(v) if v.causality not in ("output", "independent") else None
        lo, hi = _bounds(v)
        if v.type == "Real":
            lines.append(f'      <Real{_attrs(quantity=QUANTITY.get(v.unit), unit=v.unit, displayUnit=v.display, min=lo, max=hi, start=start)}/>')
        elif v.type == "Integer":
            lines.append(f'      <Integer{_attrs(min=int(v.min) if v.min is not None else None, max=int(v.max) if v.max is not None else None, start=start)}/>')
        elif v.type == "Boolean":
            lines.append(f'      <Boolean{_attrs(start=start)}/>')
        else:
            lines.append(f'      <Enumeration{_attrs(declaredType=v.declared, start=start)}/>')
        lines.append('    </ScalarVariable>')
    lines += ['  </ModelVariables>', '  <ModelStructure>', '    <Outputs>']
    # FMI 2.0's index is the 1-based position in ModelVariables (not the value reference)
    outs = [i for i, v in enumerate(V, start=1) if v.causality == "output"]
    lines += [f'      <Unknown index="{i}" dependencies=""/>' for i in outs]
    lines += ['    </Outputs>', '    <InitialUnknowns>']
    lines += [f'      <Unknown index="{i}"/>' for i in outs]
    lines += ['    </InitialUnknowns>', '  </ModelStructure>', '</fmiModelDescription>', '']
    return "\n".join(lines)


def fmi3_xml(V, guid) -> str:
    T3 = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "Enumeration": "Enumeration"}
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             f'<fmiModelDescription fmiVersion="3.0" modelName="{MODEL_NAME}" instantiationToken="{guid}"'
             ' description="Quasi-static two-pair burrower with passive origami feet (Kim et al. 2023, RFT, exact'
             ' stroke split)" generationTool="fmu/generate.py" variableNamingConvention="flat"'
             f'{_attrs(**metadata())}>',
             f'  <CoSimulation modelIdentifier="{MODEL_NAME}" canHandleVariableCommunicationStepSize="true"'
             ' canGetAndSetFMUState="true" canSerializeFMUState="true" providesIntermediateUpdate="false"'
             ' canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false"/>',
             _units_xml("  "), '  <TypeDefinitions>']
    for tname, items in ENUMS.items():
        lines.append(f'    <EnumerationType name="{tname}">')
        for i, (n, desc) in enumerate(items, start=1):
            lines.append(f'      <Item{_attrs(name=n, value=i, description=desc)}/>')
        lines.append('    </EnumerationType>')
    lines += ['  </TypeDefinitions>', _log_categories_xml(),
              f'  <DefaultExperiment startTime="0" stopTime="{PAPER_CYCLES * PAPER_PERIOD_S!r}"'
              f' stepSize="{PAPER_PERIOD_S / SAMPLES_PER_PERIOD!r}"/>', '  <ModelVariables>']
    for v in V:
        initial = "exact" if v.causality == "parameter" else None
        start = _fmt_start(v) if v.causality not in ("output", "independent") else None
        lo, hi = _bounds(v)
        extra = {}
        if v.type == "Real":
            extra = dict(quantity=QUANTITY.get(v.unit), unit=v.unit, displayUnit=v.display, min=lo, max=hi)
        elif v.type == "Integer":
            extra = dict(min=int(v.min) if v.min is not None else None, max=int(v.max) if v.max is not None else None)
        elif v.type == "Enumeration":
            extra = dict(declaredType=v.declared)
        lines.append(f'    <{T3[v.type]}{_attrs(name=v.name, valueReference=v.vr, description=v.description, causality=v.causality, variability=v.variability, initial=initial, **extra, start=start)}/>')
    lines += ['  </ModelVariables>', '  <ModelStructure>']
    outs = [v for v in V if v.causality == "output"]
    lines += [f'    <Output valueReference="{v.vr}" dependencies=""/>' for v in outs]
    lines += [f'    <InitialUnknown valueReference="{v.vr}"/>' for v in outs]
    lines += ['  </ModelStructure>', '</fmiModelDescription>', '']
    return "\n".join(lines)


def build_description_xml() -> str:
    files = "\n".join(f'      <SourceFile name="{s}"/>' for s in SOURCES + ["fmi3.c"])
    return ('<?xml version="1.0" encoding="UTF-8"?>\n<fmiBuildDescription fmiVersion="3.0">\n'
            f'  <BuildConfiguration modelIdentifier="{MODEL_NAME}">\n    <SourceFileSet language="C99">\n{files}\n'
            '      <IncludeDirectory name="."/>\n    </SourceFileSet>\n'
            '    <Library name="m" external="true" description="C math library (libm)"/>\n'
            '  </BuildConfiguration>\n</fmiBuildDescription>\n')


SSV_NS = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"


def parameter_set_ssv(V, design: str, prefix: str = "") -> str:
    """One of the paper's designs as an SSP 1.0 parameter set (.ssv): every design parameter (the Real ones
    of the variable table that are design fields) with that design's value.  Applied after any start
    values, with design = parameters (the default), it gives that design's physics; no preset is involved.
    prefix: "<component>." for fmpy.ssp's naming (a set bound at system level)."""
    dv = _design_values(D.DESIGNS[design])
    rows = [f'    <ssv:Parameter name={quoteattr(prefix + v.name)}><ssv:Real value="{dv[v.name]!r}"/></ssv:Parameter>'
            for v in V if v.design_field]
    return "\n".join(['<?xml version="1.0" encoding="UTF-8"?>',
                      f'<ssv:ParameterSet xmlns:ssv="{SSV_NS}" version="1.0" name={quoteattr(design)}>',
                      '  <ssv:Parameters>', *rows, '  </ssv:Parameters>', '</ssv:ParameterSet>', ''])


SSD_NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
          "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon"}
#: The SSP systems (fmu/build.py packs them): the RFT-only burrower with the six designs' parameter sets,
#: and the coupling example, the rear pair's force input driven by ForceSignal.
SSP_BURROWER = "OrigamiBurrower.ssp"
SSP_COUPLING = "OrigamiBurrower_coupling.ssp"
#: the coupling example's parameter set (bound on the burrower): the rear pair's resistance is the force input
COUPLING_SET = "coupling"
COUPLING_PARAMETERS = {"rear_force_external": True}
#: burrower outputs offered as SSP connectors
SSP_OUTPUTS = ("x_front_m", "x_rear_m", "x_body_m", "theta_front_rad", "theta_rear_rad", "force_front_N",
               "force_rear_N", "actuator_force_N", "extension_m", "translation_ratio", "cycle_count")


def parameter_values_ssv(name: str, values: dict) -> str:
    """An SSP 1.0 parameter set (.ssv) of plain values (float -> Real, bool -> Boolean)."""
    def entry(v):
        return f'<ssv:Boolean value="{"true" if v else "false"}"/>' if isinstance(v, bool) else f'<ssv:Real value="{float(v)!r}"/>'
    rows = [f'    <ssv:Parameter name={quoteattr(k)}>{entry(v)}</ssv:Parameter>' for k, v in values.items()]
    return "\n".join(['<?xml version="1.0" encoding="UTF-8"?>',
                      f'<ssv:ParameterSet xmlns:ssv="{SSV_NS}" version="1.0" name={quoteattr(name)}>',
                      '  <ssv:Parameters>', *rows, '  </ssv:Parameters>', '</ssv:ParameterSet>', ''])


def _ssd_metadata() -> str:
    m = metadata()
    return _attrs(author=m["author"], fileversion=m["version"], copyright=m["copyright"], license=m["license"],
                  generationTool="fmu/generate.py",
                  generationDateAndTime=m["generationDateAndTime"])


def ssd_xml(name: str, description: str, components: list, connections: list) -> str:
    """SystemStructure.ssd (SSP 1.0).  components: (name, source, [(connector, kind, type)], [.ssv in the
    archive]) with the parameter sets bound on the Component (their names unprefixed, as libcosim and ecos read
    them; the first is libcosim's default, ecos applies one by its name); connections: (start element, start
    connector, end element, end connector)."""
    out = ['<?xml version="1.0" encoding="UTF-8"?>',
           f'<ssd:SystemStructureDescription xmlns:ssd="{SSD_NS["ssd"]}" xmlns:ssc="{SSD_NS["ssc"]}" version="1.0"'
           f' name={quoteattr(name)}{_ssd_metadata()}>',
           f'  <ssd:System name="system" description={quoteattr(description)}>']
    out.append('    <ssd:Elements>')
    for cname, source, connectors, bindings in components:
        out.append(f'      <ssd:Component name={quoteattr(cname)} type="application/x-fmu-sharedlibrary"'
                   f' source={quoteattr(source)}>')
        out.append('        <ssd:Connectors>')
        for n, kind, typ in connectors:
            out.append(f'          <ssd:Connector name={quoteattr(n)} kind="{kind}"><ssc:{typ}/></ssd:Connector>')
        out.append('        </ssd:Connectors>')
        if bindings:
            out.append('        <ssd:ParameterBindings>')
            out += [f'          <ssd:ParameterBinding source={quoteattr(b)}/>' for b in bindings]
            out.append('        </ssd:ParameterBindings>')
        out.append('      </ssd:Component>')
    out.append('    </ssd:Elements>')
    if connections:
        out.append('    <ssd:Connections>')
        out += [f'      <ssd:Connection startElement="{a}" startConnector="{b}" endElement="{c}" endConnector="{d}"/>'
                for a, b, c, d in connections]
        out.append('    </ssd:Connections>')
    out += ['  </ssd:System>',
            f'  <ssd:DefaultExperiment startTime="0" stopTime="{PAPER_CYCLES * PAPER_PERIOD_S!r}"/>',
            '</ssd:SystemStructureDescription>', '']
    return "\n".join(out)


def burrower_connectors(extra=()) -> list:
    types = {"cycle_count": "Integer"}
    return [*extra, *((n, "output", types.get(n, "Real")) for n in SSP_OUTPUTS)]


#: The coupled burrower's structure (validation/hybrid.py), written beside the RFT-only system in
#: OrigamiBurrower.ssp (resources/coupled_system.md) and on the documentation page: which signals cross,
#: at what step.  The DEM side is not an FMU, so this is text, not an SSD connection.
COUPLED_SYSTEM = """# The coupled burrower: the structure of validation/hybrid.py

Components: `burrower` (this FMU, coupling_mode = dynamic, substeps = 1, front_force_external = true; the
rear pair internal RFT) and `dem` (one LIGGGHTS foot pair, validation/dem/hybrid_child.py, a child process
stepped through the library interface).  The master is the harness (fmpy).

Communication step H = n DEM steps (hybrid-test: n = 6 of the tiny bed's 53 us; H below the FMU's output
stable_step_s, validation/reference-data/hybrid/study.json measures the margin).  Each step, in order:

| # | from | signal | to | held over |
| --- | --- | --- | --- | --- |
| 1 | master | doStep(t, H), input front_force_input_N = F_k (N, signed, +x) | burrower | [t, t + H] |
| 2 | burrower | v_front_m_per_s = v_k+1 (the front pair's velocity over that step) | master | |
| 3 | master | the foot's x-velocity v_k+1 | dem | the same n DEM steps |
| 4 | dem | the grains' mean x-force on the foot over those steps, F_k+1 | master | next step |

Also read each step for the checks: x_front_m (= the DEM foot's displacement, to roundoff), v_rear_m_per_s,
actuator_force_N, medium_force_rear_N, kinetic_energy_J, medium_work_J, actuator_work_J, lost_travel_m.
Explicit and staggered: the burrower leads, the DEM force lags one step; nothing is iterated.
The rear pair never crosses: its RFT resistance is inside the burrower.
"""


#: The design sets in OrigamiBurrower.ssp's bindings: the default design first (libcosim applies the first)
SSP_DESIGN_ORDER = [DEFAULT_DESIGN] + [n for n in DESIGN_NAMES if n != DEFAULT_DESIGN]
#: The coupling example's documented fmpy behaviour (fmpy.ssp.simulate_ssp 0.3), measured by tests/test_fmu_ssp.py
FMPY_SSP_NOTE = ("fmpy's SSP runner (fmpy.ssp.simulate_ssp) does not apply the bindings: pass the set as parameter_set "
                 "with the names prefixed by the component (fmu.harness.fmpy_parameter_set does it); it feeds 0 N "
                 "(every connector's initial value) into rear_force_input_N in the first step, so the rear pair "
                 "gives way there (about 2 mm of travel) where libcosim and ecos, which pass the signal's initial "
                 "output, do not; and it steps while t < stop time with t summed step by step, so 48.8 s in steps "
                 "of 0.061 s takes 801 steps, not 800 (stop at 800 steps, or at 48.8 - 0.061 / 2 s)")


def write_ssp_files(out: Path, V):
    """The files of both SSPs besides the FMUs: OUT/ssp/<ssp name>/{SystemStructure.ssd, <design>.ssd,
    resources/*.ssv}."""
    base = out / "ssp" / SSP_BURROWER
    (base / "resources").mkdir(parents=True, exist_ok=True)
    for name in DESIGN_NAMES:
        (base / "resources" / f"{name}.ssv").write_text(parameter_set_ssv(V, name))
    (base / "resources" / "coupled_system.md").write_text(COUPLED_SYSTEM)
    component = ("burrower", f"resources/{MODEL_NAME}.fmu", burrower_connectors())
    (base / "SystemStructure.ssd").write_text(ssd_xml(
        MODEL_NAME, f"The RFT-only burrower (FMI 2.0) with the six designs' parameter sets bound on the component, "
        f"selectable by name ({', '.join(SSP_DESIGN_ORDER)}; {DEFAULT_DESIGN}, the first, is libcosim's default; "
        "ecos: init(parameter_set=name)); the variants <design>.ssd bind one set each",
        [(*component, [f"resources/{n}.ssv" for n in SSP_DESIGN_ORDER])], []))
    for name in DESIGN_NAMES:           # SSP variants: one system per design, for tools that apply every binding
        (base / f"{name}.ssd").write_text(ssd_xml(
            f"{MODEL_NAME}_{name}", f"The RFT-only burrower (FMI 2.0), design {name} (variant of SystemStructure.ssd)",
            [(*component, [f"resources/{name}.ssv"])], []))
    cpl = out / "ssp" / SSP_COUPLING
    (cpl / "resources").mkdir(parents=True, exist_ok=True)
    (cpl / "resources" / "coupling.ssv").write_text(parameter_values_ssv(COUPLING_SET, COUPLING_PARAMETERS))
    (cpl / "SystemStructure.ssd").write_text(ssd_xml(
        f"{MODEL_NAME}_coupling", "Coupling example: the rear pair's resistance is the force input "
        "rear_force_input_N, driven by the time-varying force of the component signal (ForceSignal); the "
        f"parameter set '{COUPLING_SET}' bound on the burrower (resources/coupling.ssv) switches the rear pair to the "
        "external force (libcosim applies it by itself, ecos with init(parameter_set='coupling')). " + FMPY_SSP_NOTE,
        [("signal", f"resources/{SIGNAL_NAME}.fmu", [("force_N", "output", "Real")], []),
         ("burrower", f"resources/{MODEL_NAME}.fmu", burrower_connectors([("rear_force_input_N", "input", "Real")]),
          ["resources/coupling.ssv"])],
        [("signal", "force_N", "burrower", "rear_force_input_N")]))


def _c(x: float) -> str:
    r = repr(float(x))
    if r in ("inf", "-inf"):
        return "INFINITY" if r == "inf" else "(-INFINITY)"
    return r


def _c_ident(name: str) -> str:
    """'30-noFJ' -> '30_NOFJ', 'StatusWarning' -> 'STATUS_WARNING'."""
    name = re.sub(r"(?<=[a-z])(?=[A-Z][a-z])", "_", name)
    return re.sub(r"[^A-Za-z0-9]+", "_", name).upper()


def model_vars_h(V, guid, name: str = MODEL_NAME, enums: dict | None = None, burrower: bool = True) -> str:
    """The C header of a model's variables (what cosim.c needs: VARS, N_VARS, MODEL_GUID, LOG_*), plus, for
    the burrower, its enumeration items and the design table rows."""
    enums = ENUMS if enums is None else enums
    T = {"Real": "VT_REAL", "Integer": "VT_INT", "Boolean": "VT_BOOL", "Enumeration": "VT_ENUM"}
    C = {"parameter": "VC_PARAMETER", "input": "VC_INPUT", "output": "VC_OUTPUT", "independent": "VC_INDEPENDENT"}
    n_items = {v.vr: len(enums[v.declared]) for v in V if v.type == "Enumeration"}
    out = ["/* GENERATED by fmu/generate.py from its variable table and rft_model.designs: do not edit. */",
           "#ifndef MODEL_VARS_H", "#define MODEL_VARS_H", "", "#include <math.h>", "",
           f'#define MODEL_IDENTIFIER_STR "{name}"', f'#define MODEL_GUID "{guid}"',
           f"#define N_VARS {len(V)}", "", "enum {"]
    out += [f"    VR_{v.name} = {v.vr}," for v in V]
    out += ["};", "", "/* enumeration items, 1-based as in the model description */"]
    prefix = {"DesignPreset": "DESIGN", "DriveMode": "DRIVE", "Waveform": "WAVEFORM", "CouplingMode": "COUPLING",
              "ForceLaw": "FORCE_LAW"}
    for tname, items in enums.items():
        out.append("enum { " + ", ".join(f"{prefix[tname]}_{_c_ident(n)} = {i}" for i, (n, _) in
                                       enumerate(items, start=1)) + " };")
    out += ["", "/* LogCategories, in the order of the model description; bit LOG_x of Cosim.log_mask enables LOG_x */",
            f"#define N_LOG_CATEGORIES {len(LOG_CATEGORIES)}",
            "static const char *const LOG_CATEGORY_NAMES[N_LOG_CATEGORIES] = {"
            + ", ".join(f'"{n}"' for n, _ in LOG_CATEGORIES) + "};",
            "enum { " + ", ".join(f"LOG_{_c_ident(n[3:])} = {i}" for i, (n, _) in enumerate(LOG_CATEGORIES)) + " };",
            "",
            "typedef enum { VT_REAL, VT_INT, VT_BOOL, VT_ENUM } VarType;",
            "typedef enum { VC_PARAMETER, VC_INPUT, VC_OUTPUT, VC_INDEPENDENT } VarCausality;",
            "typedef struct {",
            "    const char *name; const char *unit; VarType type; VarCausality causality;",
            "    double start, min, max;  /* bounds: -INFINITY/INFINITY when none */",
            "    int design_field;         /* -1, or the column in PRESET_VALUES */",
            "} VarInfo;", "", "/* indexed by value reference; entry 0 unused */",
            "static const VarInfo VARS[N_VARS + 1] = {", '    {0},']
    dcol = {}
    for v in V:
        if v.design_field:
            dcol[v.name] = len(dcol)
        lo = v.min if v.min is not None else (1 if v.type == "Enumeration" else -math.inf)
        hi = v.max if v.max is not None else (n_items[v.vr] if v.type == "Enumeration" else math.inf)
        if v.type == "Boolean":
            lo, hi = 0, 1
        start = 0.0 if v.start is None else v.start
        out.append(f'    {{"{v.name}", "{v.unit}", {T[v.type]}, {C[v.causality]}, {_c(start)}, {_c(lo)}, {_c(hi)}, '
                   f'{dcol.get(v.name, -1)}}},')
    if not burrower:
        return "\n".join(out + ["};", "", "#endif", ""])
    out += ["};", "", f"#define N_PRESETS {len(DESIGN_NAMES)}", f"#define N_DESIGN_FIELDS {len(dcol)}",
            "static const char *const PRESET_NAMES[N_PRESETS] = {" + ", ".join(f'"{n}"' for n in DESIGN_NAMES) + "};",
            "static const unsigned DESIGN_FIELD_VR[N_DESIGN_FIELDS] = {" + ", ".join(f"VR_{n}" for n in dcol) + "};",
            "/* rows: presets in the order of the DesignPreset enumeration (1-based there) */",
            "static const double PRESET_VALUES[N_PRESETS][N_DESIGN_FIELDS] = {"]
    for n in DESIGN_NAMES:
        dv = _design_values(D.DESIGNS[n])
        out.append("    {" + ", ".join(_c(dv[k]) for k in dcol) + f"}},  /* {n} */")
    cal = dem_calibration()
    out += ["};", "", "/* the DEM-calibrated law's parameters (anchor c0 c1, penetrate c0 c1, anchor d_0 d_inf lambda, "
            "penetrate ...), and", " * whether their start values come from an archived calibration "
            "(rft_model/calibration/dem_calibrated.json) */",
            f"#define N_DEM_PARAMETERS {len(DEM_PARAMETERS)}",
            "static const unsigned DEM_PARAMETER_VR[N_DEM_PARAMETERS] = {"
            + ", ".join(f"VR_{p[0]}" for p in DEM_PARAMETERS) + "};",
            f"#define DEM_CALIBRATION_AVAILABLE {1 if cal else 0}",
            f'#define DEM_CALIBRATION_DIGEST "{cal["archive_digest"] if cal else ""}"', "", "#endif", ""]
    return "\n".join(out)


def rft_constants_h() -> str:
    A, B = M.TREERS2021_A, M.TREERS2021_B
    a_unit = float(M.alpha_x(np.pi / 2, 0.0, 1.0)) / M._N_PER_CM3_TO_N_PER_M3
    assert a_unit * M._N_PER_CM3_TO_N_PER_M3 == float(M.alpha_x(np.pi / 2, 0.0, 1.0))
    x, w = L._GL_X, L._GL_W
    out = ["/* GENERATED by fmu/generate.py from rft_model (media.py, designs.py, locomotion.py): do not edit. */",
           "#ifndef RFT_CONSTANTS_H", "#define RFT_CONSTANTS_H", "",
           "/* Treers, Cao, Stuart 2021 (rft_3D_body.m): f_1 and f_23 coefficients */",
           "static const double TREERS_A[4] = {" + ", ".join(_c(a) for a in A) + "};",
           "static const double TREERS_B[4] = {" + ", ".join(_c(b) for b in B) + "};",
           "/* Li et al. 2013: alpha_x(pi/2, 0) per unit zeta, N/cm^3, and the conversion to N/m^3 */",
           f"#define LI2013_ALPHA_X_UNIT {_c(a_unit)}", f"#define N_PER_CM3_TO_N_PER_M3 {_c(M._N_PER_CM3_TO_N_PER_M3)}",
           f"#define CLOSED_TOLERANCE_RAD {_c(K.CLOSED_TOLERANCE_RAD)}",
           "/* rft_model.locomotion: tie rule and root-finding tolerances */",
           f"#define TIE_RTOL {_c(L.TIE_RTOL)}", f"#define ROOT_XTOL {_c(L._XTOL)}", f"#define ROOT_RTOL {_c(L._RTOL)}",
           "#define ROOT_MAXITER 200", f"#define GL_N {len(x)}",
           "static const double GL_X[GL_N] = {" + ", ".join(_c(v) for v in x) + "};",
           "static const double GL_W[GL_N] = {" + ", ".join(_c(v) for v in w) + "};",
           "/* rft_model.dem_law: the half-stroke table of the DEM-calibrated law (its root tolerances are the ones",
           " * above); rft_model.locomotion.PAPER_WINDOW_CYCLES: the paper's cycle window from rest */",
           f"#define DEM_GRID_NODES {int(DL.GRID_NODES)}", f"#define DEM_DENSE_TO_M {_c(DL.DENSE_TO_M)}",
           f"#define DEM_TAIL_NODES {int(DL.TAIL_NODES)}", f"#define PAPER_WINDOW_CYCLES {int(L.PAPER_WINDOW_CYCLES)}",
           "", "#endif", ""]
    assert (DL._XTOL, DL._RTOL) == (L._XTOL, L._RTOL), "the C core has one pair of root tolerances"
    return "\n".join(out)


def _range_text(v: Var) -> str:
    if v.type == "Boolean":
        return "false / true"
    if v.type == "Enumeration":
        return ", ".join(f"{i}={n}" for i, (n, _) in enumerate(ENUMS[v.declared], start=1))
    twin = dict(SWITCHES).get(v.name[:-len(INT_SUFFIX)]) if v.name.endswith(INT_SUFFIX) else None
    if twin:
        return "0=follow " + v.name[:-len(INT_SUFFIX)] + ", " + ", ".join(
            f"{i}={n}" for i, (n, _) in enumerate(ENUMS[twin], start=1))
    if v.min is None and v.max is None:
        return ""
    lo = "-inf" if v.min is None else f"{v.min:g}"
    hi = "inf" if v.max is None else f"{v.max:g}"
    return f"[{lo}, {hi}]"


def dyn_stable_step_s(k=DYN_STIFFNESS_N_PER_M, m=DYN_PAIR_MASS_KG, c=DYN_DAMPING_N_S_PER_M) -> float:
    """The dynamic mode's stable step (the C core's bur_dyn_stable_step, for the documentation page)."""
    omega = math.sqrt(2.0 * k / m)
    zeta = c / (2.0 * math.sqrt(k * m / 2.0))
    return 2.0 * (math.sqrt(1.0 + zeta * zeta) - zeta) / omega


def index_html(V, readme: str) -> str:
    rows = []
    for v in V:
        start = "" if v.start is None else (_fmt_start(v) if v.type != "Real" else f"{v.start:.10g}")
        if v.type == "Enumeration" and v.start is not None:
            start = ENUMS[v.declared][int(v.start) - 1][0]
        rows.append(f"<tr><td>{v.vr}</td><td><code>{v.name}</code></td><td>{v.causality}</td><td>{v.type}</td>"
                    f"<td>{html.escape(v.unit)}{' (' + v.display + ')' if v.display else ''}</td><td>{html.escape(start)}</td>"
                    f"<td>{html.escape(_range_text(v))}</td><td>{html.escape(v.description)}</td></tr>")
    presets = []
    cols = [v.name for v in V if v.design_field][:9]
    for n in DESIGN_NAMES:
        dv = _design_values(D.DESIGNS[n])
        presets.append("<tr><td>" + n + "</td>" + "".join(
            f"<td>{math.degrees(dv[c]):.4g} deg</td>" if c.endswith("_rad") else f"<td>{dv[c]:.4g}</td>" for c in cols) + "</tr>")
    golden = "\n".join(
        f"<tr><td><a href=\"golden/{n}.csv\"><code>{n}</code></a></td><td>{html.escape(desc)}</td><td><code>{html.escape(repr(sv) if sv else 'defaults')}"
        f"</code></td><td>{nc}</td></tr>" for n, (desc, sv, nc) in make_golden.SCENARIOS.items())
    switches = "\n".join(f"<tr><td><code>{n}</code></td><td><code>{n}{INT_SUFFIX}</code></td><td>0 = follow {n}, "
                         f"{html.escape(_items_text(ENUMS[t]))}</td></tr>" for n, t in SWITCHES)
    m = metadata()
    body = DOC_TEMPLATE.format(
        switches=switches, glibc_promised=GLIBC_PROMISED, license_id=LICENSE_ID, copyright=html.escape(m["copyright"]),
        license_file=LICENSE_FILE, ssp_designs=", ".join(SSP_DESIGN_ORDER), fmpy_note=html.escape(FMPY_SSP_NOTE),
        golden=golden, glibc=GLIBC_FLOOR, glibc_symbols=", ".join(GLIBC_FLOOR_SYMBOLS), log_categories="; ".join(
        f"<code>{n}</code> ({html.escape(d)})" for n, d in LOG_CATEGORIES),
        model=MODEL_NAME, rows="\n".join(rows), preset_head="".join(f"<th>{c}</th>" for c in cols),
        presets="\n".join(presets), scaling=html.escape(D.SCALING_ASSUMPTION), readme=html.escape(readme),
        stop=PAPER_CYCLES * PAPER_PERIOD_S, step=PAPER_PERIOD_S / SAMPLES_PER_PERIOD,
        period=PAPER_PERIOD_S, cycles=PAPER_CYCLES, dyn_stable_ms=1e3 * dyn_stable_step_s(),
        coupled=html.escape(COUPLED_SYSTEM))
    return body


DOC_TEMPLATE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{model}: quasi-static origami-foot burrower</title>
<style>body{{font-family:sans-serif;max-width:75em;margin:auto;padding:1em}} td,th{{border:1px solid #ccc;padding:2px 5px;font-size:90%}}
table{{border-collapse:collapse}} code{{background:#f4f4f4}} pre{{background:#f8f8f8;padding:.5em;white-space:pre-wrap}}</style></head><body>
<h1>{model}</h1>
<p>The quasi-static two-pair burrower of Kim, Treers, Huh, Stuart, <i>Efficient reciprocating burrowing with
anisotropic origami feet</i>, Front. Robot. AI 10:1214160 (2023): two pairs of passive origami feet joined by
a linear actuator, granular Resistive Force Theory stage forces (Sec. 3.3.1, Eq. 2-5), hysteretic foot
kinematics, and the exact split of the actuator travel between the pairs. It is a C port of the project's
Python reference <code>rft_model.locomotion</code> (Burrower, RftHalfStroke, split) and reproduces it to 1e-9
relative. Two FMUs from one C core: <code>OrigamiBurrower.fmu</code> (FMI 2.0 Co-Simulation) and
<code>OrigamiBurrower_fmi3.fmu</code> (FMI 3.0 Co-Simulation). SI units throughout (angles in rad, display unit deg).</p>

<h2>Quick start</h2>
<pre>fmpy simulate OrigamiBurrower.fmu            # the paper's run: 45-FJ, 100 mm stroke, {period:g} s, {cycles} cycles
fmpy simulate OrigamiBurrower_fmi3.fmu --start-values design 6 stroke_m 0.03</pre>
<p>Default experiment: 0 to {stop:g} s ({cycles} periods), step {step:g} s (period / 100).</p>

<h2>Drive modes</h2>
<ul>
<li><b>internal</b> (<code>drive_mode = internal</code>, default): the FMU maps time to extension itself.
<code>waveform = triangle</code>: constant-speed extension by <code>stroke_m</code> over the first half period,
contraction over the second (the switched DC actuator of Sec. 2.2); <code>sine</code>:
extension = stroke (1 - cos(2 pi t / period)) / 2. The turning points t = k period / 2 (from the start time)
start a new half-stroke exactly as <code>rft_model.burrow</code> does, also when one communication step spans
several of them: doStep steps through every turning point inside the step. A communication point that
lies within 1e-9 half-periods of a turning point is taken to be on it.</li>
<li><b>external</b> (<code>drive_mode = external</code>): the input <code>actuator_extension_m</code> is the actuator
extension (0 at the start). The value set before <code>doStep(t, h)</code> is held over the step (zero-order
hold): the actuator moves to it and the outputs at t + h are the state at that extension. A change of the
direction of motion starts a new half-stroke, as <code>rft_model.locomotion.drive</code> does. Use this to put a
motor / controller model in front of the burrower.</li>
</ul>

<h2>Coupling inputs (a pair's resistance from outside, e.g. DEM)</h2>
<p>With <code>front_force_external = true</code> (or <code>rear_force_external</code>), that pair's resistance is
|<code>front_force_input_N</code>| (or rear): direction-independent and constant over each communication step.
It behaves as a half-stroke law with cap = force, s_cap = 0, envelope = cap, s_of_force = 0: the pair does not
move while the actuator force is below it, and takes all the travel beyond the other pair's resistance once
reached. Its foot angle is not modelled (it keeps its last value). When the input changes between two
steps, the current half-stroke is closed and a new one opened at the current state (positions, angles and
mobilisation carry over), so the new force applies from that step on. The outputs have no direct dependency
on the inputs (the inputs act through doStep), so there is no algebraic loop in a coupled co-simulation.</p>

<h2>Dynamic coupling mode (coupling_mode = dynamic)</h2>
<p>For coupling with a granular code that takes motion and returns force (DEM), the FMU has a second mode; the
quasi-static mode stays the default and is unchanged. Each pair is a body of mass <code>pair_mass_kg</code>
(the same for both; the paper gives no mass, 0.1 kg is this project's choice); the actuator is a PD element
between them that tracks the commanded extension e(t) (the internal drive, or the input
<code>actuator_extension_m</code>, ramped linearly over each step):</p>
<pre>F_a = k (e - (x_front - x_rear)) + c (de/dt - (v_front - v_rear))      k = actuator_stiffness_N_per_m, c = actuator_damping_N_s_per_m
m dv_front/dt = +F_a + F_medium,front        m dv_rear/dt = -F_a + F_medium,rear</pre>
<p>F_medium of an external pair is its force input, the medium's force on the pair along +x, <b>signed</b>
(in this mode the input is not a magnitude), held over the step. F_medium of an RFT pair is rigid-plastic, as
in the quasi-static mode: the pair sticks while the push stays below its resistance R (Eq. 2-5 at its angle,
anchoring or penetrating by the direction it would move, with the hysteretic angle laws and mobilisation
of the quasi-static mode along each pair's own motion) and slips against R otherwise. Each substep
(<code>substeps</code> per communication step, default 1) is one semi-implicit Euler step: v' = v + h (F_a +
F_medium) / m with the forces at the step's start (the stick test projects the velocity to 0 when R can stop
the pair within the step), then x' = x + h v'. So with substeps = 1 the pair moves over the step at exactly
the velocity output at its end (<code>v_front_m_per_s</code>): a master that moves a DEM foot at that velocity
over the same step keeps DEM and FMU positions identical. Outputs: positions, velocities, the medium forces
over the last step (<code>medium_force_front_N</code>, signed), the actuator force over the last step, the
actuator's work on the pairs (<code>actuator_work_J</code>), <code>kinetic_energy_J</code>,
<code>medium_work_J</code> (work absorbed by the media), <code>lost_travel_m</code> (e - (x_front - x_rear)).
Each step satisfies m (v' - v) / h = F exactly, and actuator work = kinetic energy + medium work + the scheme's
sum of m dv^2 / 2 (tests/test_fmu_dynamic.py).</p>
<p><b>Stable step.</b> The stiffest motion is the two pairs oscillating against each other on the actuator:
omega = sqrt(k (1/m + 1/m)) = sqrt(2 k / m), damping ratio zeta = c / (2 sqrt(k m / 2)). The scheme is stable
for h omega &lt; 2 (sqrt(1 + zeta^2) - zeta) (the damping is explicit), so the largest stable communication step is
<code>stable_step_s</code> = substeps x 2 (sqrt(1 + zeta^2) - zeta) / omega (defaults: omega = 1414 rad/s, zeta = 0.49,
{dyn_stable_ms:.3g} ms). doStep <b>refuses</b> (error, logged sentence with the limit, nothing changed) a step past it,
and returns a <b>warning</b> (once per instance) for a step above half of it. A coupled partner that adds
stiffness k_g to a pair (grains in contact, about 1e4 N/m) raises omega to about sqrt(omega^2 + k_g / m): keep a
margin below stable_step_s (the project's measured study: <code>validation/reference-data/hybrid/</code>).</p>
<p><b>Quasi-static limit.</b> With internal RFT pairs the dynamic R_T converges to rft_model's quasi-static R_T in
two measured limits (tests/test_fmu_dynamic.py, 45-FJ, 30 mm at the paper's period for it, 2 cycles): first order in 1/k at a fixed mass,
and as sqrt(m) in the pair mass (a pair slipping at the drive speed overshoots the force balance by the
distance over which the rising anchoring force absorbs its kinetic energy). At the default 0.1 kg the
rigid-actuator R_T lies about 7 points below the quasi-static one at 30 mm: inertia matters to the
rigid-plastic model even at 17 mm/s.</p>

<h2>Designs: parameter sets, and the design selector</h2>
<p>The design parameters (theta_max_rad .. C4_per_m) are plain parameters: the value in use is the value
written, or the start value (the 45-FJ design's). Nothing changes them behind the importer's back. Two ways
to choose one of the paper's six designs (Sec. 3.1, from the project's one design table, rft_model.designs):</p>
<ul>
<li><b>Parameter sets</b> (any importer, also one that writes every start value first):
<code>resources/parameter_sets/&lt;design&gt;.ssv</code> in this FMU (SSP 1.0 parameter values), one per design,
setting every design parameter to that design's value. Apply it after the start values, with
<code>design = parameters</code> (the default).</li>
<li><b>The selector</b> <code>design</code>: <code>parameters</code> (default) uses the design parameters as set;
one of the six names uses that design's table values instead, and the design parameters are then not used.
If one of them was set to another value than its start value, the end of initialisation returns Warning and
logs which ones are not used.</li>
</ul>
<p>The opening/closing distances are not rescaled when theta_max_rad is changed (set them too). The kinematics
coefficients O1..C4 are used only with <code>use_fitted_coefficients = true</code>; otherwise they are calibrated
from the distances (rft_model.kinematics.FootKinematics.from_design) and the values given are the design's.
Scaling assumption of the design table: {scaling}.</p>
<table><tr><th>design</th>{preset_head}</tr>
{presets}
</table>

<h2>Variables</h2>
<table><tr><th>vr</th><th>name</th><th>causality</th><th>type</th><th>unit</th><th>start</th><th>range</th><th>description</th></tr>
{rows}
</table>
<p>Every range is closed and equals the declared min/max: each bound is an accepted value of the set call. A value
outside its range, NaN or Inf is refused: the set call returns fmi2Error / fmi3Error and the logger receives a
sentence naming the variable and its allowed range; the variable keeps its value. What a range cannot state is
checked at the end of initialisation, which then returns an error with one logged sentence (the instance stays
in initialisation, so a corrected value can be set): <b>theta_min_rad &lt;= theta_max_rad</b> (a constraint across
two parameters), the DEM law's c0 &gt; 0, c0 + c1 &gt; 0 and lambda &gt; 0 (their declared minimum 0 is refused
there), O2_rad_per_m &gt; 0 with use_fitted_coefficients unless theta_max_rad = theta_min_rad, and an Integer form
of a mode switch that names another item than its Enumeration. O1_rad_per_m2, O3_rad and C3_rad take any finite
value (no declared range); C1_rad has only a minimum and C2_per_m, C4_per_m only a maximum for the same reason.</p>

<h2>Mode switches as Integers</h2>
<p>FMI-Library-based importers (libcosim, ecos) drop Enumeration variables. Each mode switch therefore also has an
Integer form, <code>&lt;switch&gt;_int</code>, with the Enumeration's item numbers: 0 (its start value) follows the
Enumeration, n &gt; 0 selects item n instead. Set one of the two; if both name different items, the end of
initialisation refuses with a sentence naming both. The items:</p>
<table><tr><th>Enumeration</th><th>Integer form</th><th>values</th></tr>
{switches}
</table>

<h2>Set-up, status and logging</h2>
<ul>
<li><b>Stop time</b>: a stop time given at set-up (fmi2SetupExperiment / fmi3EnterInitializationMode) is
honoured: a doStep that would end past it (by more than 1e-9 (|stop| + 1) s, an importer's roundoff) returns
an error with a logged sentence, before anything changes. Without a stop time any step is accepted.</li>
<li><b>Step size</b>: communicationStepSize must be &gt; 0 (FMI 2.0 and 3.0); 0, negative or NaN steps are
errors. The communication point must equal the FMU's time.</li>
<li><b>fmi2GetStatus</b>: doStep is synchronous and never returns fmi2Pending, so fmi2DoStepStatus and
fmi2PendingStatus are errors (fmi2Error, logged at error level). fmi2GetRealStatus(fmi2LastSuccessfulTime) gives
the time reached, fmi2GetBooleanStatus(fmi2Terminated) false.</li>
<li><b>Log categories</b>: {log_categories}. Warnings and errors are reported unless switched off with
SetDebugLogging; the events need logging on (loggingOn at instantiation, or SetDebugLogging with logEvents).
An unknown category name is an error.</li>
<li><b>Ignored inputs</b>: an input that the current mode ignores (actuator_extension_m with the internal drive;
a force input whose pair is not external), set to another value than its start value, gives status Warning
and a logged sentence: at the set call in step mode, or at the end of initialisation if set before.</li>
</ul>

<h2>Step size advice</h2>
<p>Any communication step from 1e-6 s to 100 s is accepted (variable steps too). Because the split of the
actuator travel is solved exactly within each half-stroke (no time integration), the state at a given time
does not depend on the steps taken to reach it: different step sizes give the same values at common
communication points to roundoff (stated tolerance 1e-9 relative; the tests measure below 1e-15 for steps
from 1e-6 s to 100 s). Choose the step for the output resolution you want, e.g. period / 100. A step that
would cross more than 10^6 turning points is refused (before anything changes). A step must be &gt; 0. In the
quasi-static mode the FMU has no inertia, so there is no stability limit on the step; in the dynamic mode
the step is limited by <code>stable_step_s</code> (above).</p>

<h2>Numerically hard cases (each has a test through fmpy)</h2>
<ul>
<li><b>Reversal at any partial angle</b> (strokes 1-150 mm): a reversal continues along the other law from the
current angle without a jump (hysteresis, Sec. 3.3.1); results equal rft_model at every stroke.</li>
<li><b>theta_max = theta_min</b> (a foot that cannot fold): allowed; the angle stays fixed, the pair resists with
the constant anchoring and penetrating forces at that angle.</li>
<li><b>stroke -> 0</b>: any stroke in [1e-9, 10] m; 0 is refused with an error. Tiny strokes (1e-6 m) stay finite.</li>
<li><b>depth -> 0</b>: no resistance. depth_m below 1e-9 m (0, or a depth so small that the force scale would
underflow) is refused at the set call with an error naming depth_m; never NaN.</li>
<li><b>theta up to 89.9 deg</b> and the edge of atanh's domain: theta_max_rad and theta_min_rad are at most 89.9 deg
(1.569 rad); the normal speed in
f_23 is clamped to [0, 1], so atanh's argument stays in [-0.974, 0.638].</li>
<li><b>Equal resistances at both pairs (a tie)</b>: caps within 1e-12 relative are a tie, and the travel beyond
them is split equally: deterministic, no chatter.</li>
<li><b>Communication steps across 8 orders of magnitude</b> (1e-6 s to 100 s): same values at common points.</li>
<li><b>10,000 cycles</b>: R_T of the last cycle does not drift (cycle bookkeeping is O(1) memory).</li>
<li><b>get/set FMU state</b> and serialisation: continuing from a restored state gives bitwise the same outputs
as no interruption; a serialised state can be restored into another instance.</li>
<li><b>NaN / Inf inputs and out-of-range parameters</b>: error status and a logged sentence naming the variable.
If a computed output would not be finite, doStep returns an error instead.</li>
<li><b>Calls out of order</b> (doStep before initialisation or after terminate, setting a fixed parameter
after initialisation, ...): error status and a logged sentence, never a crash.</li>
</ul>
<p>With the DEM-calibrated law (<code>force_law = dem_calibrated</code>) and the series compliance
(<code>compliance_n_per_m</code>), each against rft_model to 1e-9 relative:</p>
<ul>
<li><b>d = 0</b> (d_0 = d_inf = 0: no mobilisation ramp, the steady curve from the first millimetre), on
both sides or one.</li>
<li><b>Very long strokes</b> (1 m, 10 m, the largest allowed): beyond the half-stroke's table (which ends where
the angle has settled) the force is constant; R_T tends to 1.</li>
<li><b>Communication steps from 1e-5 s to 100 s</b>, and steps of 0.7 and 3.3 periods that hold one or more
reversals inside them: the same values at common points (the table is fixed per half-stroke, the split
exact).</li>
<li><b>Compliance very stiff and very soft</b>: 1e9 N/m (the largest allowed) gives the rigid R_T to 1e-6;
1 N/m leaves the pairs creeping along their mobilisation ramps (which start from zero force) by tens of
micrometres while the spring takes the stroke, R_T near 0.</li>
<li><b>Invalid constants</b>: c0 &lt;= 0 or c0 + c1 &lt;= 0, d_0 &lt; 0, d_inf &lt; 0, lambda &lt;= 0, or the
law with coupling_mode = dynamic: initialisation returns an error with one logged line naming the values
and what is allowed (never a crash or a NaN); the instance stays in initialisation, and a corrected value
initialises. Without an archived calibration and without all ten dem_* parameters set: one line naming
rft_model/calibration/dem_calibrated.json and <code>make dem-calibration</code>.</li>
<li><b>FMU state</b>: the half-stroke's table travels in the state; a restored (or deserialised) state
continues bitwise.</li>
</ul>

<h2>Reference scenarios (golden CSVs)</h2>
<p>Each scenario's output (output interval period / 100) travels in this archive as
<code>documentation/golden/&lt;name&gt;.csv</code> (in the project: <code>fmu/golden/</code>), written from one
call of the Python reference rft_model.locomotion.burrow, and the FMUs are tested against it to 1e-9 relative.
A scenario's start values are given with the design by name (<code>design</code>). At a turning point the row holds the left limits (the end of the
half-stroke that ends there) and the cycle that closes there is already counted.</p>
<table><tr><th>name</th><th>scenario</th><th>start values</th><th>cycles</th></tr>
{golden}
</table>

<h2>Platforms</h2>
<p>Binaries for Linux x86_64 (<code>binaries/linux64</code>, FMI 3.0 <code>binaries/x86_64-linux</code>) and Windows
x86_64 (<code>binaries/win64</code>, FMI 3.0 <code>binaries/x86_64-windows</code>, cross-built with Debian's
mingw-w64, libgcc linked statically: the DLL needs only KERNEL32.dll and msvcrt.dll). The Linux library needs
glibc {glibc} or newer ({glibc_symbols}: GLIBC_{glibc}; exp and log are bound to their
GLIBC_2.2.5 versions, not the GLIBC_2.29 ones a current toolchain picks; everything else GLIBC_2.2.5), measured
with <code>objdump -T</code> on every build: no symbol version above GLIBC_{glibc_promised}, so it loads on
glibc {glibc_promised} (CentOS 7, RHEL 7) and later. It was built and tested on glibc 2.36 only. For another
platform, rebuild from <code>sources/</code> (C99, libm only).</p>

<h2>Licence</h2>
<p>{license_id}: {copyright}. The full text travels in this archive as <code>{license_file}</code> (and in each
SSP).</p>

<h2>SSP: parameter sets and a coupling example</h2>
<p>Beside the FMUs the project builds two SSP 1.0 archives (FMI 2.0 inside):</p>
<p>The parameter sets are bound on the component <code>burrower</code> (SSP ParameterBindings of the Component)
and name the FMU's variables without a prefix, which is how libcosim and ecos read them. Tested in libcosim
(libcosimpy), ecos (ecospy) and fmpy (tests/test_fmu_masters.py, tests/test_fmu_ssp.py).</p>
<ul>
<li><code>OrigamiBurrower.ssp</code>: this FMU as component <code>burrower</code> with the six designs' parameter
sets <code>resources/&lt;design&gt;.ssv</code> bound on it, each selectable by its name ({ssp_designs}; the first,
45-FJ, is the default), and the default experiment (8 periods). Beside <code>SystemStructure.ssd</code> the archive
holds one SSP variant per design, <code>&lt;design&gt;.ssd</code>, binding that design's set only (for a tool
that applies every binding it reads, and for libcosim's C API, which applies the first).
libcosim: <code>CosimExecution.from_ssp_file("OrigamiBurrower.ssp", step_size=61_000_000)</code> applies 45-FJ;
another design: extract the archive and pass its <code>60-noFJ.ssd</code>. ecos:
<code>EcosSimulation(ssp_path="OrigamiBurrower.ssp", step_size=0.061).init(parameter_set="60-noFJ")</code>.
fmpy: <code>simulate_ssp("OrigamiBurrower.ssp", stop_time=18.3, step_size=0.061,
parameter_set=fmu.harness.fmpy_parameter_set("OrigamiBurrower.ssp", "60-noFJ"))</code> (fmpy does not apply
the bindings and wants the names prefixed <code>burrower.</code>, which that helper adds).</li>
<li><code>OrigamiBurrower_coupling.ssp</code>: the coupling example. A second small FMU, <code>ForceSignal</code>
(force_N = offset_N + amplitude_N sin(2 pi t / period_s), default 3 +- 1.5 N over 4 s, the same co-simulation
layer as this FMU), is connected to <code>rear_force_input_N</code>; the parameter set <code>coupling</code>
(<code>resources/coupling.ssv</code>, bound on <code>burrower</code>) sets <code>rear_force_external = true</code>.
libcosim applies it by itself, ecos with <code>init(parameter_set="coupling")</code>, fmpy with
<code>parameter_set=fmpy_parameter_set(..., "coupling")</code>; over 8 periods at 0.061 s all three give the coupled
R_T 0.2423 (uncoupled, as before this binding moved onto the component: 0.888). The rear pair then resists
with the signal's force of each step (the external-force law above); the project's tests check every step
of it against rft_model's external-force law (<code>PerPairLaw</code>, <code>Burrower.set_external_force</code>)
to 1e-9 m. {fmpy_note}.</li>
</ul>

<h2>The coupled system (validation/hybrid.py)</h2>
<p>The project couples this FMU's dynamic mode to a LIGGGHTS foot pair; its structure travels in
<code>OrigamiBurrower.ssp</code> as <code>resources/coupled_system.md</code>:</p>
<pre>{coupled}</pre>

<h2>Instances and state</h2>
<p>Any number of instances in one process; there is no global state. canGetAndSetFMUstate and
canSerializeFMUstate are supported (a serialized state can be restored into any instance of the same
FMU); a restored state brings back the mode it was taken in (a state taken before initialisation gives an
instance that must be initialised again). Reset returns an instance to its just-instantiated state, with
all start values.</p>

<h2>Equations (fmu/readme.md)</h2>
<pre>{readme}</pre>
</body></html>
"""


def main(out_dir: str):
    out = Path(out_dir)
    V = variables()
    guid = _guid(V)
    for sub in ("fmi2", "fmi3", "include", "documentation"):
        (out / sub).mkdir(parents=True, exist_ok=True)
    (out / "fmi2" / "modelDescription.xml").write_text(fmi2_xml(V, guid))
    (out / "fmi3" / "modelDescription.xml").write_text(fmi3_xml(V, guid))
    (out / "fmi3" / "buildDescription.xml").write_text(build_description_xml())
    (out / "parameter_sets").mkdir(exist_ok=True)
    for name in DESIGN_NAMES:
        (out / "parameter_sets" / f"{name}.ssv").write_text(parameter_set_ssv(V, name))
    (out / "include" / "model_vars.h").write_text(model_vars_h(V, guid))
    (out / "include" / "rft_constants.h").write_text(rft_constants_h())
    SV = signal_variables()
    sguid = _guid(SV)
    (out / "signal" / "include").mkdir(parents=True, exist_ok=True)
    (out / "signal" / "modelDescription.xml").write_text(
        fmi2_xml(SV, sguid, SIGNAL_NAME, SIGNAL_DESCRIPTION, {}, SIGNAL_SOURCES, 12.0, 0.04, SIGNAL_LOG_CATEGORIES))
    (out / "signal" / "include" / "model_vars.h").write_text(model_vars_h(SV, sguid, SIGNAL_NAME, {}, burrower=False))
    write_ssp_files(out, V)
    readme = (Path(__file__).parent / "readme.md").read_text()
    (out / "documentation" / "index.html").write_text(index_html(V, readme))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else str(ROOT / "build" / "fmu" / "gen"))
