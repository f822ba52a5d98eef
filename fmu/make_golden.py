"""Write the golden output CSVs fmu/golden/<scenario>.csv from the reference rft_model (not from the FMU).

    python fmu/make_golden.py

Each scenario is documented in SCENARIOS (FMU start values) and on the documentation page; the FMU run
with those start values, output interval period/100, must reproduce the CSV to 1e-9 relative
(tests/test_fmu_golden.py).  At a turning point the row holds the left limits (the end of the half-stroke
that ends there, as rft_model.burrow samples them) and the cycle that closes there is counted.
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE))

from rft_model import designs as D  # noqa: E402
from rft_model import locomotion as L  # noqa: E402
from rft_model.references import value  # noqa: E402
import harness as H  # noqa: E402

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
    """rft_model.Burrower driven as rft_model.burrow drives it (begin_half at every turning point),
    with the scenario's waveform and pair laws; arrays per column."""
    sv = dict(start_values)
    d = D.DESIGNS[sv.get("design", "45-FJ")]
    stroke, period = sv.get("stroke_m", 0.1), sv.get("period_s", _T100)
    mob = sv.get("mobilisation_length_m", 0.0)
    front = sv.get("front_force_input_N", 0.0) if sv.get("front_force_external") else None
    rear = sv.get("rear_force_input_N", 0.0) if sv.get("rear_force_external") else None
    law = H.PerPairLaw(d, mob, front, rear) if (front is not None or rear is not None) else None
    b = L.Burrower(d, mob, law=law)
    sine = sv.get("waveform") == "sine"

    def ext(sign, x):
        if sine:
            c = math.cos(math.pi * x)
            return stroke * (1 - c) / 2 if sign > 0 else stroke * (1 + c) / 2
        return stroke * x if sign > 0 else stroke * (1 - x)

    def row(t):
        rt = b.translation_ratio
        return [t, b.ext, b.x_front, b.x_rear, b.x_body, b.theta_front, b.theta_rear, b.force_front, b.force_rear,
                b.force, b.work, 0.0 if math.isnan(rt) else rt, len(b.cycles)]

    rows = [row(0.0)]
    for k in range(n_cycles):
        for half, sign in ((0, +1), (1, -1)):
            b.begin_half(sign)
            for j in range(1, n + 1):
                # the triangle exactly as burrow() samples it, or the sine
                b.move_to(ext(sign, j / n) if sine else stroke * j / n if sign > 0 else stroke * (n - j) / n)
                rows.append(row(period * (2 * k + half + j / n) / 2))
        b.begin_half(+1)                                   # the cycle closes at the turning point
        rows[-1][-2:] = row(0.0)[-2:]
    return {c: np.array([r[i] for r in rows]) for i, c in enumerate(COLUMNS)}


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
