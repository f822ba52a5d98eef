"""Command line of the DEM runs (used by mk/dem.mk):

The derivation and the choices behind it: docs/dem.md, section validation.studies.dem_runs.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import replace
from pathlib import Path

import pandas as pd

from rft_model.designs import DEM_BED, design
from rft_model.references import published
from validation.analysis import compare as analysis
from validation.analysis import dem_facts
from validation.paths import BUILD
from validation.records import dem_archive
from validation.records.atomic import json_safe, write_json
from validation.run.liggghts import (
    CorruptBedError,
    LiggghtsError,
    ensure_bed,
    load_run,
    run_scene,
)
from validation.run.lifecycle import Interrupted
from validation.run.meshes import write_foot_meshes
from validation.spec import plans
from validation.spec.dem import TINY_BED, BedSpec, FootScene
from validation.spec.suites import load_suites
from validation.studies import dem_burrower as burrower
from validation.studies import dem_reference as reference

#: Published figures to compare with (Sec. 4.2; rft_model.references).
PAPER_DEM_OPEN_CLOSE_MM = published("open_close_distance_dem_mm").value   # the paper's DEM
PAPER_EXP_OPEN_MM = published("open_distance_45FJ_mm").value              # experiment, 45-FJ, fully open
PAPER_EXP_CLOSE_MM = published("close_distance_45FJ_mm").value            # experiment, 45-FJ, fully closed

#: The smoke run's scene (its one definition: 5 mm grains open slowly from a nearly closed foot, so it starts
#: at 25 deg and is dragged at 40 mm/s over 35 mm per leg, to keep the test suite short).
TINY_SCENE_FILE = "45FJ_reversal_tiny"
#: The suite of the paper-scale runs (Sec. 3.3.2): its scenes are the paper command's.
PAPER_SUITE = "paper"


def smoke_summary(df, scene: FootScene) -> dict:
    """The figures of an opening-then-reversal run (make dem-smoke)."""
    theta_max = scene.foot.theta_max_deg
    leg0 = df[df["leg"] == 0]
    theta_all = df[["theta_left_deg", "theta_right_deg"]]
    out = {
        "design": scene.design_name, "theta_max_deg": theta_max,
        "theta_start_deg": float(analysis.mean_theta_deg(df).iloc[0]),
        "theta_end_of_opening_deg": float(analysis.mean_theta_deg(leg0).iloc[-1]),
        "theta_end_deg": float(analysis.mean_theta_deg(df).iloc[-1]),
        "theta_overshoot_deg": float(max(0.0, theta_all.to_numpy().max() - theta_max)),
        "opening_distance_mm": analysis.opening_distance_mm(leg0, theta_max),
        "n_spheres": int(df.attrs["n_spheres"]), "wall_s": df.attrs["wall_s"],
        "particle_steps_per_s": df.attrs["particle_steps_per_s"], "steps": df.attrs["steps"],
        "drive_particle_steps_per_s": df.attrs["drive_particle_steps_per_s"],
        "dt_s": df.attrs["dt_s"], "stroke_mm": scene.stroke_m * 1e3, "speed_mm_s": scene.speed_m_s * 1e3,
    }
    out.update(analysis.reversal_figures(df))
    return out


def cmd_smoke(args) -> int:
    out = Path(args.out)
    t0 = time.monotonic()
    scene, tiny_bed = plans.shipped_dem_scene(TINY_SCENE_FILE)
    bed = ensure_bed(tiny_bed, timeout_s=args.timeout)
    df = run_scene(scene, tiny_bed, out / "reversal", timeout_s=args.timeout)
    summary = smoke_summary(df, scene)
    summary["bed_key"] = bed.folder.name
    summary["total_wall_s"] = time.monotonic() - t0
    write_json(out / "summary.json", summary)
    print(json.dumps(json_safe(summary), indent=1))
    return 0


def paper_scenes() -> tuple[dict[str, FootScene], BedSpec]:
    """The DEM runs of the paper suite's scenes (validation/suites.json; Sec. 3.3.2: 10 cm at 20 mm/s), named
    <design>_<drive>, and their one bed."""
    runs = {}
    for name in load_suites()[PAPER_SUITE]["scenes"]:
        foot, bed = plans.shipped_dem_scene(name)
        runs[f"{foot.design_name}_{foot.drive}"] = (foot, bed)
    beds = {bed for _, bed in runs.values()}
    if len(beds) != 1:
        raise ValueError(f"the {PAPER_SUITE} suite's scenes must share one DEM bed, got {len(beds)}")
    return {k: foot for k, (foot, _) in runs.items()}, beds.pop()


def paper_row(name: str, scene: FootScene, df) -> dict:
    theta_max = scene.foot.theta_max_deg
    row = {"scene": name, "design": scene.design_name, "drive": scene.drive, "n_spheres": df.attrs["n_spheres"],
           "wall_s": df.attrs["wall_s"], "particle_steps_per_s": df.attrs["particle_steps_per_s"],
           "steps": df.attrs["steps"], "dt_s": df.attrs["dt_s"],
           "drive_particle_steps_per_s": df.attrs["drive_particle_steps_per_s"],
           "theta_start_deg": float(analysis.mean_theta_deg(df).iloc[0]),
           "theta_end_deg": float(analysis.mean_theta_deg(df).iloc[-1]),
           "theta_max_reached_deg": float(df[["theta_left_deg", "theta_right_deg"]].to_numpy().max()),
           "force_x_total_end_N": analysis.end_force(df)}
    leg0 = df[df["leg"] == 0]
    if scene.drive in ("opening", "reversal"):
        row["opening_distance_mm"] = analysis.opening_distance_mm(leg0, theta_max)
    if scene.drive == "closing":
        row["closing_distance_mm"] = analysis.closing_distance_mm(df)
        row["closed_angle_deg"] = analysis.closed_angle_deg(df)
    if scene.drive == "reversal":
        row.update(analysis.reversal_figures(df))
        leg1 = df[df["leg"] == 1]
        if not leg1.empty:
            row["closing_distance_after_reversal_mm"] = (analysis.closing_distance_mm(leg1)
                                                         - float(leg0["displacement_mm"].iloc[-1]))
            row["closed_angle_after_reversal_deg"] = analysis.closed_angle_deg(leg1)
    return row


def cmd_paper(args) -> int:
    out = Path(args.out)
    scenes, bed = paper_scenes()
    t0 = time.monotonic()
    cached = ensure_bed(bed, ranks=args.ranks, timeout_s=args.timeout)
    if args.only:
        scenes = {k: v for k, v in scenes.items() if k in args.only.split(",")}
    rows, errors = {}, {}
    summary_path = out / "summary.json"

    def one(item):
        name, scene = item
        try:
            if args.summarise:
                df = load_run(out / name)
            else:
                df = run_scene(scene, bed, out / name, ranks=args.ranks, timeout_s=args.timeout)
            rows[name] = paper_row(name, scene, df)
        except (LiggghtsError, OSError) as exc:
            errors[name] = str(exc)
        write_json(summary_path, summarise_paper(bed, cached, rows, errors, time.monotonic() - t0))

    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        list(pool.map(one, scenes.items()))
    summary = summarise_paper(bed, cached, rows, errors, time.monotonic() - t0)
    write_json(summary_path, summary)
    pd.DataFrame(list(rows.values())).to_csv(out / "summary.csv", index=False)
    print(json.dumps(json_safe(summary), indent=1))
    return 1 if errors else 0


def summarise_paper(bed, cached, rows, errors, wall_s) -> dict:
    closed = {n: rows[f"{n}_closing"].get("closed_angle_deg") for n in ("45-FJ", "45-noFJ") if f"{n}_closing" in rows}
    return {
        "bed": {"spec": bed.as_dict(), "key": cached.folder.name, "n_spheres": cached.n_spheres,
                "surface_z_m": cached.surface_z_m, "build_wall_s": cached.manifest.get("build_wall_s"),
                "note": "10,000 spheres of 4 mm ('2 mm' of Sec. 3.3.2 read as the radius): 2 mm spheres would "
                        "fill the 20 x 10 cm box only 3.5 mm deep (see DemBed.paper_reading_grain_diameter_m)"},
        "paper": {"dem_open_or_close_mm": PAPER_DEM_OPEN_CLOSE_MM, "experiment_open_mm": PAPER_EXP_OPEN_MM,
                  "experiment_close_mm": PAPER_EXP_CLOSE_MM, "source": "Kim et al. 2023, Sec. 4.2"},
        "runs": rows, "errors": errors, "closed_angle_deg": closed,
        "no_fj_closes_at_larger_angle": (closed["45-noFJ"] > closed["45-FJ"]) if len(closed) == 2 else None,
        "total_wall_s": wall_s,
    }


BENCH_KEYS = ("wall_s", "particle_steps_per_s", "n_spheres", "steps", "drive_s", "drive_steps",
              "drive_particle_steps_per_s")


def cmd_bench(args) -> int:
    """Particle-steps/s on 1 and 2 ranks (paper-reading bed, a short opening), with the active zone, and the
    library-loop hinge's cost against the in-deck hinge, all measured in this one invocation."""
    out = Path(args.out)
    bed = BedSpec.paper_reading()
    ensure_bed(bed, timeout_s=args.timeout)
    stroke = args.stroke_mm * 1e-3
    scene = FootScene(design_name="45-FJ", drive="opening", stroke_m=stroke, settle_time_s=0.01)
    result = {"bed": bed.as_dict(), "stroke_mm": args.stroke_mm, "host_cpus": os.cpu_count()}
    # the same case on 1 then 2 ranks, one after the other; the 1-minute load average before and after each run
    # says what else the machine was running (a speed-up measured beside another job's core is not the code's)
    for ranks in (1, 2):
        load0 = os.getloadavg()[0]
        df = run_scene(scene, bed, out / f"deck_np{ranks}", ranks=ranks, timeout_s=args.timeout)
        result[f"deck_np{ranks}"] = {**{k: df.attrs[k] for k in BENCH_KEYS},
                                     "load_average_1min_start_end": [load0, os.getloadavg()[0]]}
    # the active zone (grains more than 3 d outside the swept volume frozen), same bed, same drag
    df = run_scene(replace(scene, active_margin_m=3 * bed.grain_d_m), bed, out / "deck_np1_active", timeout_s=args.timeout)
    result["deck_np1_active"] = {k: df.attrs[k] for k in BENCH_KEYS}
    result["deck_np1_active"]["n_active"] = int(df.attrs["n_active"])
    result["active_over_full_drive_ratio"] = result["deck_np1_active"]["drive_s"] / result["deck_np1"]["drive_s"]
    df = run_scene(replace(scene, hinge="library-overdamped"), bed, out / "library_np1", timeout_s=args.timeout)
    result["library_np1"] = {k: df.attrs[k] for k in BENCH_KEYS}
    result["library_np1"]["hinge_timing"] = df.attrs.get("hinge_timing")
    result["speedup_2_ranks_drive"] = result["deck_np1"]["drive_s"] / result["deck_np2"]["drive_s"]
    result["speedup_2_ranks_wall"] = result["deck_np1"]["wall_s"] / result["deck_np2"]["wall_s"]
    # cost of the drive (same steps, same spheres): library loop (Python law, one `run 1` per step) / in-deck law
    result["library_over_deck_cost_ratio"] = result["library_np1"]["drive_s"] / result["deck_np1"]["drive_s"]
    result["library_over_deck_wall_ratio"] = result["library_np1"]["wall_s"] / result["deck_np1"]["wall_s"]
    write_json(out / "bench.json", result)
    print(json.dumps(json_safe(result), indent=1))
    return 0


