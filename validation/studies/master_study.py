"""The quasi-static master's hard-case study, archived as data: with both pairs RFT (the paper's law and the
DEM-calibrated law) its R_T against rft_model's quasi-static burrower, over the exchange step, the split
rule's regularisation and the rail friction, at 30 and 100 mm, for the folding foot and both locked feet; and
the FMU's dynamic mode (the coupled scenes' master) against the same quasi-static R_T, over its pair mass.

    python -m validation study master [--out validation/reference-data/master/study.json]

The derivation and the choices behind it: docs/coupling.md, section validation.run.quasi_static.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from dataclasses import replace
from pathlib import Path

from fmu.harness import Slave, fmu_design_params
from rft_model.dem_law import DemCalibratedLaw, DemLawParameters, load_calibration
from rft_model.designs import design
from rft_model.halfstroke import RftPairLaw
from rft_model.locomotion import burrow
from rft_model.references import value
from validation.paths import MASTER_STUDY
from validation.records.atomic import write_json
from validation.records.provenance import provenance
from validation.run.coupled import _period_on_grid, comm_step_s, spec_of_scene
from validation.run.quasi_static import (
    DEFAULT_SPLIT_WIDTH_REL,
    DEFAULT_STEP_M,
    MasterSettings,
    run_rft_master,
)
from validation.spec.scenes import shipped_scenes

ARCHIVE = MASTER_STUDY
DESIGN = "45-FJ"
#: The paper's strokes and their periods (rft_model.references; the master is rate-independent, the
#: period only enters rft_model's sampling and the FMU's drive)
STROKES_MM = (30.0, 100.0)
N_CYCLES = 4
#: The quasi-static check's tolerance: 1 point of R_T (what this project holds the master to)
TOL = 0.01
STEPS_M = (3e-6, 1e-5, 3e-5, 1e-4, 3e-4, 1e-3, 3e-3)
WIDTHS_REL = (1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1)
RAIL_FRICTIONS_N = (0.0, 0.1, 0.3, 1.0, 3.0)
#: The locked feet: the design's fold range collapsed to half a degree at theta_min and at theta_max
#: (the issue's control; rft_model's kinematics then keeps the angle within it)
LOCK_RANGE_DEG = 0.5
#: The FMU's pair masses studied (kg) with substeps keeping each inside its stable step
FMU_MASSES = ((0.1, 1), (0.01, 1), (1e-3, 4), (1e-4, 10), (1e-5, 100))
#: At the scenes' pair mass: more substeps, another damping ratio or actuator stiffness (what does not
#: explain the dynamic mode's gap)
FMU_OTHERS = ({"substeps": 10}, {"damping_ratio": 0.05}, {"damping_ratio": 2.0},
              {"stiffness_N_per_m": 2e5, "substeps": 4})
HYBRID_SCENES = {30.0: "hybrid-45fj-30mm", 100.0: "hybrid-45fj-100mm"}


def feet(d) -> dict:
    """The folding foot and both locked controls of design d."""
    return {"folding": d,
            "locked-closed": d.with_deg(theta_min_deg=d.theta_min_deg, theta_max_deg=d.theta_min_deg + LOCK_RANGE_DEG),
            "locked-open": d.with_deg(theta_min_deg=d.theta_max_deg - LOCK_RANGE_DEG, theta_max_deg=d.theta_max_deg)}


def laws(d) -> dict:
    """The paper's RFT law and the DEM-calibrated law for design d."""
    return {"paper": RftPairLaw(d),
            "dem-calibrated": DemCalibratedLaw(d, DemLawParameters.from_dict(load_calibration()["parameters"]))}


def period_s(stroke_mm: float) -> float:
    return value(f"period_45FJ_{stroke_mm:g}mm_s")


def reference(d, law, stroke_mm: float, n_cycles: int = N_CYCLES) -> list:
    """rft_model's quasi-static R_T per cycle."""
    r = burrow(d, stroke_mm * 1e-3, period_s(stroke_mm), n_cycles=n_cycles, law=law)
    return [c["displacement_m"] / c["stroke_m"] for c in r.cycles]


def _case(d, law, stroke_mm, ref, settings) -> dict:
    t0 = time.process_time()
    r = run_rft_master(d, law, stroke_mm * 1e-3, N_CYCLES, settings)
    err = [a - b for a, b in zip(r.translation_ratio_per_cycle, ref)]
    return {"settings": r.settings, "translation_ratio_per_cycle": r.translation_ratio_per_cycle,
            "error_per_cycle": err, "max_abs_error": max(abs(e) for e in err),
            "backslip_mm": [h["backslip_m"] * 1e3 for h in r.half_strokes], "exchanges": r.exchanges,
            "tangent_max_N_per_m": r.tangent_max_N_per_m, "cpu_s": time.process_time() - t0}


def master_study() -> dict:
    d0 = design(DESIGN)
    out = {"quasi_static_check": [], "step": [], "width": [], "rail_friction": []}
    for foot, d in feet(d0).items():
        for law_name, law in laws(d).items():
            for stroke in STROKES_MM:
                ref = reference(d, law, stroke)
                row = {"foot": foot, "law": law_name, "stroke_mm": stroke, "rft_model_per_cycle": ref,
                       **_case(d, law, stroke, ref, MasterSettings())}
                out["quasi_static_check"].append(row)
                print(f"master {foot} {law_name} {stroke:g} mm: R_T {row['translation_ratio_per_cycle'][-1]:.4f} "
                      f"against {ref[-1]:.4f}", file=sys.stderr, flush=True)
                if foot != "folding":
                    continue
                for key, values, make in (("step", STEPS_M, lambda v: MasterSettings(step_m=v)),
                                          ("width", WIDTHS_REL, lambda v: MasterSettings(split_width_rel=v)),
                                          ("rail_friction", RAIL_FRICTIONS_N,
                                           lambda v: MasterSettings(rail_friction_N=v))):
                    for v in values:
                        out[key].append({"law": law_name, "stroke_mm": stroke, "value": v,
                                         **_case(d, law, stroke, ref, make(v))})
    out["margins"] = margins(out)
    return out


