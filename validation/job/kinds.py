"""The scene kinds behind one protocol: each kind's function runs a scene into its folder and returns its
metrics (everything its gates and the report read).  The registry KINDS is the one place a kind is named."""
from __future__ import annotations

import time
from pathlib import Path

import pandas as pd

from rft_model.calibrate import PAPER_RT_45FJ
from validation.analysis import against, dem_facts, pareto
from validation.analysis.fidelities import compare_burrow, compare_drag
from validation.records import dem_archive
from validation.records.atomic import write_json
from validation.run import coupled
from validation.run import fidelities as runners
from validation.spec.scenes import Scene
from validation.studies import claims, cost, dem_check
from validation.studies import dem_reference as dem_reference_study
from validation.studies import rft_predictions as rp

#: The runner of each (kind, fidelity) of the fidelity scenes (foot-drag, burrow).
RUNNERS = {("foot-drag", "rft"): runners.rft_drag, ("foot-drag", "dem"): runners.dem_drag,
           ("burrow", "rft"): runners.rft_burrow, ("burrow", "fmu"): runners.fmu_burrow}


def rft_predictions(scene: Scene, out_dir: Path, progress: bool, fresh: bool = False) -> dict:
    """The RFT fidelity's predictions for the published scenes (work map, stage forces, translation
    ratios, the mobilisation calibration) as CSVs in out_dir; returns their figures (the scene's metrics).
    They depend only on the code and the calibration: read from the one cache while neither changed
    (studies.rft_predictions.scene), the original computation's wall time kept beside this run's."""
    t0 = time.perf_counter()
    res, reused = rp.scene(refresh=fresh)
    for name, text in res["csv"].items():
        (out_dir / f"{name}.csv").write_text(text)
    rft = {"wall_s": time.perf_counter() - t0, "cached": int(reused), "run_wall_s": res["wall_s"]}
    return {**res["metrics"], "reused": ["rft-predictions"] if reused else [], "per_fidelity": {"rft": rft}}


def dem_reference(scene: Scene, out_dir: Path, progress: bool, fresh: bool = False) -> dict:
    """The archived DEM reference set (validation/reference-data/dem, built by make dem-reference), read
    without rerunning LIGGGHTS: its facts recomputed from the archived tables by today's analysis code, the
    comparison with the experiment, and how many archived runs are stale (their decks or parameters changed).
    Beside it, what the report draws of the archive: every reference pour's theta(x)
    (dem_reference_theta.json), every run's top views of the foot or None (dem_reference_views.json), the DEM check of the calibrated law (dem_check.json) and the corrected claims
    (claims.json, validation.studies.claims).  The DEM fidelity
    counts as cached, with the archived runs' own wall time."""
    t0 = time.perf_counter()
    summary = dem_archive.summarise(dem_archive.ARCHIVE_DIR)
    write_json(out_dir / "dem_reference_summary.json", summary)
    write_json(out_dir / "dem_reference_theta.json", dem_reference_study.theta_histories(summary))
    write_json(out_dir / "dem_reference_views.json", dem_reference_study.foot_views(summary))
    check, reused = dem_check.result_reused(refresh=fresh)
    write_json(out_dir / "dem_check.json", check)
    # the claims the archive corrects (studies.claims), figures and sentences, for the report's section
    facts = claims.facts()
    write_json(out_dir / "claims.json", {"facts": facts, "sentences": [list(c) for c in claims.sentences(facts)]})
    metrics = dem_facts.harness_metrics(summary)
    runs = [r["provenance"] for c in summary["cases"] for r in c["runs"]]
    run_wall = sum(r["wall_s"] for r in runs)
    dates = sorted(r["started_utc"] for r in runs if r.get("started_utc"))
    engines = sorted({str(r.get("liggghts_version")) for r in runs})
    commits = sorted({r["commit"] for r in runs if r.get("commit")})
    made_by = {"run_utc": f"{dates[0]} to {dates[-1]}" if dates else None,
               "run_commit": ", ".join(commits) if commits else None,
               "engine": ", ".join(engines) if engines else None, "archived_runs": len(runs)}
    metrics.update(scene="dem_reference", kind="dem-reference", reused=["dem-check"] if reused else [],
                   dem_check={"status": check["analysis"]["status"], "case": check["analysis"].get("case"),
                              "seeds": len(check["analysis"].get("seeds", [])),
                              "mean_abs_force_E_N": check.get("mean_abs_force_E_N")},
                   per_fidelity={"dem": {"wall_s": time.perf_counter() - t0, "cached": 1, "run_wall_s": run_wall,
                                         **{k: v for k, v in made_by.items() if v is not None}}})
    return metrics


