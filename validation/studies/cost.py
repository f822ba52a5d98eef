"""What accuracy costs in time: one scene at every fidelity and setting, each point's cost beside its error,
and the Pareto front.

The derivation and the choices behind it: docs/dem.md, section validation.studies.cost.
"""
from __future__ import annotations

import json
import math as m
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from rft_model.dem_law import CalibrationMissing, load_calibration, predict
from rft_model.designs import DESIGNS, design
from rft_model.forces import stage_path
from rft_model.locomotion import burrow
from rft_model.references import published, value
from validation.analysis.compare import REVERSAL_WINDOW_MM
from validation.analysis.dem_facts import run_facts
from validation.analysis.pareto import (
    BURROW_RT_ID,
    GRID_STEP_MM,
    REVERSAL_FACTS,
    curve_errors,
    drag_curve,
    on_grid,
    pareto_front,
    published_errors,
    scalar_burrow,
    scalar_published,
    scalar_reversal,
)
from validation.paths import REPO, SCENE_DIR
from validation.records import dem_archive
from validation.records.atomic import write_json
from validation.records.hybrid_archive import load
from validation.run.fidelities import FMU_PATHS
from validation.run.lifecycle import Child
from validation.spec import plans
from validation.spec.dem import FootScene
from validation.spec.ladders import load_ladder
from validation.spec.scenes import LADDERS
from validation.studies.hybrid_study import DEM_HALVING_TOL

REVERSAL, BURROW = load_ladder("reversal"), load_ladder("burrow-30mm")
#: The archived heavy coupled scenes on the burrower ladder (validation.records.hybrid_archive), finest first.
COUPLED_SCENES = BURROW["coupled_scenes"]
#: The FMU's communication steps on the burrower ladder, as fractions of the drive period.
FMU_STEPS_PER_PERIOD = BURROW["fmu_steps_per_period"]
#: The mobilisation length of the ladders' second RFT rung: the shipped mobilised burrower scene's (one source).
MOBILISED_SCENE = SCENE_DIR / "45FJ_burrow_100mm_mobilised.json"


def finest_dem_case() -> plans.Case:
    """The finest DEM of the reversal ladder: the reference case the plans flag for the ladder's design
    (several pours; validation.spec.plans.reference_case), so a rebuilt reference takes over by its flag."""
    return plans.reference_case(REVERSAL["finest_dem_design"])


#: The legs of the reference drag the reversal ladder compares: the opening and the closing through the
#: loading reversal (a reference drag with a further leg, the closed-fold reference's reopening leg, is read
#: over these two only, like every other point of the ladder).
LADDER_LEGS = 2


def mobilisation_mm() -> float:
    return float(json.loads(MOBILISED_SCENE.read_text())["effects"]["mobilisation_mm"])


def _rft_reversal_table(mobilisation_m: float) -> pd.DataFrame:
    """rft_model's stage path along the reference drag, as a DEM-format table (so that the facts come from
    the one definition each in validation.studies.dem_reference.run_facts)."""
    sc = finest_dem_case().scene
    foot = sc.foot.with_(depth_m=sc.foot_top_depth_m + 0.5 * sc.foot.h_m, hinge_offset_m=sc.gap)
    legs = sc.legs[:LADDER_LEGS]
    total = sum(legs)
    n = int(round(total * 1e3 / 0.25)) + 1
    p = stage_path(foot, "reversal", total, n=n, reverse_at_m=legs[0], mobilisation_m=mobilisation_m,
                   theta_start_rad=m.radians(sc.theta_start))
    s_mm = p["x_m"] * 1e3
    leg = (s_mm > legs[0] * 1e3 + 1e-9).astype(int)
    direction = np.where(leg == 0, sc.first_dir, -sc.first_dir)
    th = np.degrees(p["theta_rad"])
    return pd.DataFrame({"displacement_mm": s_mm, "leg": leg, "theta_left_deg": th, "theta_right_deg": th,
                         "force_x_total_N": -direction * p["force_pair_N"]})


