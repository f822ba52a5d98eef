"""Run a scene at each of its fidelities and compare them (the harness's core).

foot-drag scenes hold RFT (S) against DEM (D): theta(x) and the resistance per leg, aligned on the
displacement; at the loading reversal the comparison error, the mobilisation length of each, and the
burrower's R_T predicted with the DEM's mobilisation length (the chain DEM -> RFT -> free locomotion).
burrow scenes hold the FMU co-simulation against rft_model, its reference, and report each R_T.
Every fidelity's wall time is recorded: what accuracy costs in time.
"""
from __future__ import annotations

import json
import math
import os
import time
from pathlib import Path

import numpy as np
import pandas as pd

from rft_model.calibrate import PAPER_RT_45FJ
from rft_model.designs import design
from rft_model.kinematics import fit_closing, fit_opening
from rft_model.locomotion import burrow
from rft_model.references import as_records, published

from . import against, runners
from .compare import (REVERSAL_WINDOW_MM, align, closed_angle_deg, error_metrics, fit_ramp_mobilisation,
                      mobilisation_length, opening_distance_mm, reversal_discrepancy, steady_force)
from .output import json_safe
from .scenes import Scene

#: Published DEM/experiment distances (Sec. 4.2) shown beside the fidelities' own (rft_model.references).
PAPER_DISTANCES_MM = {"dem_open_or_close": published("open_close_distance_dem_mm").value,
                      "exp_open_45FJ": published("open_distance_45FJ_mm").value,
                      "exp_close_45FJ": published("close_distance_45FJ_mm").value}
RUNNERS = {("foot-drag", "rft"): runners.rft_drag, ("foot-drag", "dem"): runners.dem_drag,
           ("burrow", "rft"): runners.rft_burrow, ("burrow", "fmu"): runners.fmu_burrow}


def _finite(v):
    return v if isinstance(v, (int, float)) and math.isfinite(v) else None


def _legs(df, leg):
    return df[df.leg == leg]


def compare_drag(scene: Scene, rft: pd.DataFrame, dem: pd.DataFrame) -> dict:
    d = design(scene.design)
    out = {"per_leg": []}
    for leg in sorted(set(rft.leg) & set(dem.leg)):
        r, m = _legs(rft, leg), _legs(dem, leg)
        th = align(r.displacement_mm, r.theta_deg, m.displacement_mm, m.theta_deg)
        fo = align(r.displacement_mm, r.resistance_N, m.displacement_mm, m.resistance_N)
        out["per_leg"].append({"leg": int(leg), "theta_deg": error_metrics(th), "resistance_N": error_metrics(fo)})
    first = _legs(dem, 0)
    rfirst = _legs(rft, 0)
    if scene.drag in ("opening", "reversal"):
        out["opening_distance_mm"] = {
            "dem": _finite(opening_distance_mm(first, d.theta_max_deg) - first.displacement_mm.iloc[0]),
            "rft": _finite(opening_distance_mm(rfirst, d.theta_max_deg) - rfirst.displacement_mm.iloc[0]),
            "paper_dem": PAPER_DISTANCES_MM["dem_open_or_close"], "paper_experiment_45FJ": PAPER_DISTANCES_MM["exp_open_45FJ"]}
        x = (first.displacement_mm - first.displacement_mm.iloc[0]).to_numpy() * 1e-3
        try:
            coeffs, res = fit_opening(x, np.radians(first.theta_deg.to_numpy()), d.theta_max_rad)
            out["dem_opening_fit"] = {"O": coeffs, "rms_residual_deg": math.degrees(res)}
        except (ValueError, RuntimeError) as e:
            out["dem_opening_fit"] = {"error": str(e)}
    if scene.drag in ("closing", "reversal"):
        leg = 0 if scene.drag == "closing" else 1
        m = _legs(dem, leg)
        x = (m.displacement_mm - m.displacement_mm.iloc[0]).to_numpy() * 1e-3
        try:
            coeffs, res = fit_closing(x, np.radians(m.theta_deg.to_numpy()))
            out["dem_closing_fit"] = {"C": coeffs, "rms_residual_deg": math.degrees(res)}
        except (ValueError, RuntimeError) as e:
            out["dem_closing_fit"] = {"error": str(e)}
        out["closed_angle_deg"] = {"dem_end": closed_angle_deg(m),
                                   "rft_end": float(_legs(rft, leg).theta_deg.iloc[-1]), "design_theta_min": d.theta_min_deg}
    if scene.drag == "reversal":
        x_rev = scene.stroke_mm
        r1, m1 = _legs(rft, 1), _legs(dem, 1)
        al = align(r1.displacement_mm, r1.resistance_N, m1.displacement_mm, m1.resistance_N, n=401)
        rev = reversal_discrepancy(al, x_rev, REVERSAL_WINDOW_MM)
        before = steady_force(_legs(dem, 0).resistance_N)
        after = steady_force(m1.resistance_N)
        # resistance is positive against the motion on both legs: the x-force changed sign
        rev["dem_resistance_before_reversal_N"] = before
        rev["dem_resistance_after_reversal_N"] = after
        rev["dem_force_sign_change"] = bool(before > 0 and after > 0)
        lengths = {}
        for name, df in (("dem", dem), ("rft", rft)):
            leg1 = _legs(df, 1)
            lengths[name] = {f"{int(q * 100)}pct": _finite(mobilisation_length(leg1.displacement_mm, leg1.resistance_N,
                                                                                 x_rev, fraction=q))
                             for q in (0.5, 0.8, 0.95)}
        rev["mobilisation_length_mm"] = lengths
        fit = fit_ramp_mobilisation(m1.displacement_mm, m1.resistance_N, x_rev)
        rev["dem_mobilisation_fit"] = {"d_m_mm": _finite(fit["d_m"]), "F_ss_N": _finite(fit["F_ss"]),
                                       "rms_residual_N": _finite(fit["rms_residual"]),
                                       "law": "F = F_ss min(1, s/d_m), rft_model's mobilisation law"}
        dm = rev["dem_mobilisation_fit"]["d_m_mm"]
        if dm is not None and dm > 0:
            rt = {}
            for s_m, paper in sorted(PAPER_RT_45FJ.items()):
                rt[f"{s_m * 1e3:.0f}mm"] = {
                    "rft_with_dem_mobilisation": burrow(design(scene.design), s_m, mobilisation_m=dm * 1e-3).translation_ratio,
                    "paper_45FJ": paper}
            rev["translation_ratio_with_dem_mobilisation"] = rt
        out["reversal"] = rev
    return out


