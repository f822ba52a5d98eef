"""``python -m validation run [--out DIR] [--scene FILE ...] [--heavy]``: the main job (``make validate``).

Writes the RFT fidelity's predictions (work map, stage forces, translation ratios, the mobilisation
calibration) and every scene across its fidelities (RFT, the FMU as a co-simulation, LIGGGHTS DEM) as
CSV and JSON, the figures as PNG and an index.html into DIR, and says where.  The scenes are those of
validation/scenes/ (paper-scale DEM ones only with --heavy), or the files given with --scene.
Bad input is one line on stderr and exit status 2; a failed simulation run is one line and status 1.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message}\n")


def _rft_predictions(out: Path) -> tuple[dict, dict]:
    from . import rft_predictions as rp
    results = {}
    grid, opt, wm = rp.work_map_table()
    results["workmap_grid"], results["workmap_optimum"] = grid, opt
    results["stage_forces"] = rp.stage_force_table()
    results["translation_ratios"] = rp.translation_ratio_table()
    results["mobilisation_calibration"] = rp.mobilisation_calibration()
    results["trajectory_45FJ_100mm"] = rp.trajectory_table()
    kin, kin_meta = rp.kinematics_check()
    results["designs"] = kin
    summary = {"work_map": wm, "kinematics": kin_meta, "published": rp.PUBLISHED}
    for name, df in results.items():
        df.to_csv(out / f"{name}.csv", index=False)
    summary["translation_ratios"] = results["translation_ratios"].to_dict(orient="records")
    summary["mobilisation_calibration"] = results["mobilisation_calibration"].to_dict(orient="records")
    return results, summary


def _run(out: Path, scenes) -> dict:
    from reports.rft_report import write_report
    from reports.scene_report import drift_section, scene_section
    from . import history, pipeline

    t0 = time.perf_counter()
    results, summary = _rft_predictions(out)
    scene_summaries = []
    for sc in scenes:
        print(f"validation: scene {sc.name} ({', '.join(sc.fidelities)})", file=sys.stderr, flush=True)
        s = pipeline.run(sc, out / "scenes" / sc.name)
        s["stroke_mm"] = sc.stroke_mm
        scene_summaries.append(s)
    summary["scenes"] = scene_summaries
    summary["wall_s"] = time.perf_counter() - t0
    summary["history_run"] = history.record(summary)
    summary["drift"] = history.drift()
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=float) + "\n")
    write_report(out, results, summary, extra_html=scene_section(out, scene_summaries) + drift_section(summary["drift"]))
    return summary


def _headlines(summary: dict) -> list[str]:
    """One line per result worth reading in a nightly log."""
    wm = summary["work_map"]
    lines = [f"work map: optimum theta_max at 60 mm {wm['optimal_theta_max_at_60mm_deg']:.1f} deg "
             f"(paper about {wm['paper_optimal_theta_max_at_60mm_deg']:.0f})"]
    for s in summary.get("scenes", []):
        c = s.get("comparison", {})
        walls = " ".join(f"{f} {v['wall_s']:.3g} s" for f, v in s["fidelities"].items() if "wall_s" in v)
        if s["kind"] == "burrow":
            extra = f"R_T rft {s.get('translation_ratio_rft', float('nan')):.4f}"
            if "worst" in c:
                extra += f", fmu - rft worst rel. error {c['worst']:.1e}"
        else:
            rev = c.get("reversal", {})
            d_m = rev.get("dem_mobilisation_fit", {}).get("d_m_mm") if rev else None
            extra = (f"E at the reversal {rev['E_at_reversal']:+.3f} N, DEM mobilisation fit d_m "
                     + (f"{d_m:.1f} mm" if d_m is not None else "not found") if rev else "no reversal compared")
        lines.append(f"{s['scene']}: {extra} ({walls})")
    return lines


def main(argv=None) -> int:
    p = _Parser(prog="python -m validation", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True, parser_class=_Parser)
    r = sub.add_parser("run", help="run the validation job and write its report")
    r.add_argument("--out", default="build/validate", help="output folder (default build/validate)")
    r.add_argument("--scene", action="append", default=[], metavar="FILE", help="a scene JSON file (repeatable)")
    r.add_argument("--heavy", action="store_true", help="include the paper-scale DEM scenes (tens of minutes)")
    r.add_argument("--no-scenes", action="store_true", help="only the RFT predictions")
    a = p.parse_args(argv)
    from .dem.runner import LiggghtsError
    from .scenes import SceneError, default_scenes, load_scene
    prog = "python -m validation run"
    try:
        scenes = [] if a.no_scenes else ([load_scene(f) for f in a.scene] if a.scene else default_scenes(a.heavy))
    except SceneError as e:
        print(f"{prog}: error: {e}", file=sys.stderr)
        return 2
    out = Path(a.out)
    if out.exists() and not out.is_dir():
        print(f"{prog}: error: --out {a.out!r} exists and is not a folder", file=sys.stderr)
        return 2
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=".validate-", dir=out.parent))
    except OSError as e:
        print(f"{prog}: error: cannot write to --out {a.out!r}: {e.strerror}", file=sys.stderr)
        return 2
    try:
        summary = _run(tmp, scenes)
        if out.exists():
            shutil.rmtree(out)
        os.replace(tmp, out)          # the folder appears whole or not at all
    except (ValueError, FileNotFoundError) as e:
        print(f"{prog}: error: {e}", file=sys.stderr)
        return 2
    except LiggghtsError as e:
        print(f"{prog}: DEM run failed: {e}", file=sys.stderr)
        return 1
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
    for line in _headlines(summary):
        print(f"validation: {line}")
    print(f"validation: report written to {out.resolve()}/index.html ({summary['wall_s']:.1f} s); "
          f"history run {summary['history_run']} in build/history.sqlite")
    return 0


if __name__ == "__main__":
    sys.exit(main())