def margins(study: dict) -> dict:
    """Per law and stroke: the largest step and width whose R_T stays within TOL of rft_model's in every
    cycle (all smaller ones too), over the defaults."""
    res = {}
    for key, default in (("step", DEFAULT_STEP_M), ("width", DEFAULT_SPLIT_WIDTH_REL)):
        groups = {}
        for r in study[key]:
            groups.setdefault((r["law"], r["stroke_mm"]), []).append(r)
        for (law, stroke), rows in groups.items():
            ok = None
            for r in sorted(rows, key=lambda r: r["value"]):
                if r["max_abs_error"] > TOL:
                    break
                ok = r["value"]
            res[f"{key} {law} {stroke:g} mm"] = {"largest_within_tol": ok, "default": default,
                                                 "margin": None if ok is None else ok / default}
    return res


def fmu_dynamic(spec, pair_mass_kg: float, substeps: int, **changes) -> dict:
    """The FMU's dynamic mode with both pairs internal RFT at spec's drive and step (the coupled scenes'
    master without DEM: validation.run.coupled.run_rft_dynamic), at a given pair mass (and other changes
    of the spec: damping_ratio, stiffness_N_per_m)."""
    spec = _period_on_grid(replace(spec, pair_mass_kg=pair_mass_kg, **changes))
    d = design(spec.design_name).with_(depth_m=design(spec.design_name).h_m / 2)
    s = Slave(spec.fmi_version, name="burrower")
    s.init(**fmu_design_params(d), coupling_mode="dynamic", stroke_m=spec.stroke_m, period_s=spec.period_s,
           front_force_external=False, pair_mass_kg=spec.pair_mass_kg, substeps=substeps,
           actuator_stiffness_N_per_m=spec.stiffness_N_per_m, actuator_damping_N_s_per_m=spec.damping_N_s_per_m)
    H = comm_step_s(spec)
    for _ in range(round(spec.n_cycles * spec.period_s / H)):
        s.step(H)
    out = {"pair_mass_kg": pair_mass_kg, "substeps": substeps, "damping_ratio": spec.damping_ratio,
           "stiffness_N_per_m": spec.stiffness_N_per_m, "translation_ratio": s.get("translation_ratio"),
           "stable_step_s": s.get("stable_step_s"), "comm_step_s": H, "period_s": spec.period_s,
           "n_cycles": spec.n_cycles}
    s.free()
    return out


def dynamic_study() -> list:
    """The coupled scenes' FMU master alone (both pairs RFT at the DEM foot's depth), at the scenes' pair
    mass and lighter, beside rft_model's quasi-static R_T of the same cycles."""
    rows = []
    scenes = shipped_scenes()
    for stroke, name in HYBRID_SCENES.items():
        spec = spec_of_scene(scenes[name])
        d = design(spec.design_name).with_(depth_m=design(spec.design_name).h_m / 2)
        qs = burrow(d, spec.stroke_m, _period_on_grid(spec).period_s, n_cycles=spec.n_cycles).translation_ratio
        base = {"scene": name, "stroke_mm": stroke, "scene_pair_mass_kg": spec.pair_mass_kg,
                "rft_quasi_static_translation_ratio": qs}
        for m, sub in FMU_MASSES:
            rows.append({**base, **fmu_dynamic(spec, m, sub)})
        for other in FMU_OTHERS:
            other = dict(other)
            rows.append({**base, **fmu_dynamic(spec, spec.pair_mass_kg, other.pop("substeps", 1), **other)})
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m validation study master", description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=str(ARCHIVE), help="the study's JSON (default: %(default)s)")
    a = ap.parse_args(argv)
    t0 = time.perf_counter()
    study = {"schema_version": 1,
             "provenance": provenance(command="python -m validation study master", load_1min_start=os.getloadavg()[0]),
             "design": DESIGN, "n_cycles": N_CYCLES, "tolerance": TOL,
             "defaults": {"step_m": DEFAULT_STEP_M, "split_width_rel": DEFAULT_SPLIT_WIDTH_REL}}
    study["master"] = master_study()
    study["fmu_dynamic"] = dynamic_study()
    study["provenance"].update(load_1min_end=os.getloadavg()[0], wall_s=time.perf_counter() - t0)
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    write_json(out, study)
    summary = {"margins": study["master"]["margins"],
               "quasi_static_check": [(r["foot"], r["law"], r["stroke_mm"], round(r["translation_ratio_per_cycle"][-1], 4),
                                       round(r["rft_model_per_cycle"][-1], 4)) for r in study["master"]["quasi_static_check"]],
               "fmu_dynamic": [(r["scene"], r["pair_mass_kg"], r["substeps"], r["damping_ratio"],
                                r["stiffness_N_per_m"], round(r["translation_ratio"], 4),
                                round(r["rft_quasi_static_translation_ratio"], 4)) for r in study["fmu_dynamic"]]}
    print(json.dumps(summary, indent=1))
    print(f"master study written to {out} ({time.perf_counter() - t0:.0f} s)", file=sys.stderr)
    return 0 if all(math.isfinite(r["max_abs_error"]) for r in study["master"]["quasi_static_check"]) else 1


if __name__ == "__main__":
    sys.exit(main())