def compare_burrow(rft: pd.DataFrame, fmu: pd.DataFrame) -> dict:
    n = min(len(rft), len(fmu))
    a, b = rft.iloc[:n], fmu.iloc[:n]
    if not np.allclose(a.time_s, b.time_s, rtol=0, atol=1e-9):
        raise ValueError("rft and fmu were not sampled at the same instants")
    errs = {}
    for c in rft.columns:
        if c == "time_s":
            continue
        scale = max(float(np.max(np.abs(a[c]))), 1e-300)
        errs[c] = float(np.max(np.abs(a[c].to_numpy() - b[c].to_numpy())) / scale)
    return {"max_rel_error": errs, "worst": max(errs.values()),
            "translation_ratio": {"rft": rft.attrs["translation_ratio"], "fmu": fmu.attrs["translation_ratio"]}}


def rft_predictions(out_dir: Path) -> dict:
    """The RFT fidelity's predictions for the published scenes (work map, stage forces, translation
    ratios, the mobilisation calibration) as CSVs in out_dir; returns their figures (the scene's metrics)."""
    from rft_model.workmap import PAPER_OPTIMUM_60MM_DEG
    from . import rft_predictions as rp
    t0 = time.perf_counter()
    tables = {}
    grid, opt, wm = rp.work_map_table()
    tables["workmap_grid"], tables["workmap_optimum"] = grid, opt
    tables["stage_forces"] = rp.stage_force_table()
    tables["translation_ratios"] = rt = rp.translation_ratio_table()
    pred = rp.prediction_table(rt)
    tables["prediction"] = rp.prediction_frame(pred)
    tables["effects_45FJ"] = rp.effects_table(rt, pred)
    tables["mobilisation_calibration"] = cal = rp.mobilisation_calibration()
    tables["trajectory_45FJ_100mm"] = rp.trajectory_table()
    kin, kin_meta = rp.kinematics_check()
    tables["designs"] = kin
    for name, df in tables.items():
        df.to_csv(out_dir / f"{name}.csv", index=False)
    ratios = {f"{r.design}_{r.stroke_mm:.0f}mm_dm{r.mobilisation_mm:.0f}mm": float(r.translation_ratio)
              for r in rt.itertuples()}
    # differences from the published points, each published number read from its one home
    diff = {"optimum_theta_max_60mm_deg": wm["optimal_theta_max_at_60mm_deg"] - PAPER_OPTIMUM_60MM_DEG,
            "stroke_60_beats_45_mm": wm["stroke_where_60_beats_45_mm"] - wm["paper_stroke_where_60_beats_45_mm"]}
    for s_m, paper in sorted(PAPER_RT_45FJ.items()):
        diff[f"RT_45FJ_{s_m * 1e3:.0f}mm_rigid_plastic"] = ratios[f"45-FJ_{s_m * 1e3:.0f}mm_dm0mm"] - paper
    calib = {f"{r.stroke_mm:.0f}mm": _finite(float(r.mobilisation_mm_reproducing_it)) for r in cal.itertuples()}
    return {"scene": "rft_predictions", "kind": "rft-predictions", "work_map": wm, "kinematics": kin_meta,
            "published": rp.PUBLISHED, "translation_ratio": ratios, "minus_published": diff,
            "mobilisation_mm_reproducing_published": calib,
            "published_points": against.rft_predictions_block(wm, ratios),
            "published_checks": against.rft_orderings(rt, opt),
            "prediction_table": {k: pred[k] for k in ("calibration", "orderings", "minus_published_points",
                                                     "mobilisation_mm", "compliance_band_n_per_m", "laws")}
                                | {"rows": {f"{r['design']}_{r['stroke_mm']:.0f}mm": r for r in pred["rows"]}},
            "per_fidelity": {"rft": {"wall_s": time.perf_counter() - t0}}}


