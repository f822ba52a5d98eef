"""Benchmark of the RFT model (``make bench``; not a test): the work map and the translation ratios.

Prints wall times side by side in one run, and what a finer grid or denser sampling buys.
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from .designs import DESIGNS
from .locomotion import burrow
from .workmap import optimum_theta_max


def _timed(fn, repeat=3):
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def main(out: Path | None = None):
    rows = {}
    for n in (60, 120, 240):
        th, st = np.linspace(20, 80, n), np.linspace(10, 150, n)
        dt, (best, _, _) = _timed(lambda: optimum_theta_max(th, st))
        j = int(np.argmin(abs(st - 60)))
        rows[f"work_map_{n}x{n}"] = {"wall_s": dt, "cells_per_s": n * n / dt, "optimum_at_60mm_deg": float(best[j])}
    for spp in (10, 50, 200):
        def run():
            return {(name, s): burrow(d, s, samples_per_half=spp).translation_ratio
                    for name, d in DESIGNS.items() for s in (0.03, 0.1)}
        dt, rts = _timed(run, repeat=1)
        rows[f"RT_6designs_x_2strokes_samples{spp}"] = {"wall_s": dt, "RT_45FJ_100mm": rts[("45-FJ", 0.1)],
                                                        "RT_45FJ_30mm": rts[("45-FJ", 0.03)]}
    base = rows["work_map_60x60"]["wall_s"]
    print(f"{'case':42s} {'wall_s':>9s} {'ratio':>7s}  figures")
    for k, v in rows.items():
        ref = base if k.startswith("work_map") else rows["RT_6designs_x_2strokes_samples10"]["wall_s"]
        extra = {a: round(b, 6) for a, b in v.items() if a != "wall_s"}
        print(f"{k:42s} {v['wall_s']:9.4f} {v['wall_s']/ref:7.2f}  {json.dumps(extra)}")
        v["ratio_to_coarsest"] = v["wall_s"] / ref
    if out is not None:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(rows, indent=1) + "\n")
    return rows


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=None, help="also write the rows as JSON here")
    a = ap.parse_args()
    main(Path(a.out) if a.out else None)
