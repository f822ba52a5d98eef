"""Record the DEM-calibrated law's results as pinned values (rft_model/golden/dem_law_pins.json).

Run once from the code whose results are to be held (``python rft_model/golden/record_dem_law_pins.py``);
the file names the commit it came from.  tests/test_dem_law_pins.py holds later code to these values.
"""
from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np

from rft_model import design
from rft_model.dem_law import load_calibration, predict
from rft_model.locomotion import COMPLIANCE_BAND_N_PER_M
from rft_model.references import paper_period_s

OUT = Path(__file__).resolve().parent / "dem_law_pins.json"
COLUMNS = ("t_s", "actuator_extension_m", "x_front_m", "x_rear_m", "theta_front_rad", "theta_rear_rad",
           "force_front_N", "force_rear_N", "actuator_force_N", "work_J")
#: (design, stroke mm, compliance N/m or None, every how many samples the central run's trajectory is kept)
CASES = [("45-FJ", 100.0, None, 5), ("45-FJ", 30.0, None, 5), ("60-noFJ", 100.0, None, 25),
         ("30-FJ", 30.0, None, 25), ("45-FJ", 100.0, COMPLIANCE_BAND_N_PER_M[1], 25),
         ("45-FJ", 30.0, COMPLIANCE_BAND_N_PER_M[0], 25)]


def case_key(name, stroke_mm, k):
    return f"{name}/{stroke_mm:g}mm/" + ("rigid" if k is None else f"k{k:g}")


def record(calibration: dict | None = None) -> dict:
    cal = calibration if calibration is not None else load_calibration()
    out = {}
    for name, s_mm, k, every in CASES:
        res, u = predict(design(name), s_mm / 1000.0, paper_period_s(s_mm), compliance_n_per_m=k, calibration=cal)
        out[case_key(name, s_mm, k)] = {
            "every": every,
            "translation_ratio": res.translation_ratio,
            "translation_ratio_paper_window": res.translation_ratio_paper_window,
            "cycles_to_periodic": res.cycles_to_periodic, "cycles_run": len(res.cycles),
            "cycles": res.cycles,
            "translation_ratio_u": u["translation_ratio_u"],
            "translation_ratio_paper_window_u": u["translation_ratio_paper_window_u"],
            "translation_ratio_per_seed": u["translation_ratio_per_seed"],
            "trajectory": {c: np.asarray(getattr(res, c))[::every].tolist() for c in COLUMNS},
            "last_row": {c: float(np.asarray(getattr(res, c))[-1]) for c in COLUMNS},
        }
    return out


if __name__ == "__main__":
    commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                            cwd=Path(__file__).resolve().parent).stdout.strip()
    OUT.write_text(json.dumps({"about": "Results of rft_model.dem_law.predict with the repo's calibration, recorded "
                               f"from commit {commit} by python rft_model/golden/record_dem_law_pins.py; "
                               "tests/test_dem_law_pins.py holds the code to them.",
                               "cases": record()}, indent=0) + "\n")
    print(f"wrote {OUT}")