def dem_reference(out_dir: Path) -> dict:
    """The archived DEM reference set (validation/reference-data/dem, built by make dem-reference), read
    without rerunning LIGGGHTS: its facts recomputed from the archived tables by today's analysis code, the
    comparison with the experiment, and how many archived runs are stale (their decks or parameters changed).
    The DEM fidelity counts as cached, with the archived runs' own wall time."""
    from .dem import reference
    t0 = time.perf_counter()
    summary = reference.summarise(reference.ARCHIVE_DIR)
    (out_dir / "dem_reference_summary.json").write_text(json.dumps(summary, indent=1))
    metrics = reference.harness_metrics(summary)
    run_wall = sum(r["provenance"]["wall_s"] for c in summary["cases"] for r in c["runs"])
    metrics.update(scene="dem_reference", kind="dem-reference",
                   per_fidelity={"dem": {"wall_s": time.perf_counter() - t0, "cached": 1, "run_wall_s": run_wall}})
    return metrics


def cost_ladder(scene: Scene, out_dir: Path) -> dict:
    """A cost ladder (validation.cost): its points (fresh RFT and FMU runs, archived DEM runs) with cost and
    error, and the Pareto front; the points' table as pareto.csv."""
    from . import cost
    t0 = time.perf_counter()
    metrics = cost.ladder(scene.ladder)
    rows = [{"fidelity": p["fidelity"], "setting": p["setting"], "wall_s": p["wall_s"], "cpu_s": p["cpu_s"],
             "peak_rss_mb": p["peak_rss_mb"], "fresh": p["fresh"], "stale": p["stale"],
             "error_vs_finest_dem": cost.scalar_reversal(p) if scene.ladder == "reversal" else None,
             "error_vs_published": (cost.scalar_published(p) if scene.ladder == "reversal"
                                    else cost.scalar_burrow(p))} for p in metrics["pareto"]]
    pd.DataFrame(rows).to_csv(out_dir / "pareto.csv", index=False)
    fids = sorted({p["fidelity"] for p in metrics["pareto"]})
    metrics.update(scene=scene.name, kind="cost", checks=cost.checks(metrics),
                   per_fidelity={f: {"wall_s": sum(p["wall_s"] for p in metrics["pareto"] if p["fidelity"] == f),
                                     **({"cached": 1, "run_wall_s": sum(p["wall_s"] for p in metrics["pareto"]
                                                                         if p["fidelity"] == f)}
                                        if not any(p["fresh"] for p in metrics["pareto"] if p["fidelity"] == f)
                                        else {})} for f in fids})
    metrics["wall_s_total"] = time.perf_counter() - t0
    return metrics


