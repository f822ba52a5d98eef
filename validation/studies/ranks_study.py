"""Is a 2-rank DEM run the same physics as a 1-rank run?  Archived as data.

One DEM case on one pour, run as several realisations that differ only at round-off: on 1 rank as it is
and with the drag speed changed by +-1e-9 relative (nothing physical changes: the foot's path differs by
picometres), and on 2 MPI ranks (the domain split changes the order in which contact forces are summed,
which is also a round-off change).  If the granular dynamics is chaotic, the round-off realisations part
within a few millimetres of drag and end as far apart as the 2-rank run does: a 2-rank run is then
another realisation of the same pour, to be held against the scatter of the 1-rank realisations (and of the
pours), never against one 1-rank run.  If instead the 2-rank run stands apart from every 1-rank
realisation, the parallel run is different physics.

    python -m validation study ranks [--plan tiny --case tiny-45-FJ-reversal] [--perturbations 2]
                                     [--out validation/reference-data/ranks/<case>.json]

A reference case (``--plan reference --case ref-45-FJ-reversal-buried-d4``) is the heavy form (four runs of
about half an hour each on this machine; the 2-rank run needs both cores).
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd

from validation.analysis.compare import mean_theta_deg
from validation.analysis.dem_facts import run_facts
from validation.paths import BUILD, REFERENCE_DATA
from validation.records.atomic import write_json
from validation.records.provenance import provenance
from validation.run.liggghts import LiggghtsError, run_scene
from validation.spec.plans import plan, plan_names

ARCHIVE_DIR = REFERENCE_DATA / "ranks"
#: The relative change of the drag speed of each perturbed 1-rank realisation: a round-off-sized change
#: (about 1e7 times the double-precision epsilon, so that it survives the deck's text formatting of speed).
PERTURBATION_REL = 1e-9
#: Where two realisations count as parted: the first table row where a plate angle differs by more than this.
PARTED_DEG = 1e-6
FACTS = ("opening_distance_mm", "closing_distance_mm", "theta_min_deg", "theta_end_of_opening_deg")


def realisations(n_perturbed: int) -> list[tuple[str, float, int]]:
    """(label, relative speed change, ranks): the 1-rank run, n_perturbed 1-rank runs at +-1e-9, +-2e-9, ...,
    and the 2-rank run."""
    out = [("1 rank", 0.0, 1)]
    for k in range(n_perturbed):
        sign = 1 if k % 2 == 0 else -1
        rel = sign * PERTURBATION_REL * (k // 2 + 1)
        out.append((f"1 rank, speed {rel:+.0e}", rel, 1))
    out.append(("2 ranks", 0.0, 2))
    return out


def _divergence(a: pd.DataFrame, b: pd.DataFrame) -> dict:
    n = min(len(a), len(b))
    da = (a[["theta_left_deg", "theta_right_deg"]].iloc[:n].to_numpy()
          - b[["theta_left_deg", "theta_right_deg"]].iloc[:n].to_numpy())
    off = np.abs(da).max(axis=1)
    parted = np.flatnonzero(off > PARTED_DEG)
    return {"parted_at_path_mm": float(a["displacement_mm"].iloc[parted[0]]) if len(parted) else None,
            "max_abs_theta_difference_deg": float(off.max()) if n else None,
            "mean_theta_difference_at_end_deg": float(mean_theta_deg(a).iloc[n - 1] - mean_theta_deg(b).iloc[n - 1])}


def ranks_study(plan_name: str, case_name: str, n_perturbed: int, seed_index: int = 0,
                work: Path | None = None, timeout_s: float | None = None) -> dict:
    """Run the realisations of one plan case on one pour; their facts, each one's divergence from the
    1-rank run, and the verdict: is the 2-rank run inside the range of the 1-rank realisations?"""
    cases = {c.name: c for c in plan(plan_name)}
    if case_name not in cases:
        raise ValueError(f"--case must be a case of plan {plan_name} ({', '.join(sorted(cases))}), got {case_name!r}")
    case = cases[case_name]
    seed = case.seeds[seed_index]
    bed = case.bed_for(seed)
    work = Path(work or BUILD / "ranks-study")
    rows, tables = [], {}
    for i, (label, rel, ranks) in enumerate(realisations(n_perturbed)):
        scene = replace(case.scene, speed_m_s=case.scene.speed_m_s * (1.0 + rel))
        t0 = time.perf_counter()
        load0 = os.getloadavg()[0]
        try:            # each realisation's LIGGGHTS folder stays in the build folder for inspection
            df = run_scene(scene, bed, work / case_name / f"realisation-{i}", ranks=ranks, timeout_s=timeout_s,
                           progress=False)
        except LiggghtsError as exc:
            rows.append({"label": label, "speed_rel_change": rel, "ranks": ranks, "error": str(exc)})
            continue
        tables[label] = df
        facts = run_facts(df, scene)
        rows.append({"label": label, "speed_rel_change": rel, "ranks": ranks,
                     "wall_s": time.perf_counter() - t0, "load_1min_start_end": [load0, os.getloadavg()[0]],
                     "spheres_lost": int(df["n_spheres"].iloc[0] - df["n_spheres"].min()),
                     "facts": {k: facts.get(k) for k in FACTS if facts.get(k) is not None},
                     "theta_end_deg": float(mean_theta_deg(df).iloc[-1])})
    base = tables.get("1 rank")
    for r in rows:
        if base is not None and r["label"] in tables and r["label"] != "1 rank":
            r["against_1_rank"] = _divergence(tables[r["label"]], base)
    return {"plan": plan_name, "case": case_name, "seed": seed, "n_spheres": bed.n_spheres,
            "perturbation_rel": PERTURBATION_REL, "parted_deg": PARTED_DEG, "realisations": rows,
            "verdict": verdict(rows)}


def verdict(rows: list[dict]) -> dict:
    """Per fact: the range of the 1-rank realisations, the 2-rank value, and whether it lies inside the range
    widened by the range's own width (a few realisations under-sample the scatter)."""
    one = [r for r in rows if r.get("ranks") == 1 and "facts" in r]
    two = next((r for r in rows if r.get("ranks") == 2 and "facts" in r), None)
    out = {}
    # theta at the end of the opening is the stop (theta_max) passed by at most one step's rotation: recorded
    # with the facts, never judged
    for k in tuple(f for f in FACTS if f != "theta_end_of_opening_deg") + ("theta_end_deg",):
        vals = [r["theta_end_deg"] if k == "theta_end_deg" else r["facts"].get(k) for r in one]
        vals = [v for v in vals if v is not None and math.isfinite(v)]
        v2 = None if two is None else (two["theta_end_deg"] if k == "theta_end_deg" else two["facts"].get(k))
        if len(vals) < 2 or v2 is None or not math.isfinite(v2):
            continue
        lo, hi = min(vals), max(vals)
        width = hi - lo
        out[k] = {"one_rank_min": lo, "one_rank_max": hi, "two_ranks": v2,
                  "inside": bool(lo - width <= v2 <= hi + width)}
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m validation study ranks", description=__doc__.split("\n\n")[0])
    ap.add_argument("--plan", default="tiny", help="a plan of validation/plans (default: %(default)s)")
    ap.add_argument("--case", default="tiny-45-FJ-reversal", help="a case of that plan (default: %(default)s)")
    ap.add_argument("--perturbations", type=int, default=2, help="perturbed 1-rank realisations, 1-8 (default: 2)")
    ap.add_argument("--out", default=None, help="the study's JSON (default: validation/reference-data/ranks/<case>.json)")
    ap.add_argument("--timeout", type=float, default=None, help="seconds per LIGGGHTS run")
    a = ap.parse_args(argv)
    if a.plan not in plan_names():
        print(f"study ranks: --plan must be one of {', '.join(plan_names())}, got {a.plan!r}", file=sys.stderr)
        return 2
    if not 1 <= a.perturbations <= 8:
        print(f"study ranks: --perturbations must be an integer in [1, 8], got {a.perturbations}", file=sys.stderr)
        return 2
    out = Path(a.out) if a.out else ARCHIVE_DIR / f"{a.case}.json"
    t0 = time.perf_counter()
    prov = provenance(command=f"python -m validation study ranks --plan {a.plan} --case {a.case} "
                              f"--perturbations {a.perturbations}", load_1min_start=os.getloadavg()[0])
    try:
        study = ranks_study(a.plan, a.case, a.perturbations, timeout_s=a.timeout)
    except ValueError as exc:
        print(f"study ranks: {exc}", file=sys.stderr)
        return 2
    prov.update(load_1min_end=os.getloadavg()[0], wall_s=time.perf_counter() - t0)
    study = {"schema_version": 1, "provenance": prov, **study}
    out.parent.mkdir(parents=True, exist_ok=True)
    write_json(out, study)
    for r in study["realisations"]:
        d = r.get("against_1_rank") or {}
        print(f"{r['label']:>22}: theta end {r.get('theta_end_deg', float('nan')):6.2f} deg, "
              f"parted at {d.get('parted_at_path_mm')} mm, max |d theta| {d.get('max_abs_theta_difference_deg')}"
              + (f"  ERROR {r['error']}" if "error" in r else ""))
    print(f"ranks study written to {out} ({time.perf_counter() - t0:.0f} s)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
