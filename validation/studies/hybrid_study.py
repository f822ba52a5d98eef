"""Stability and step-convergence studies of the coupled burrower, archived as data.

The derivation and the choices behind it: docs/coupling.md, section validation.studies.hybrid_study.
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

from fmu.harness import FmiCallError as FmiRefused
from fmu.variables import dyn_stable_step_s
from rft_model.designs import design
from validation.paths import HYBRID_STUDY, REPO
from validation.records.atomic import write_json
from validation.records.hybrid_archive import study_code_hash
from validation.records.provenance import provenance
from validation.run.coupled import (
    Diverged,
    _fmu,
    comm_step_s,
    run_hybrid,
    spec_of_scene,
)
from validation.spec.dem import DECK_TEMPLATE_SEEDS, _is_prime
from validation.spec.scenes import shipped_scenes

ARCHIVE = HYBRID_STUDY
SCENE = "hybrid-test"
#: R_T error tolerance of a communication step, against the converged value (absolute; 0.005 = half a
#: point of R_T, a tenth of the smallest difference the paper reports between designs, Fig. 12)
ERROR_TOL = 0.005
#: Step convergence: halving the step changes R_T by less than this (absolute).  For the DEM runs the
#: grains' own sensitivity (a different step is a different granular trajectory) sets the floor: the
#: tolerance there is DEM_HALVING_TOL.
HALVING_TOL = 0.005
DEM_HALVING_TOL = 0.05
#: Fractions of the FMU's stable step studied without DEM; the reference is REF_FRACTION.
FMU_FRACTIONS = (0.02, 0.05, 0.1, 0.2, 0.27, 0.4, 0.6, 0.8, 0.9, 0.95, 0.99)
REF_FRACTION = 0.002
#: DEM steps per communication step in the coupled study (the tiny bed's step: 53 us; 36 is the largest
#: below the FMU's stable step at hybrid-test's actuator; 6 is hybrid-test's)
DEM_STEPS = (3, 6, 12, 24, 36)
#: Other pours of the tiny bed (the next primes after its seed) at the default step and its half: the
#: grains' own scatter of R_T, against which the coupled halving change is read.
SCATTER_POURS = (1, 2)


def _spec():
    return spec_of_scene(shipped_scenes()[SCENE])


def _rft_rt(spec, h_target: float) -> tuple[float, float]:
    """R_T of the FMU alone (both pairs RFT) at the largest step <= h_target dividing the half period."""
    n_half = max(1, math.ceil(spec.period_s / 2 / h_target))
    H = spec.period_s / 2 / n_half
    s = _fmu(spec, design(spec.design_name).h_m / 2, front_external=False)
    for _ in range(2 * n_half * spec.n_cycles):
        s.step(H)
    rt = s.get("translation_ratio")
    s.free()
    return H, rt


def fmu_rft_study(spec) -> dict:
    stable = dyn_stable_step_s(spec.stiffness_N_per_m, spec.pair_mass_kg, spec.damping_N_s_per_m)
    t0 = time.perf_counter()
    H_ref, rt_ref = _rft_rt(spec, REF_FRACTION * stable)
    rows = []
    H0 = spec.steps_per_exchange * spec.bed.dt_s          # hybrid-test's step, studied too
    for f in sorted(FMU_FRACTIONS + (H0 / stable,)):
        H, rt = _rft_rt(spec, f * stable)
        H2, rt2 = _rft_rt(spec, H / 2 * (1 + 1e-12))
        rows.append({"fraction_of_stable": H / stable, "comm_step_s": H, "translation_ratio": rt,
                     "error": abs(rt - rt_ref), "halved_change": abs(rt - rt2)})
    s = _fmu(spec, design(spec.design_name).h_m / 2, front_external=False)
    try:
        s.step(1.01 * stable)
        refused = "accepted"
    except FmiRefused as e:
        refused = str(e)[:300]
    s.free()
    passing = [r for r in rows if r["error"] > ERROR_TOL]
    first_bad = min((r["comm_step_s"] for r in passing), default=None)
    return {"what": "FMU alone, both pairs internal RFT (no DEM): the scheme's own step behaviour",
            "stable_step_s": stable, "reference_step_s": H_ref, "reference_translation_ratio": rt_ref,
            "error_tolerance": ERROR_TOL, "halving_tolerance": HALVING_TOL, "runs": rows,
            "first_step_past_error_tolerance_s": first_bad,
            "step_past_stable_1.01": refused, "wall_s": time.perf_counter() - t0}


def _gate_value(metric: str) -> float:
    """A tolerance of hybrid-test's gates (the scene is the one home of the checks' tolerances)."""
    return next(g.value for g in shipped_scenes()[SCENE].gates if g.metric == metric)


def dem_study(spec, work: Path, progress: bool) -> dict:
    rows = []
    for n in DEM_STEPS:
        sp = replace(spec, steps_per_exchange=n)
        t0 = time.perf_counter()
        try:
            df, m = run_hybrid(sp, work / f"n{n}", progress=progress)
        except Diverged as e:
            rows.append({"steps_per_exchange": n, "comm_step_s": comm_step_s(sp), "diverged": str(e)})
            continue
        rows.append({"steps_per_exchange": n, "comm_step_s": m["comm_step_s"],
                     "fraction_of_stable": m["comm_step_over_stable"], "period_s_used": m["period_s_used"],
                     "translation_ratio": m["translation_ratio"],
                     "translation_ratio_per_cycle": m["translation_ratio_per_cycle"],
                     "diverged": m["diverged"], "force_balance_residual_max_rel": m["force_balance"]["residual_max_rel"],
                     "force_balance_residual_median_rel": m["force_balance"]["residual_median_rel"],
                     "energy_residual": m["energy"]["residual"],
                     "lost_travel_max_fraction": m["lost_travel"]["max_fraction_of_stroke"],
                     "max_speed_over_drive": m["divergence"]["max_speed_over_drive"],
                     "wall_s": time.perf_counter() - t0, "liggghts_run_s": m["cost"].get("liggghts_run_s"),
                     "load_1min_end": os.getloadavg()[0]})
    energy_tol, force_tol = _gate_value("energy.abs_residual"), _gate_value("force_balance.residual_max_rel")
    for r in rows:
        r["past_tolerance"] = bool(r.get("diverged")) or abs(r["energy_residual"]) > energy_tol \
            or r["force_balance_residual_max_rel"] > force_tol
    by_n = {r["steps_per_exchange"]: r for r in rows}
    halving = []
    for n in DEM_STEPS:
        if 2 * n in by_n and by_n[n].get("translation_ratio") is not None \
                and by_n[2 * n].get("translation_ratio") is not None:
            halving.append({"steps": [2 * n, n], "change": abs(by_n[2 * n]["translation_ratio"] - by_n[n]["translation_ratio"])})
    # the grains' own scatter: the default step and its half on other pours of the same bed
    seeds, cand = [], spec.bed.seed + 2
    while len(seeds) < len(SCATTER_POURS):
        if _is_prime(cand) and cand not in DECK_TEMPLATE_SEEDS:
            seeds.append(cand)
        cand += 2
    scatter = {"seeds": [spec.bed.seed] + seeds, "runs": []}
    for n in (spec.steps_per_exchange, spec.steps_per_exchange // 2):
        rts = [by_n[n]["translation_ratio"]] if n in by_n and by_n[n].get("translation_ratio") is not None else []
        for seed in seeds:
            sp = replace(spec, steps_per_exchange=n, bed=replace(spec.bed, seed=seed))
            t0 = time.perf_counter()
            try:
                _, m = run_hybrid(sp, work / f"n{n}-seed{seed}", progress=progress)
                rt = m["translation_ratio"]
            except Diverged:
                rt = None
            scatter["runs"].append({"steps_per_exchange": n, "seed": seed, "translation_ratio": rt,
                                    "wall_s": time.perf_counter() - t0})
            if rt is not None:
                rts.append(rt)
        key = "range_at_default" if n == spec.steps_per_exchange else "range_at_half"
        scatter[key] = max(rts) - min(rts) if len(rts) > 1 else None
    return {"what": "the coupled run (front pair in the tiny bed, rear pair RFT), hybrid-test's burrower",
            "seed_scatter": scatter,
            "halving_tolerance": DEM_HALVING_TOL, "energy_tolerance": energy_tol, "force_balance_tolerance": force_tol,
            "runs": rows, "halving": halving}


def summarise(study: dict, default_steps: int, dt_s: float) -> dict:
    H0 = default_steps * dt_s
    f = study["fmu_rft"]
    bad_fmu = f["first_step_past_error_tolerance_s"]
    d = study.get("dem") or {"runs": []}
    bad_dem = min((r["comm_step_s"] for r in d["runs"] if r.get("past_tolerance")), default=None)
    largest = max([r["comm_step_s"] for r in d["runs"]] + [r["comm_step_s"] for r in f["runs"]])
    limit = min([x for x in (bad_fmu, bad_dem, f["stable_step_s"]) if x is not None])
    default_halving = next((h["change"] for h in d.get("halving", []) if h["steps"] == [default_steps, default_steps // 2]), None)
    sc = d.get("seed_scatter") or {}
    by_n = {r["steps_per_exchange"]: r for r in d["runs"]}
    means = {}
    for n in (default_steps, default_steps // 2):
        rts = [r["translation_ratio"] for r in sc.get("runs", []) if r["steps_per_exchange"] == n
               and r["translation_ratio"] is not None]
        if n in by_n and by_n[n].get("translation_ratio") is not None:
            rts.append(by_n[n]["translation_ratio"])
        if rts:
            mean = sum(rts) / len(rts)
            sd = math.sqrt(sum((x - mean) ** 2 for x in rts) / (len(rts) - 1)) if len(rts) > 1 else None
            means[n] = {"pours": len(rts), "mean": mean, "sd": sd,
                        "standard_error": sd / math.sqrt(len(rts)) if sd is not None else None}
    pour_mean_change = (abs(means[default_steps]["mean"] - means[default_steps // 2]["mean"])
                        if default_steps in means and default_steps // 2 in means else None)
    return {"default_steps_per_exchange": default_steps, "default_comm_step_s": H0,
            "dem_pour_means": {str(k): v for k, v in means.items()},
            "dem_halving_change_of_pour_means": pour_mean_change,
            "limit_step_s": limit, "limit_is": ("the FMU's R_T error passes its tolerance" if limit == bad_fmu else
                                                "a coupled run diverged or passed its energy / force-balance tolerance" if limit == bad_dem else
                                                "the FMU's stable step (refused past it)"),
            "margin": limit / H0, "largest_step_studied_s": largest,
            "fmu_first_step_past_error_tolerance_s": bad_fmu, "dem_first_step_past_tolerance_s": bad_dem,
            "dem_margin": bad_dem / H0 if bad_dem else None,
            "fmu_halving_change_at_default": min(f["runs"], key=lambda r: abs(r["comm_step_s"] - H0))["halved_change"],
            "dem_seed_scatter_at_default": (d.get("seed_scatter") or {}).get("range_at_default"),
            "dem_seed_scatter_at_half": (d.get("seed_scatter") or {}).get("range_at_half"),
            "dem_halving_change_at_default": default_halving}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m validation study hybrid", description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=str(ARCHIVE), help="the study's JSON (default: %(default)s)")
    ap.add_argument("--skip-dem", action="store_true", help="the FMU-only study only (seconds)")
    ap.add_argument("--work", default=str(REPO / "build" / "hybrid-study"), help="the DEM runs' folders")
    ap.add_argument("--resummarise", action="store_true",
                    help="recompute the summary of the archived study from its runs (nothing is rerun)")
    a = ap.parse_args(argv)
    spec = _spec()
    if a.resummarise:
        out = Path(a.out)
        study = json.loads(out.read_text())
        study["summary"] = summarise(study, spec.steps_per_exchange, spec.bed.dt_s)
        study["summary"]["recomputed_at_commit"] = provenance()["commit"]
        out.write_text(json.dumps(study, indent=1) + "\n")
        print(json.dumps(study["summary"], indent=1))
        return 0
    study = {"schema_version": 1, "provenance": provenance(scene=SCENE, command="python -m validation study hybrid", code_hash=study_code_hash()), "spec": spec.as_dict(),
             "scheme": "explicit, staggered (FMU first, DEM force lagged one step): validation/hybrid.py"}
    study["fmu_rft"] = fmu_rft_study(spec)
    if not a.skip_dem:
        study["dem"] = dem_study(spec, Path(a.work), progress=True)
    study["summary"] = summarise(study, spec.steps_per_exchange, spec.bed.dt_s)
    study["provenance"]["load_1min_end"] = os.getloadavg()[0]
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    write_json(out, study)
    print(json.dumps(study["summary"], indent=1))
    print(f"hybrid study written to {out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