def run(scene: Scene, out_dir: Path, progress: bool = True) -> dict:
    """Run and compare one scene; writes <fidelity>.csv and comparison.json into out_dir; returns the
    scene's metrics (everything its gates and the report read)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    if scene.kind == "dem-reference":
        summary = dem_reference(out_dir)
        (out_dir / "comparison.json").write_text(json.dumps(summary, indent=1, default=float))
        return summary
    if scene.kind == "cost":
        summary = cost_ladder(scene, out_dir)
        (out_dir / "comparison.json").write_text(json.dumps(json_safe(summary), indent=1))
        return summary
    if scene.kind == "hybrid-burrow":
        from . import hybrid
        summary = hybrid.scene_metrics(scene, out_dir, progress=progress)
        (out_dir / "comparison.json").write_text(json.dumps(json_safe(summary), indent=1))
        return summary
    if scene.kind == "rft-predictions":
        summary = rft_predictions(out_dir)
        (out_dir / "comparison.json").write_text(json.dumps(summary, indent=1, default=float))
        return summary
    dfs, summary = {}, {"scene": scene.name, "kind": scene.kind, "design": scene.design,
                        "description": scene.description, "stroke_mm": scene.stroke_mm, "per_fidelity": {}}
    for fid in scene.fidelities:
        fn = RUNNERS[(scene.kind, fid)]
        df = fn(scene, out_dir / "dem", progress=progress) if fid == "dem" else fn(scene)
        dfs[fid] = df
        df.to_csv(out_dir / f"{fid}.csv", index=False)
        summary["per_fidelity"][fid] = {k: v for k, v in df.attrs.items() if isinstance(v, (int, float, str))}
    if scene.kind == "foot-drag" and {"rft", "dem"} <= set(dfs):
        summary["comparison"] = compare_drag(scene, dfs["rft"], dfs["dem"])
    if scene.kind == "burrow":
        if "rft" in dfs:
            summary["translation_ratio_rft"] = dfs["rft"].attrs["translation_ratio"]
            if scene.design == "45-FJ":
                paper = PAPER_RT_45FJ.get(round(scene.stroke_mm * 1e-3, 6))
                summary["paper_translation_ratio"] = paper
                if paper is not None:
                    summary["translation_ratio_rft_minus_paper"] = summary["translation_ratio_rft"] - paper
        if {"rft", "fmu"} <= set(dfs):
            summary["comparison"] = compare_burrow(dfs["rft"], dfs["fmu"])
    # each fidelity against the paper's published points and the lab data sets the scene names
    summary["published_points"] = (against.drag_block(scene, dfs) if scene.kind == "foot-drag"
                                   else against.burrow_block(scene, dfs))
    if scene.references:
        summary["lab_references"] = against.lab_block(scene, dfs, out_dir)
    if scene.kind == "foot-drag" and summary.get("comparison"):
        summary["published_checks"] = against.shape_checks(summary["comparison"])
    summary["warnings"] = against.warnings(scene, summary)
    walls = {f: v.get("wall_s") for f, v in summary["per_fidelity"].items()}
    if "rft" in walls and walls["rft"]:
        summary["wall_s_over_rft"] = {f: w / walls["rft"] for f, w in walls.items() if w}
    (out_dir / "comparison.json").write_text(json.dumps(summary, indent=1, default=float))
    return summary


def scene_entry(scene: Scene, folder: Path, progress: bool = True) -> dict:
    """Run one scene into folder and return its entry of summary.json (status, gates with verdicts,
    metrics, wall time, cache use, effects).  A failed simulation does not raise: its entry has status
    "error", the error line and the log (kept inside folder)."""
    from .dem.runner import LiggghtsError
    from .gates import scene_status, verdict
    folder.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    entry = {"status": "error", "kind": scene.kind, "fidelities": list(scene.fidelities), "gates": [],
             "metrics": {}, "wall_s": None, "cached": False, "effects_simulated": scene.effects_simulated,
             "effects_skipped": scene.effects_skipped, "scene_hash": scene.content_hash,
             "description": scene.description, "heavy": scene.heavy}
    try:
        metrics = run(scene, folder, progress=progress)
    except LiggghtsError as e:
        entry["error"] = e.error_line
        if e.log_path is not None and Path(e.log_path).exists():
            log = Path(e.log_path).resolve()
            try:
                entry["log"] = str(log.relative_to(folder.resolve().parent.parent))
            except ValueError:
                entry["log"] = str(log)
    except (ValueError, RuntimeError, OSError) as e:
        entry["error"] = f"{type(e).__name__}: {e}".splitlines()[0][:500]
    else:
        runs = metrics.get("per_fidelity", {})
        cached = {f: r for f, r in runs.items() if r.get("cached")}
        entry.update(metrics=json_safe(metrics), cached=bool(cached))
        if cached:
            entry["cached_fidelities"] = sorted(cached)
            entry["cached_run_wall_s"] = {f: r.get("run_wall_s") for f, r in cached.items()}
        entry["gates"] = [verdict(g, entry["metrics"]) for g in scene.gates]
        entry["status"] = scene_status(entry["gates"])
    entry["wall_s"] = time.perf_counter() - t0
    entry = json_safe(entry)
    tmp = folder / ".entry.json.tmp"
    tmp.write_text(json.dumps(entry, indent=1))
    os.replace(tmp, folder / "entry.json")
    return entry


# ---------------------------------------------------------------------------------------------------------
# the job: scenes and suites by name, run, gated, recorded, written

SCHEMA_VERSION = 2


def validate(targets: list[str], out="build/validate", jobs: int | None = None, dask: str | None = None,
             history_db=None, compare_history: bool | None = None, progress: bool = True) -> dict:
    """Run the named scenes and suites (or scene files), hold each to its gates, record the run in history
    and write DIR/summary.json and DIR/index.html.  Returns the summary (its "exit_status": 0 every gate
    passed or is a known failure, 1 a gate failed or a figure regressed, 3 a simulation failed).

    Bad input (scenes.SceneError, output.OutputError, both ValueErrors) is raised before anything runs or
    is written.  A SIGINT, SIGTERM or SIGHUP raises lifecycle.Interrupted after every child was stopped and
    the temporary folders removed; nothing is written then.
    """
    import shutil
    import threading

    from . import execute, history, lifecycle, output
    from .dem.runner import CACHE_DIR
    from .gates import exit_status
    from .runners import DEM_RUN_CACHE
    from .scenes import SceneError, select

    history_db = Path(history_db) if history_db is not None else history.DEFAULT_DB
    sel = select(list(targets))
    out = output.check_out(Path(out))
    history.check_db(history_db)
    if jobs is None:
        jobs = os.cpu_count() or 1
    if isinstance(jobs, bool) or not isinstance(jobs, int) or not 1 <= jobs <= 1024:
        raise SceneError(f"--jobs must be an integer in [1, 1024], got {jobs!r}")
    too_wide = [s.name for s in sel.scenes if s.dem_ranks > jobs]
    if too_wide and dask is None:
        raise SceneError(f"scene {too_wide[0]} runs on more MPI ranks than --jobs {jobs} allows")
    compare = sel.compare_history if compare_history is None else compare_history
    lifecycle.sweep_stale(out.parent, DEM_RUN_CACHE, CACHE_DIR)
    main_thread = threading.current_thread() is threading.main_thread()
    previous = lifecycle.install_signal_handlers() if main_thread else {}
    started = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
    # the code that computes the figures is the code at the start: a commit made while a long run goes on
    # must not be written into its record
    prov_start = history.provenance()
    hybrid_hash = None
    if any(s.kind == "hybrid-burrow" for s in sel.scenes):
        from .hybrid_archive import code_hash
        hybrid_hash = code_hash()
    t0 = time.perf_counter()
    tmp = lifecycle.make_temp_dir(out.parent, "validate")
    try:
        scenes = {s.name: s for s in sel.scenes}
        if dask:
            entries = execute.run_dask(list(sel.scenes), tmp, dask, progress=progress)
        else:
            entries = execute.run_local(list(sel.scenes), tmp, jobs, progress=progress)
        summary = {"schema_version": SCHEMA_VERSION, "exit_status": None, "suite": sel.label,
                   "started_utc": started, "compare_history": compare, "scenes": entries,
                   "published_references": as_records()}
        if hybrid_hash is not None:
            summary["hybrid_code_hash_at_start"] = hybrid_hash
        from reports.scene_report import write_figures
        write_figures(tmp, summary)                    # the slow part of the report, before history
        # from here to the folder's swap, a signal waits: the run is recorded and written whole or not at all
        with lifecycle.signals_blocked(collect=True) as held:
            rec = history.record_run(history_db, sel.label, started, time.perf_counter() - t0, entries, scenes,
                                     compare, exit_status, prov_start)
            summary["exit_status"] = rec["exit_status"]
            summary["wall_s"] = time.perf_counter() - t0
            summary["history"] = {"db": str(history_db), "run_id": rec["run_id"], "drift": rec["drift"],
                                  "trend": rec["trend"], "provenance": rec["provenance"],
                                  "regressions": {n: e["regressions"] for n, e in entries.items()
                                                  if e.get("regressions")}}
            summary = json_safe(summary)
            (tmp / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
            from reports.scene_report import write_index
            write_index(tmp, summary)
            output.publish(tmp, out)
        summary["out"] = str(out)
        if held.caught:            # the signal came while the finished run was being written: it stands
            summary["interrupted_after_writing"] = held.caught[0]
        return summary
    finally:
        with lifecycle.signals_blocked():
            if tmp.exists():
                shutil.rmtree(tmp, ignore_errors=True)
        if main_thread:
            lifecycle.restore_signal_handlers(previous)