def _work(spec: dict) -> dict:
    """One fresh point's computation (in the child): its result without the timing."""
    if spec["ladder"] == "reversal":
        case = finest_dem_case()
        table = _rft_reversal_table(spec["mobilisation_mm"] * 1e-3)
        facts = run_facts(table, case.scene)
        return {"table": table.to_dict(orient="list"), "facts": facts}
    period = value(BURROW["period_reference"])
    foot, stroke_m, cycles = design(BURROW["design"]), BURROW["stroke_mm"] / 1000.0, BURROW["n_cycles"]
    if spec["fidelity"] == "rft" and spec.get("law") == "dem-calibrated":
        r, extra = predict(foot, stroke_m, period)
        return {"translation_ratio": r.translation_ratio, "translation_ratio_u": extra["translation_ratio_u"]}
    if spec["fidelity"] == "rft":
        r = burrow(foot, stroke_m, period, mobilisation_m=spec["mobilisation_mm"] * 1e-3, n_cycles=cycles)
        return {"translation_ratio": r.translation_ratio}
    from fmpy import simulate_fmu
    res = simulate_fmu(str(FMU_PATHS[2]), start_time=0.0, stop_time=cycles * period, output_interval=period / spec["steps_per_period"],
                       start_values={"design": 1 + _design_index(BURROW["design"]), "stroke_m": stroke_m, "period_s": period},
                       output=["translation_ratio"])
    return {"translation_ratio": float(res["translation_ratio"][-1])}


def _design_index(name: str) -> int:
    return list(DESIGNS).index(name)


def point_main(spec_path: str, out_path: str) -> int:
    """The child's entry point: run one point, write its result with the wall and CPU time of the work."""
    spec = json.loads(Path(spec_path).read_text())
    t0, c0 = time.perf_counter(), time.process_time()
    result = _work(spec)
    result.update(wall_s=time.perf_counter() - t0, cpu_s=time.process_time() - c0)
    write_json(Path(out_path), result, indent=None)
    return 0


