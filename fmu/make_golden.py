"""Write the golden output CSVs fmu/golden/<scenario>.csv from the reference rft_model (not from the FMU).

    python -m fmu.make_golden

Each scenario is documented in SCENARIOS (FMU start values) and on the documentation page; the FMU run
with those start values, output interval period/100, must reproduce the CSV to 1e-9 relative
(tests/test_fmu_golden.py).  At a turning point the row holds the left limits (the end of the half-stroke
that ends there, as rft_model.burrow samples them) and the cycle that closes there is counted.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from rft_model import designs as D
from rft_model import locomotion as L
from rft_model.references import value

HERE = Path(__file__).resolve().parent

GOLDEN = HERE / "golden"
COLUMNS = ("time", "extension_m", "x_front_m", "x_rear_m", "x_body_m", "theta_front_rad", "theta_rear_rad",
           "force_front_N", "force_rear_N", "actuator_force_N", "actuator_work_J", "translation_ratio",
           "cycle_count")
#: The paper's runs (Sec. 4.3; rft_model.references): periods at 100 and 30 mm, cycles of the reported run.
_T100, _T30 = value("period_45FJ_100mm_s"), value("period_45FJ_30mm_s")
_N = int(value("cycles_45FJ_100mm"))
#: name -> (description, FMU start values, number of cycles)
SCENARIOS = {
    "paper_45FJ_100mm": ("The paper's burrower run (Sec. 4.3, Table 1): 45-FJ, 100 mm stroke, "
                         f"period {_T100:g} s, triangle drive, {_N:g} cycles (the FMU's default experiment)",
                         {}, _N),
    "paper_45FJ_30mm": (f"45-FJ, 30 mm stroke, period {_T30:g} s (Sec. 4.3), {_N:g} cycles",
                        {"stroke_m": 0.030, "period_s": _T30}, _N),
    "mobilisation_60noFJ_60mm": ("60-noFJ, 60 mm stroke, force mobilisation over 10 mm after each reversal, 6 cycles",
                                 {"design": "60-noFJ", "stroke_m": 0.060, "mobilisation_length_m": 0.010}, 6),
    "sine_30FJ_100mm": (f"30-FJ, 100 mm stroke, sine drive, period {_T100:g} s, 6 cycles",
                        {"design": "30-FJ", "waveform": "sine"}, 6),
    "coupled_rear_3N": ("45-FJ, 100 mm: the rear pair coupled to an external resistance of 3 N (as from DEM), 6 cycles",
                        {"rear_force_external": True, "rear_force_input_N": 3.0}, 6),
}


def reference(start_values: dict, n_cycles: int, n: int = 50) -> dict:
    """One rft_model.burrow() call with the scenario's design, drive, waveform and pair laws; arrays per
    column (R_T 0 before the first complete cycle, as the FMU reports it)."""
    sv = dict(start_values)
    front = sv.get("front_force_input_N", 0.0) if sv.get("front_force_external") else None
    rear = sv.get("rear_force_input_N", 0.0) if sv.get("rear_force_external") else None
    r = L.burrow(D.DESIGNS[sv.get("design", "45-FJ")], sv.get("stroke_m", 0.1), sv.get("period_s", _T100),
                 sv.get("mobilisation_length_m", 0.0), n_cycles=n_cycles, samples_per_half=n,
                 waveform=sv.get("waveform", "triangle"), front_force_N=front, rear_force_N=rear)
    rt = np.nan_to_num(r.last_cycle_translation_ratio, nan=0.0)
    cols = (r.t_s, r.actuator_extension_m, r.x_front_m, r.x_rear_m, r.x_body_m, r.theta_front_rad,
            r.theta_rear_rad, r.force_front_N, r.force_rear_N, r.actuator_force_N, r.work_J, rt, r.cycle_count)
    return dict(zip(COLUMNS, (np.asarray(c) for c in cols)))


def main():
    GOLDEN.mkdir(exist_ok=True)
    for name, (desc, sv, n_cycles) in SCENARIOS.items():
        ref = reference(sv, n_cycles)
        path = GOLDEN / f"{name}.csv"
        with open(path, "w") as f:
            f.write(",".join(COLUMNS) + "\n")
            for i in range(len(ref["time"])):
                f.write(",".join(repr(float(ref[c][i])) if c != "cycle_count" else str(int(ref[c][i]))
                                 for c in COLUMNS) + "\n")
        print(f"wrote {path} ({len(ref['time'])} rows): {desc}")


if __name__ == "__main__":
    main()
