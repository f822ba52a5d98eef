"""One benchmark record of this machine (``make bench``, issue 13; benchmarks, never tests): the machine's
description and every part's figures, each comparison a ratio of two runs measured side by side in one
invocation of its own benchmark.

Reads what the parts' benchmarks just wrote (rft_model.bench, fmu.bench, validation.dem bench) and writes
build/bench/bench.json.  A part whose benchmark is missing is listed as missing, never filled in.

  python -m validation.bench [--build build]
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

from .environment import environment

REPO = Path(__file__).resolve().parents[1]
PARTS = {"rft_model": "bench/rft.json", "fmu": "fmu/bench.json", "dem": "bench-dem/bench.json"}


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
           "machine": {**environment(), "cpu_model": cpu_model(), "cpus": os.cpu_count(),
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
    headline["coupled_burrower_s_per_simulated_s"] = None    # the coupled burrower (issue 11) is not built yet
    out["headline"] = headline
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m validation.bench", description=__doc__.splitlines()[0])
    ap.add_argument("--build", default=str(REPO / "build"))
    a = ap.parse_args(argv)
    build = Path(a.build)
    rec = collect(build)
    path = build / "bench" / "bench.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(rec, indent=1) + "\n")
    tmp.replace(path)
    print(json.dumps(rec["headline"], indent=1))
    if rec["missing"]:
        print("missing: " + "; ".join(rec["missing"]), file=sys.stderr)
    print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