def run_fresh(spec: dict, timeout_s: float = 600.0) -> dict:
    """Run one point in a child process; its result with wall_s, cpu_s (the work's) and peak_rss_mb (the
    child's)."""
    with tempfile.TemporaryDirectory(prefix="cost-point-") as tmp:
        sp, op = Path(tmp) / "spec.json", Path(tmp) / "out.json"
        sp.write_text(json.dumps(spec))
        child = Child([sys.executable, "-m", "validation.studies.cost", str(sp), str(op)], cwd=str(REPO),
                      stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        try:
            rc = child.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            child.kill()
            raise RuntimeError(f"cost point {spec} exceeded {timeout_s:g} s") from None
        except BaseException:
            child.kill()
            raise
        err = child.proc.stderr.read().decode(errors="replace").strip() if child.proc.stderr else ""
        if rc != 0 or not op.exists():
            raise RuntimeError(f"cost point {spec} failed (status {rc}): {err.splitlines()[-1:] or ''}")
        out = json.loads(op.read_text())
    out["peak_rss_mb"] = child.peak_rss_mb
    return out


def _finest(archive: Path):
    """The finest DEM's mean curve on the grid, its pours' curves, and the reversal's path position."""
    case = finest_dem_case()
    curves = []
    for seed in case.seeds:
        folder = dem_archive.run_dir(archive, case, seed)
        if (folder / "table.csv.gz").exists():
            curve = drag_curve(dem_archive.read_archived_table(folder), case.scene.first_dir)
            curves.append(curve[curve["leg"] < LADDER_LEGS])
    if not curves:
        return None, [], case
    hi = min(c["s_mm"].max() for c in curves)
    grid = np.arange(0.0, hi + 1e-9, GRID_STEP_MM)
    gridded = [on_grid(c, grid) for c in curves]
    mean = pd.DataFrame({"s_mm": grid, **{k: np.mean([g[k] for g in gridded], axis=0)
                                           for k in ("theta_deg", "resistance_N")}})
    return mean, gridded, case


def _dem_points(summary: dict, archive: Path, finest: pd.DataFrame, pours: list, reversal_mm: float,
                fin: plans.Case) -> list[dict]:
    """Every archived DEM case of the reference drag (45-FJ reversal, buried) as a ladder point (``fin``: the
    finest DEM's case)."""
    planned = {c.name: c for c in plans.summary_cases()}
    # the seed scatter as the error bar: the sd over the finest case's pours of each pour's error against
    # their mean (for one pour of a coarser case the same spread is what a second pour would show)
    floor = [curve_errors(p, finest, reversal_mm) for p in pours]
    points = []
    for c in summary["cases"]:
        if not (c["design"] == fin.scene.design_name and c["drag"] == fin.scene.drive and c["depth"] == fin.depth
                and c["study"] in REVERSAL["dem_studies"]):
            continue
        case = planned[c["name"]]
        if c["name"] == fin.name:
            err = {k: {w: float(np.mean([f[k][w] for f in floor])) for w in ("reversal", "steady", "all")}
                   for k in ("theta_rms_deg", "force_rms_N")}
            note = "reference set (the finest)"
        else:
            gridded = [on_grid(drag_curve(dem_archive.read_archived_table(dem_archive.run_dir(archive, case, r["seed"])),
                                          case.scene.first_dir), finest["s_mm"].to_numpy()) for r in c["runs"]]
            mean = pd.DataFrame({"s_mm": finest["s_mm"], **{k: np.mean([g[k] for g in gridded], axis=0)
                                                             for k in ("theta_deg", "resistance_N")}})
            err = curve_errors(mean, finest, reversal_mm)
            note = c["note"] or "reference drag"
        facts = {k: (c["facts"].get(k) or {}).get("mean") for k, _ in REVERSAL_FACTS}
        prov = [r["provenance"] for r in c["runs"]]
        cpu = [p.get("cpu_s") for p in prov]
        rss = [p.get("peak_rss_mb") for p in prov]
        points.append({
            "fidelity": "dem", "setting": f"d{c['grain_d_mm']:g} mm, {note}", "case": c["name"],
            "grain_d_mm": c["grain_d_mm"], "n_pours": c["n_seeds"], "ranks": c["ranks"],
            "wall_s": c["wall_s"]["mean"],
            "cpu_s": float(np.mean(cpu)) if all(x is not None for x in cpu) else None,
            "peak_rss_mb": float(np.max(rss)) if all(x is not None for x in rss) else None,
            "error": {"vs_finest_dem": err, "vs_published": published_errors(facts)},
            "error_bar": {k: float(np.std([f[k]["all"] for f in floor], ddof=1)) if len(floor) > 1 else None
                          for k in ("theta_rms_deg", "force_rms_N")},
            "fresh": False, "stale": c["stale_runs"] > 0,
            "note": ("its error against the finest is the mean over its pours of each pour's RMS difference "
                     "from their mean (the seed scatter)") if c["name"] == fin.name else
                    f"mean of {c['n_seeds']} pour(s)",
            "ran_utc": [p.get("started_utc") for p in prov],
        })
    return points


#: The library-loop hinge's stability tolerance, in the finest DEM's seed scatters (its ladder's
#: hinge_stability_why says why).
STABILITY_SCATTER_FACTOR = REVERSAL["hinge_stability_scatter_factor"]


def hinge_stability(summary: dict, archive: Path, floor_theta_deg: float | None) -> dict:
    """The library-loop hinge at each coupling interval of the ladder against the deck hinge at the same
    grain: RMS differences of angle and resistance, its wall time as a ratio, and whether
    it stays within the tolerance; the default interval's margin to the largest stable one."""
    planned = {c.name: c for c in plans.plan("all")}
    lib = [c for c in planned.values() if c.study == "ladder" and c.scene.hinge != "deck"]
    if not lib:
        return {}
    grain = lib[0].bed.grain_d_m
    deck = next((c for c in planned.values() if c.study == "grain" and abs(c.bed.grain_d_m - grain) < 1e-12), None)
    cases = {c["name"]: c for c in summary["cases"]}
    tol = STABILITY_SCATTER_FACTOR * floor_theta_deg if floor_theta_deg else None
    out = {"deck_case": deck.name if deck else None, "tolerance_theta_rms_deg": tol, "rows": [],
           "default_steps_per_call": FootScene.steps_per_call}
    if deck is None or deck.name not in cases:
        out["note"] = "the deck hinge's run at this grain is not archived yet"
        return out

    def mean_curve(case):
        c = cases[case.name]
        curves = [drag_curve(dem_archive.read_archived_table(dem_archive.run_dir(archive, case, r["seed"])), case.scene.first_dir)
                  for r in c["runs"]]
        hi = min(x["s_mm"].max() for x in curves)
        grid = np.arange(0.0, hi + 1e-9, GRID_STEP_MM)
        g = [on_grid(x, grid) for x in curves]
        return pd.DataFrame({"s_mm": grid, **{k: np.mean([x[k] for x in g], axis=0)
                                              for k in ("theta_deg", "resistance_N")}})
    ref = mean_curve(deck)
    rev = deck.scene.legs[0] * 1e3
    failed = {f["case"]: f for f in summary.get("failed_runs") or []}
    for case in sorted(lib, key=lambda c: c.scene.steps_per_call):
        row = {"case": case.name, "steps_per_call": case.scene.steps_per_call}
        if case.name not in cases and case.name in failed:
            # a run that stopped itself (e.g. grains left the box) says nothing about the angle's coupling error:
            # neither stable nor unstable
            row.update(status=f"failed: {failed[case.name]['error']}", stable=None)
        elif case.name not in cases:
            row["status"] = "not archived"
        else:
            e = curve_errors(mean_curve(case), ref, rev)
            row.update(status="archived", theta_rms_deg=e["theta_rms_deg"]["all"], force_rms_N=e["force_rms_N"]["all"],
                       wall_over_deck=cases[case.name]["wall_s"]["mean"] / cases[deck.name]["wall_s"]["mean"],
                       stable=(e["theta_rms_deg"]["all"] <= tol) if tol else None)
        out["rows"].append(row)
    stable = [r["steps_per_call"] for r in out["rows"] if r.get("stable")]
    unstable = [r["steps_per_call"] for r in out["rows"] if r.get("stable") is False]
    out["largest_stable_steps"] = max(stable) if stable else None
    out["smallest_unstable_steps"] = min(unstable) if unstable else None
    if stable:
        out["default_margin"] = max(stable) / out["default_steps_per_call"]
    return out


def reversal_ladder(archive: Path | None = None) -> dict:
    archive = Path(archive or dem_archive.ARCHIVE_DIR)
    summary = dem_archive.summarise(archive)
    finest, pours, case = _finest(archive)
    reversal_mm = case.scene.legs[0] * 1e3
    points = []
    for label, dm in (("paper law", 0.0), (f"paper law, mobilisation {mobilisation_mm():g} mm", mobilisation_mm())):
        r = run_fresh({"ladder": "reversal", "fidelity": "rft", "mobilisation_mm": dm})
        table = pd.DataFrame(r["table"])
        err = {"vs_finest_dem": curve_errors(drag_curve(table, case.scene.first_dir), finest, reversal_mm)
               if finest is not None else None,
               "vs_published": published_errors(r["facts"])}
        points.append({"fidelity": "rft", "setting": label, "wall_s": r["wall_s"], "cpu_s": r["cpu_s"],
                       "peak_rss_mb": r["peak_rss_mb"], "error": err, "fresh": True, "stale": False,
                       "note": "rft_model's kinematics are the paper's fits to the experiment's opening and closing "
                               "(Sec. 3.3.1): its angle facts meet the published points by construction"})
    floor_theta = None
    if finest is not None:
        points += _dem_points(summary, archive, finest, pours, reversal_mm, case)
        floor_theta = float(np.mean([curve_errors(p, finest, reversal_mm)["theta_rms_deg"]["all"] for p in pours]))
    return {"ladder": "reversal", "points": points, "finest_dem": case.name,
            "finest_dem_pours": len(pours), "reversal_mm": reversal_mm, "window_mm": REVERSAL_WINDOW_MM,
            "front": pareto_front(points, scalar_reversal),
            "front_vs_published": pareto_front(points, scalar_published),
            "cost_effects_closing_drag": summary.get("cost_study", []),
            "library_hinge_stability": hinge_stability(summary, archive, floor_theta),
            "convergence": summary.get("grain_study", {})}


def burrow_ladder() -> dict:
    ref = published(BURROW_RT_ID)
    points = []
    for label, dm in (("paper law", 0.0), (f"paper law, mobilisation {mobilisation_mm():g} mm", mobilisation_mm())):
        r = run_fresh({"ladder": "burrow-30mm", "fidelity": "rft", "mobilisation_mm": dm})
        points.append(_burrow_point("rft", label, r, ref))
        if dm:
            points[-1]["note"] = (f"d_m {dm:g} mm is the shipped mobilised scene's round value, from neither DEM nor an "
                                  "R_T: no single d_m meets the robot's R_T at both strokes, so this "
                                  "point's closeness at 30 mm is not a prediction; the calibrated law's is")
    for k in FMU_STEPS_PER_PERIOD:
        r = run_fresh({"ladder": "burrow-30mm", "fidelity": "fmu", "steps_per_period": k})
        points.append(_burrow_point("fmu", f"FMI 2.0 through fmpy, communication step T/{k}", r, ref))
    missing = []
    try:
        load_calibration()
        r = run_fresh({"ladder": "burrow-30mm", "fidelity": "rft", "law": "dem-calibrated"})
        points.append({**_burrow_point("rft", "DEM-calibrated law", r, ref),
                       "error_bar": ({"translation_ratio_pct": 100.0 * r["translation_ratio_u"]}
                                     if r["translation_ratio_u"] is not None else None)})
    except CalibrationMissing:
        missing.append("rft_model's DEM-calibrated law (its calibration runs are not all archived: make dem-reference, "
                       "then make dem-calibration)")
    coupled = sorted((rec for rec in load() if rec["scene"] in COUPLED_SCENES),
                     key=lambda rec: COUPLED_SCENES.index(rec["scene"]))
    for rec in coupled:
        m, prov = rec["metrics"], rec["provenance"]
        cost = m.get("cost") or {}
        points.append({**_burrow_point("hybrid", f"coupled, front pair in DEM, {m.get('steps_per_exchange', '?')} "
                                       "DEM steps per exchange", {"wall_s": cost.get("wall_s") or prov.get("wall_s"),
                                                                 "cpu_s": cost.get("child_cpu_s"),
                                                                 "peak_rss_mb": cost.get("child_peak_rss_mb"),
                                                                 "translation_ratio": m["translation_ratio"]}, ref),
                       "fresh": False, "stale": rec["freshness"] == "stale", "scene": rec["scene"],
                       "note": f"archived run of {rec['scene']} (make hybrid-heavy)"})
    for name in COUPLED_SCENES:
        if not any(rec["scene"] == name for rec in coupled):
            missing.append(f"the coupled burrower {name} (not archived: make hybrid-heavy)")
    _against_finest_coupled(points, coupled)
    # from the archived runs whatever their freshness (a stale one fails the stale-points gate on its own)
    rt = {rec["scene"]: rec["metrics"]["translation_ratio"] for rec in coupled}
    halving = {"scenes": list(COUPLED_SCENES), "tolerance": DEM_HALVING_TOL,
               "stale": any(rec["freshness"] != "fresh" for rec in coupled),
               "change": (abs(rt[COUPLED_SCENES[1]] - rt[COUPLED_SCENES[0]])
                          if all(n in rt for n in COUPLED_SCENES) else None)}
    fmu = [p["translation_ratio"] for p in points if p["fidelity"] == "fmu"]
    return {"ladder": "burrow-30mm", "points": points,
            "fmu_translation_ratio_spread": float(max(fmu) - min(fmu)),
            "front": pareto_front(points, scalar_burrow), "not_on_the_ladder_yet": missing,
            "coupled_step_halving": halving}


def _against_finest_coupled(points: list[dict], coupled: list[dict]):
    """The burrower ladder's error against its finest fidelity: every point's R_T against the coupled run at the
    smallest communication step (COUPLED_SCENES[0], grain physics at every reversal), in points of R_T, when that
    run is archived and fresh; its own entry and every point's without it stay None."""
    finest = next((rec for rec in coupled if rec["scene"] == COUPLED_SCENES[0] and rec["freshness"] == "fresh"), None)
    if finest is None:
        return
    rt_ref = finest["metrics"]["translation_ratio"]
    for p in points:
        if p.get("scene") == COUPLED_SCENES[0]:
            continue
        p["error"]["vs_finest_dem"] = {"reference_scene": COUPLED_SCENES[0], "S_pct": 100.0 * p["translation_ratio"],
                                       "D_pct": 100.0 * rt_ref,
                                       "E_points": 100.0 * (p["translation_ratio"] - rt_ref)}


def _burrow_point(fid: str, label: str, r: dict, ref) -> dict:
    rt_pct = 100.0 * r["translation_ratio"]
    return {"fidelity": fid, "setting": label, "wall_s": r["wall_s"], "cpu_s": r["cpu_s"],
            "peak_rss_mb": r["peak_rss_mb"], "translation_ratio": r["translation_ratio"], "fresh": True,
            "stale": False, "error": {"vs_finest_dem": None,
                                      "vs_published": {BURROW_RT_ID: {"S": rt_pct, "D": ref.value, "u_D": ref.tolerance,
                                                                      "E": rt_pct - ref.value}}}}


def checks(metrics: dict) -> dict:
    """Named figures of a ladder for its scene's gates."""
    pts = {p["setting"]: p for p in metrics["pareto"]}
    out = {"n_points": metrics["n_points"], "stale_points": metrics["stale_points"]}
    if metrics["ladder"] == "reversal":
        e = (pts.get("paper law") or {}).get("error", {}).get("vs_finest_dem")
        if e:
            out["rft_paper_force_error_reversal_over_steady"] = e["force_rms_N"]["reversal"] / e["force_rms_N"]["steady"]
        dem = [p for p in metrics["pareto"] if p["fidelity"] == "dem" and p.get("case") != metrics["finest_dem"]
               and p["error"]["vs_finest_dem"]]
        out["n_dem_settings_besides_finest"] = len(dem)
    else:
        out["fmu_translation_ratio_spread"] = metrics["fmu_translation_ratio_spread"]
        rft = pts.get("paper law")
        fmu = [p for p in metrics["pareto"] if p["fidelity"] == "fmu"]
        if rft and fmu:
            out["fmu_minus_rft_translation_ratio_max_abs"] = max(abs(p["translation_ratio"] - rft["translation_ratio"])
                                                                 for p in fmu)
        halving = metrics.get("coupled_step_halving") or {}
        if halving.get("change") is not None:
            out["coupled_step_halving_change"] = halving["change"]
            out["coupled_step_halving_change_over_tolerance"] = halving["change"] / halving["tolerance"]
    return out


def ladder(name: str, archive: Path | None = None) -> dict:
    if name not in LADDERS:
        raise ValueError(f"ladder must be one of {', '.join(LADDERS)}, got {name!r}")
    t0 = time.perf_counter()
    out = reversal_ladder(archive) if name == "reversal" else burrow_ladder()
    out["pareto"] = out.pop("points")
    out["n_points"] = len(out["pareto"])
    out["n_fresh"] = sum(p["fresh"] for p in out["pareto"])
    out["stale_points"] = sum(bool(p.get("stale")) for p in out["pareto"])
    out["ladder_wall_s"] = time.perf_counter() - t0
    return out


if __name__ == "__main__":
    sys.exit(point_main(sys.argv[1], sys.argv[2]))