def cmd_run(args) -> int:
    bed = TINY_BED if args.tiny else BedSpec.mixture() if args.mixture else BedSpec.paper_reading()
    if args.grain_d_mm is not None or args.n_spheres is not None:
        bed = replace(bed, grain_d_m=(args.grain_d_mm * 1e-3 if args.grain_d_mm is not None else bed.grain_d_m),
                      n_spheres=(args.n_spheres if args.n_spheres is not None else bed.n_spheres))
    if args.dt_fraction is not None:
        bed = replace(bed, dt_fraction=args.dt_fraction)
    if args.seed is not None:
        bed = replace(bed, seed=args.seed)
    scene = FootScene(design_name=args.design, drive=args.drive, stroke_m=args.stroke_mm * 1e-3,
                      speed_m_s=args.speed_mm_s * 1e-3, n_reversals=args.reversals,
                      theta_start_deg=args.theta_start_deg, plates=not args.bare, hinge=args.hinge,
                      vtk_every_m=args.vtk_every_mm * 1e-3)
    df = run_scene(scene, bed, Path(args.out), ranks=args.ranks, timeout_s=args.timeout)
    print(json.dumps(json_safe(paper_row("run", scene, df)), indent=1))
    return 0


def cmd_meshes(args) -> int:
    foot = design(args.design)
    for path in write_foot_meshes(Path(args.dir), foot.l_m, foot.h_m, foot.t_m, foot.w_c_m).values():
        print(path)
    return 0


