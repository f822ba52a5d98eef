"""Benchmark of the FMU (make bench-fmu; not a test).

* internal steps per second of the C core alone (fmu/bench_core.c: one exact stroke split per step);
* wall time of the paper's run (45-FJ, 100 mm, its period and cycles from rft_model.references, output every period/100) through
  fmpy.simulate_fmu, from the .fmu file (with extraction) and from an extracted directory;
* the same run in rft_model.locomotion.burrow, and the ratio FMU time / rft_model time (same process).
Writes OUT/bench.json.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import time
from pathlib import Path

from rft_model import designs, locomotion
from rft_model.references import value

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
from . import harness as H


def best_of(f, n):
    ts = []
    for _ in range(n):
        t = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t)
    return min(ts)


def main(out: Path, repeats: int = 5):
    import fmpy
    T, n = value("period_45FJ_100mm_s"), int(value("cycles_45FJ_100mm"))
    exe = out / "bench_core"
    subprocess.run(["gcc", "-std=c99", "-O2", "-ffp-contract=off", "-I", str(HERE / "src"), "-I",
                    str(out / "gen" / "include"), str(HERE / "bench_core.c"), str(HERE / "src" / "burrower.c"),
                    "-o", str(exe), "-lm"], check=True)
    steps, steps_per_s, rt_core = subprocess.run([str(exe), "2"], capture_output=True, text=True,
                                                 check=True).stdout.split()
    d, md = H.unzipped(2)
    kw = dict(output_interval=T / 100, stop_time=n * T)
    t_fmu_file = {v: best_of(lambda: fmpy.simulate_fmu(str(H.FMU_PATHS[v]), **kw), repeats) for v in (2, 3)}
    t_fmu_dir = best_of(lambda: fmpy.simulate_fmu(d, model_description=md, **kw), repeats)
    des = designs.DESIGNS["45-FJ"]
    t_py = best_of(lambda: locomotion.burrow(des, 0.1, T, n_cycles=n), repeats)
    res = {
        "core_steps": int(steps), "core_steps_per_s": float(steps_per_s), "core_translation_ratio": float(rt_core),
        "paper_run_fmpy_fmi2_from_fmu_file_s": t_fmu_file[2], "paper_run_fmpy_fmi3_from_fmu_file_s": t_fmu_file[3],
        "paper_run_fmpy_fmi2_extracted_s": t_fmu_dir, "paper_run_rft_model_s": t_py,
        "ratio_fmu_over_rft_model_from_file": t_fmu_file[2] / t_py, "ratio_fmu_over_rft_model_extracted": t_fmu_dir / t_py,
        "repeats_best_of": repeats,
    }
    out.mkdir(parents=True, exist_ok=True)
    (out / "bench.json").write_text(json.dumps(res, indent=2) + "\n")
    print(f"C core: {float(steps_per_s):,.0f} internal steps/s ({steps} steps, R_T {float(rt_core):.6f})")
    print(f"paper 8-cycle run through fmpy.simulate_fmu: FMI 2.0 {t_fmu_file[2] * 1e3:.1f} ms, FMI 3.0 "
          f"{t_fmu_file[3] * 1e3:.1f} ms from the .fmu file; {t_fmu_dir * 1e3:.1f} ms extracted")
    print(f"rft_model.burrow, same run: {t_py * 1e3:.1f} ms")
    print(f"ratio FMU / rft_model: {t_fmu_file[2] / t_py:.3f} (from file), {t_fmu_dir / t_py:.3f} (extracted)")
    H.cleanup()


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "build" / "fmu"))
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()
    main(Path(a.out), a.repeats)