def cost_ladder(scene: Scene, out_dir: Path, progress: bool, fresh: bool = False) -> dict:
    """A cost ladder (validation.studies.cost): its points (fresh RFT and FMU runs, archived DEM runs) with cost and
    error, the Pareto front and its figure's panels (analysis.pareto.panels); the points' table as pareto.csv."""
    t0 = time.perf_counter()
    metrics = cost.ladder(scene.ladder)
    rows = [{"fidelity": p["fidelity"], "setting": p["setting"], "wall_s": p["wall_s"], "cpu_s": p["cpu_s"],
             "peak_rss_mb": p["peak_rss_mb"], "fresh": p["fresh"], "stale": p["stale"],
             "error_vs_finest_dem": pareto.scalar_reversal(p) if scene.ladder == "reversal" else None,
             "error_vs_published": (pareto.scalar_published(p) if scene.ladder == "reversal"
                                    else pareto.scalar_burrow(p))} for p in metrics["pareto"]]
    pd.DataFrame(rows).to_csv(out_dir / "pareto.csv", index=False)
    fids = sorted({p["fidelity"] for p in metrics["pareto"]})
    metrics.update(scene=scene.name, kind="cost", checks=cost.checks(metrics), panels=pareto.panels(metrics),
                   per_fidelity={f: {"wall_s": sum(p["wall_s"] for p in metrics["pareto"] if p["fidelity"] == f),
                                     **({"cached": 1, "run_wall_s": sum(p["wall_s"] for p in metrics["pareto"]
                                                                         if p["fidelity"] == f)}
                                        if not any(p["fresh"] for p in metrics["pareto"] if p["fidelity"] == f)
                                        else {})} for f in fids})
    metrics["wall_s_total"] = time.perf_counter() - t0
    return metrics


def fidelity_scene(scene: Scene, out_dir: Path, progress: bool, fresh: bool = False) -> dict:
    """A foot-drag or burrow scene: each fidelity's table as <fidelity>.csv, then the fidelities against
    each other and against the published points and lab data sets."""
    dfs, summary = {}, {"scene": scene.name, "kind": scene.kind, "design": scene.design,
                        "description": scene.description, "stroke_mm": scene.stroke_mm, "per_fidelity": {}}
    for fid in scene.fidelities:
        fn = RUNNERS[(scene.kind, fid)]
        df = fn(scene, out_dir / "dem", progress=progress, fresh=fresh) if fid == "dem" else fn(scene)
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
    return summary


def hybrid_burrow(scene: Scene, out_dir: Path, progress: bool, fresh: bool = False) -> dict:
    return coupled.scene_metrics(scene, out_dir, progress=progress)


#: kind -> the function that runs a scene of that kind (validation.spec.scenes.KINDS names the same kinds).
KINDS = {"foot-drag": fidelity_scene, "burrow": fidelity_scene, "rft-predictions": rft_predictions,
         "dem-reference": dem_reference, "cost": cost_ladder, "hybrid-burrow": hybrid_burrow}


def run(scene: Scene, out_dir: Path, progress: bool = True, fresh: bool = False) -> dict:
    """Run and compare one scene into out_dir (its CSVs and comparison.json); returns the scene's metrics.
    fresh: a DEM run is made again even when the DEM run cache holds it."""
    out_dir.mkdir(parents=True, exist_ok=True)
    metrics = KINDS[scene.kind](scene, out_dir, progress, fresh)
    write_json(out_dir / "comparison.json", metrics)
    return metrics