def cmd_reference(args) -> int:
    archive = Path(args.archive) if args.archive else dem_archive.ARCHIVE_DIR
    if args.max_runs is not None and args.max_runs < 0:
        raise ValueError(f"--max-runs must be a whole number >= 0, got {args.max_runs}")
    if not 1 <= args.jobs <= 64:
        raise ValueError(f"--jobs must be in [1, 64], got {args.jobs}")
    cases = reference.pick_cases(plans.plan(args.plan), tuple(args.case) if args.case else None, args.plan)
    if args.status:
        for case, seed in plans.plan_runs(cases):
            st = dem_archive.archived_status(dem_archive.run_dir(archive, case, seed), case, seed)
            print(f"{st:8s} {case.name} seed {seed}")
        return 0
    summary = reference.build(args.plan, archive, jobs=args.jobs, max_runs=args.max_runs,
                              rerun_stale=args.rerun_stale, timeout_s=args.timeout,
                              retry_failed=args.retry_failed, dask=args.dask,
                              only=tuple(args.case) if args.case else None)
    for c in summary["cases"]:
        f = c["facts"]
        txt = ", ".join(f"{k} {v['mean']:.3g}" + (f" +- {v['sd']:.2g}" if v.get("sd") is not None else "")
                        for k, v in f.items() if v.get("mean") is not None and k in dem_facts.FACT_KEYS[:6])
        print(f"{c['name']}: {c['n_seeds']}/{c['n_seeds_planned']} seeds"
              + (f" ({c['stale_runs']} stale)" if c["stale_runs"] else "") + f": {txt}")
    for f in summary.get("failed_runs", []):
        print(f"{f['case']}: seed {f['seed']} FAILED with today's decks: {f['error']}")
    print(f"summary: {archive / 'summary.json'}")
    return 1 if summary.get("errors") else 0


