"""One benchmark record of this machine (``make bench``; benchmarks, never tests): the machine's
description and every part's figures, each comparison a ratio of two runs measured side by side in one
invocation of its own benchmark.

Reads what the parts' benchmarks just wrote (rft_model.bench, fmu.bench, validation.dem bench), runs the
coupled burrower's own benchmark (hybrid-test through the harness: the coupled run and, beside it in the same
invocation, the same burrower with both pairs RFT in the same FMU) and writes build/bench/bench.json.  A part
whose benchmark is missing is listed as missing, never filled in.

Also the quick suite cold and warm, side by side in one invocation: cold in a fresh copy of the checkout (its
tracked files and the built FMUs; no result cache, no bed or DEM run cache: a fresh clone after make fmu), then
warm, the same command again in that copy; each wall time against its budget (QUICK_BUDGET_S; a benchmark, not
a test: a machine shared with long DEM jobs must not fail the test suite): over a budget, the command exits 1.

  python -m validation bench [--build build] [--no-coupled] [--no-quick]
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import subprocess
import tempfile
import sys
import time
from pathlib import Path

from validation.paths import BUILD, FMU_DIR, REPO
from validation.records.atomic import write_json
from validation.records.provenance import provenance

PARTS = {"rft_model": "bench/rft.json", "fmu": "fmu/bench.json", "dem": "bench-dem/bench.json",
         "coupled": "bench/coupled.json", "quick": "bench/quick.json"}
#: The quick suite's wall-time budgets on two cores, s: cold (a fresh clone) and warm (run again, nothing
#: changed), the budgets the quick suite is held to.
QUICK_BUDGET_S = {"cold": 150.0, "warm": 60.0}
#: The coupled burrower's benchmark scene (tiny bed, two cycles: about half a minute).
COUPLED_SCENE = "hybrid-test"


def coupled_bench(build: Path) -> Path:
    """Run COUPLED_SCENE through the harness (its own child processes) and write bench/coupled.json: wall time per
    simulated second of the coupled run and of the RFT-only run beside it (same FMU, same scene, same
    invocation), their ratio, and the share of the coupled wall time spent in LIGGGHTS and in the master."""
    out = build / "bench" / COUPLED_SCENE
    path = build / PARTS["coupled"]
    path.unlink(missing_ok=True)                 # never an older run's figures beside today's
    subprocess.run([sys.executable, "-m", "validation", "run", COUPLED_SCENE, "--out", str(out)], cwd=REPO,
                   check=False, stdout=subprocess.DEVNULL)
    entry = json.loads((out / "summary.json").read_text())["scenes"][COUPLED_SCENE]
    m = entry["metrics"]
    c, beside = m["cost"], m["beside"]
    simulated_s = m["cycle_count"] * m["period_s_used"]
    rec = {"scene": COUPLED_SCENE, "status": entry["status"], "simulated_s": simulated_s,
           "n_spheres": c["n_spheres"], "dem_steps": c["dem_steps"], "exchanges": c["exchanges"],
           "coupled_wall_s": c["wall_s"], "rft_only_wall_s": beside["wall_s"],
           "coupled_s_per_simulated_s": c["wall_s"] / simulated_s,
           "rft_only_s_per_simulated_s": beside["wall_s"] / simulated_s,
           "coupled_over_rft_only": c["wall_s"] / beside["wall_s"],
           "liggghts_share_of_coupled_wall": c["liggghts_run_s"] / c["wall_s"],
           "master_share_of_coupled_wall": c["python_s"] / c["wall_s"],
           # the rest: the child's start-up, the bed's restart file, the meshes, the exchange's waiting
           "other_share_of_coupled_wall": 1.0 - (c["liggghts_run_s"] + c["python_s"]) / c["wall_s"]}
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(rec, indent=1) + "\n")
    return path


def _fresh_copy(dest: Path) -> Path:
    """dest holding the checkout's tracked files as they are now and the built FMUs (build/fmu): what a fresh
    clone holds after make fmu."""
    files = subprocess.run(["git", "-C", str(REPO), "ls-files", "-z"], capture_output=True, check=True).stdout
    for rel in filter(None, files.decode().split("\0")):
        src = REPO / rel
        if src.is_file():
            (dest / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / rel)
    shutil.copytree(FMU_DIR, dest / FMU_DIR.relative_to(REPO))
    return dest


def _quick_run(root: Path, out: Path, history: Path) -> dict:
    t0, c0 = time.monotonic(), os.times()
    p = subprocess.run([sys.executable, "-m", "validation", "run", "quick", "--out", str(out), "--jobs", "2",
                        "--history", str(history)], cwd=root, check=False, stdout=subprocess.DEVNULL,
                       stderr=subprocess.PIPE, text=True)
    c1 = os.times()
    reused = sorted({r for e in json.loads((out / "summary.json").read_text())["scenes"].values()
                     for r in (e.get("reused_results") or []) + (e.get("cached_fidelities") or [])}) \
        if (out / "summary.json").exists() else []
    return {"exit_status": p.returncode, "wall_s": time.monotonic() - t0,
            "children_cpu_s": (c1.children_user + c1.children_system) - (c0.children_user + c0.children_system),
            "reused": reused, "load_average_1min_after": os.getloadavg()[0]}


def quick_bench(build: Path) -> Path:
    """Run the quick suite through the harness on two workers, cold then warm in one fresh copy of the
    checkout (side by side in this one invocation), and write bench/quick.json: each wall time and CPU time,
    what the warm run reused, warm over cold, and whether each is within its budget."""
    path = build / PARTS["quick"]
    path.unlink(missing_ok=True)
    runs = {}
    with tempfile.TemporaryDirectory(prefix="quick-bench-") as tmp:
        root = _fresh_copy(Path(tmp) / "checkout")
        for which in ("cold", "warm"):
            runs[which] = _quick_run(root, Path(tmp) / which, Path(tmp) / "history.sqlite")
            runs[which].update(budget_s=QUICK_BUDGET_S[which],
                               within_budget=runs[which]["wall_s"] <= QUICK_BUDGET_S[which])
    rec = {"suite": "quick", "jobs": 2, **runs, "warm_over_cold": runs["warm"]["wall_s"] / runs["cold"]["wall_s"],
           "wall_s": runs["warm"]["wall_s"], "within_budget": all(r["within_budget"] for r in runs.values()),
           "exit_status": max(r["exit_status"] for r in runs.values()), "load_average_1min": os.getloadavg()[0]}
    write_json(path, rec)
    return path


def cpu_model() -> str | None:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return None


def collect(build: Path) -> dict:
    out = {"written_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
           "machine": {**provenance(), "cpu_model": cpu_model(), "cpus": os.cpu_count(),
                       "python": platform.python_version(), "load_average_1min": os.getloadavg()[0]},
           "parts": {}, "missing": []}
    for part, rel in PARTS.items():
        path = build / rel
        try:
            out["parts"][part] = json.loads(path.read_text())
        except (OSError, ValueError):
            out["missing"].append(f"{part} ({path})")
    rft, fmu, dem = (out["parts"].get(k) or {} for k in ("rft_model", "fmu", "dem"))
    headline = {}
    if rft:
        cells = {k: v["cells_per_s"] for k, v in rft.items() if k.startswith("work_map")}
        headline["work_map_cells_per_s"] = cells
    if fmu:
        headline.update(fmu_core_steps_per_s=fmu.get("core_steps_per_s"),
                        fmu_core_s_per_step=1.0 / fmu["core_steps_per_s"] if fmu.get("core_steps_per_s") else None,
                        fmu_paper_run_through_fmpy_s=fmu.get("paper_run_fmpy_fmi2_from_fmu_file_s"),
                        fmu_over_rft_model=fmu.get("ratio_fmu_over_rft_model_from_file"))
        steps = 8 * 100                      # the paper run's output points (8 periods, period / 100)
        if fmu.get("paper_run_fmpy_fmi2_from_fmu_file_s"):
            headline["fmu_fmpy_steps_per_s"] = steps / fmu["paper_run_fmpy_fmi2_from_fmu_file_s"]
    if dem:
        headline.update({k: dem.get(k) for k in ("speedup_2_ranks_drive", "active_over_full_drive_ratio",
                                                   "library_over_deck_cost_ratio")})
        headline["dem_particle_steps_per_s"] = {k: (dem.get(k) or {}).get("drive_particle_steps_per_s")
                                                for k in ("deck_np1", "deck_np2", "deck_np1_active", "library_np1")}
        # the load beside the 1- and 2-rank runs (an older bench.json has none: None)
        headline["dem_ranks_load_average_1min_start_end"] = {
            k: (dem.get(k) or {}).get("load_average_1min_start_end") for k in ("deck_np1", "deck_np2")}
    coupled = out["parts"].get("coupled") or {}
    headline.update({k: coupled.get(k) for k in ("coupled_s_per_simulated_s", "rft_only_s_per_simulated_s",
                                                  "coupled_over_rft_only", "master_share_of_coupled_wall")})
    cal = (rft or {}).get("calibrated_prediction_45FJ_100mm") or {}
    headline.update(calibrated_prediction_45FJ_100mm_s=cal.get("wall_s"),
                    paper_law_burrow_45FJ_100mm_s=cal.get("paper_law_burrow_wall_s"),
                    calibrated_over_paper_law=cal.get("ratio_to_paper_law"),
                    calibrated_speedup_over_before_vectorising=cal.get("speedup_over_before"))
    quick = out["parts"].get("quick") or {}
    headline.update(quick_suite_cold_wall_s=(quick.get("cold") or {}).get("wall_s"),
                    quick_suite_warm_wall_s=(quick.get("warm") or {}).get("wall_s"),
                    quick_suite_warm_over_cold=quick.get("warm_over_cold"),
                    quick_suite_within_budget=quick.get("within_budget"))
    out["headline"] = headline
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m validation bench", description=__doc__.splitlines()[0])
    ap.add_argument("--build", default=str(BUILD))
    ap.add_argument("--no-coupled", action="store_true", help="collect only; do not run the coupled benchmark")
    ap.add_argument("--no-quick", action="store_true", help="do not time the quick suite")
    a = ap.parse_args(argv)
    build = Path(a.build)
    if not a.no_coupled:
        try:
            coupled_bench(build)
        except (OSError, ValueError, KeyError) as exc:
            print(f"coupled benchmark: no result ({exc})", file=sys.stderr)
    if not a.no_quick:
        quick_bench(build)
    rec = collect(build)
    path = build / "bench" / "bench.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    write_json(path, rec)
    print(json.dumps(rec["headline"], indent=1))
    if rec["missing"]:
        print("missing: " + "; ".join(rec["missing"]), file=sys.stderr)
    print(path)
    quick = rec["parts"].get("quick")
    over = [w for w in ("cold", "warm") if quick and w in quick and not quick[w]["within_budget"]]
    for w in over:
        print(f"quick suite {w}: {quick[w]['wall_s']:.0f} s, over its budget of {quick[w]['budget_s']:.0f} s "
              f"(load {quick[w]['load_average_1min_after']:.1f})", file=sys.stderr)
    return 1 if over else 0


if __name__ == "__main__":
    sys.exit(main())
