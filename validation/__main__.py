"""``python -m validation run --out DIR``: the main job (``make validate``).

Writes the RFT fidelity's predictions (work map, stage forces, translation ratios, the mobilisation
calibration) as CSV and JSON, the figures as PNG and an index.html into DIR, and says where.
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


def _run(out: Path) -> dict:
    from reports.rft_report import write_report
    from . import rft_predictions as rp

    t0 = time.perf_counter()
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
    rt = results["translation_ratios"]
    summary["translation_ratios"] = rt.to_dict(orient="records")
    summary["mobilisation_calibration"] = results["mobilisation_calibration"].to_dict(orient="records")
    summary["wall_s"] = time.perf_counter() - t0
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=float) + "\n")
    write_report(out, results, summary)
    return summary


def main(argv=None) -> int:
    p = _Parser(prog="python -m validation", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True, parser_class=_Parser)
    r = sub.add_parser("run", help="run the validation job and write its report")
    r.add_argument("--out", default="build/validate", help="output folder (default build/validate)")
    a = p.parse_args(argv)
    out = Path(a.out)
    if out.exists() and not out.is_dir():
        print(f"python -m validation run: error: --out {a.out!r} exists and is not a folder", file=sys.stderr)
        return 2
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=".validate-", dir=out.parent))
    except OSError as e:
        print(f"python -m validation run: error: cannot write to --out {a.out!r}: {e.strerror}", file=sys.stderr)
        return 2
    try:
        summary = _run(tmp)
        if out.exists():
            shutil.rmtree(out)
        os.replace(tmp, out)          # the folder appears whole or not at all
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
    print(f"validation: report written to {out.resolve()}/index.html ({summary['wall_s']:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