def cmd_burrower(args) -> int:
    """The whole burrower in DEM (validation.studies.dem_burrower): build, resume or list a plan's runs."""
    if args.max_runs is not None and args.max_runs < 0:
        raise ValueError(f"--max-runs must be a whole number >= 0, got {args.max_runs}")
    if args.sitting_s is not None and not 0.0 <= args.sitting_s <= 1e6:
        raise ValueError(f"--sitting-s must be in [0, 1e6] s, got {args.sitting_s}")
    if args.status:
        for st, name, seed in burrower.plan_status(args.plan, args.archive):
            print(f"{st:11s} {name} seed {seed}")
        return 0
    summary = burrower.build(args.plan, Path(args.archive) if args.archive else None, max_runs=args.max_runs,
                             sitting_s=args.sitting_s, dask=args.dask, rerun_stale=args.rerun_stale)
    for c in summary["cases"]:
        rt, bs = c["translation_ratio"], c["backslip_mm"]
        txt = (f"R_T {rt['mean']:.3f}" + (f" +- {rt['sd']:.3f}" if rt["sd"] is not None else "") +
               f", backslip {bs['mean']:.2f} mm") if rt["mean"] is not None else "no run archived"
        print(f"{c['name']}: {c['n_seeds']}/{c['n_seeds_planned']} seeds: {txt}")
    return 1 if summary.get("errors") else 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m validation dem", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("smoke")
    s.add_argument("--out", default=str(BUILD / "dem-smoke"))
    s.add_argument("--timeout", type=float, default=600.0)
    s = sub.add_parser("paper")
    s.add_argument("--out", default=str(BUILD / "dem-paper"))
    s.add_argument("--jobs", type=int, default=2)
    s.add_argument("--ranks", type=int, default=1)
    s.add_argument("--only", default="", help="comma-separated scene names")
    s.add_argument("--summarise", action="store_true", help="rebuild the summary from finished runs, run nothing")
    s.add_argument("--timeout", type=float, default=6 * 3600.0)
    s = sub.add_parser("bench")
    s.add_argument("--out", default=str(BUILD / "bench-dem"))
    s.add_argument("--stroke-mm", type=float, default=5.0)
    s.add_argument("--timeout", type=float, default=3600.0)
    s = sub.add_parser("run")
    s.add_argument("--design", default="45-FJ")
    s.add_argument("--drive", default="opening")
    s.add_argument("--stroke-mm", type=float, default=DEM_BED.drag_distance_m * 1e3)
    s.add_argument("--speed-mm-s", type=float, default=DEM_BED.drag_speed_m_s * 1e3)
    s.add_argument("--reversals", type=int, default=None)
    s.add_argument("--theta-start-deg", type=float, default=None)
    s.add_argument("--hinge", default="deck")
    s.add_argument("--bare", action="store_true", help="bare intruder (plates removed)")
    s.add_argument("--mixture", action="store_true", help="the experiments' 1 mm / 2 mm mixture")
    s.add_argument("--tiny", action="store_true", help="the tiny bed of the tests (2,000 spheres of 5 mm)")
    s.add_argument("--grain-d-mm", type=float, default=None)
    s.add_argument("--n-spheres", type=int, default=None)
    s.add_argument("--dt-fraction", type=float, default=None)
    s.add_argument("--seed", type=int, default=None, help="pour seed (a prime > 10000): another bed")
    s.add_argument("--vtk-every-mm", type=float, default=0.0)
    s.add_argument("--ranks", type=int, default=1)
    s.add_argument("--timeout", type=float, default=None)
    s.add_argument("--out", default=str(BUILD / "dem-run"))
    s = sub.add_parser("reference")
    s.add_argument("--plan", default="all", choices=plans.plan_names())
    s.add_argument("--archive", default=None)
    s.add_argument("--jobs", type=int, default=2)
    s.add_argument("--max-runs", type=int, default=None)
    s.add_argument("--dask", default=None, metavar="ADDRESS",
                   help="run each (case, seed) as a task on this dask.distributed scheduler (archived here as each "
                        "finishes); --jobs is then the workers' business")
    s.add_argument("--rerun-stale", action="store_true")
    s.add_argument("--retry-failed", action="store_true",
                   help="rerun the runs archived as failed with today's decks (a failure the run reported itself)")
    s.add_argument("--status", action="store_true", help="list each planned run as missing / fresh / stale / failed")
    s.add_argument("--case", action="append", default=None, metavar="NAME",
                   help="only this case of the plan (repeatable; pour by pour, each pour's cases in the order given)")
    s.add_argument("--timeout", type=float, default=3 * 3600.0)
    s = sub.add_parser("burrower", help="the whole burrower in DEM: both foot pairs in one bed")
    s.add_argument("--plan", default="paper", help="a plan of validation/plans/burrower/ (paper, tiny) or a plan file")
    s.add_argument("--archive", default=None)
    s.add_argument("--max-runs", type=int, default=None)
    s.add_argument("--sitting-s", type=float, default=None,
                   help="end each run's sitting at the first of its scheduled checkpoints after this many "
                   "seconds (0: its next one; resumed next time)")
    s.add_argument("--dask", default=None, metavar="ADDRESS",
                   help="run each (case, seed) whole as a task on this dask.distributed scheduler")
    s.add_argument("--rerun-stale", action="store_true")
    s.add_argument("--status", action="store_true", help="list each planned run as missing / in-progress / fresh / "
                   "stale")
    s = sub.add_parser("meshes")
    s.add_argument("dir")
    s.add_argument("--design", default="45-FJ")
    args = p.parse_args(argv)
    commands = {"burrower": cmd_burrower, "reference": cmd_reference, "smoke": cmd_smoke, "paper": cmd_paper, "bench": cmd_bench, "run": cmd_run, "meshes": cmd_meshes}
    try:
        return commands[args.cmd](args)
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except (LiggghtsError, CorruptBedError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    except Interrupted as exc:
        print(f"python -m validation dem {args.cmd}: interrupted by {exc}: its LIGGGHTS runs stopped; the runs "
              "archived before it stand", file=sys.stderr)
        return exc.exit_status


if __name__ == "__main__":
    sys.exit(main())
