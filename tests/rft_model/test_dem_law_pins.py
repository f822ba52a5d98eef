"""The DEM-calibrated law's predictions held to values pinned from the table-and-brentq implementation
(rft_model/golden/dem_law_pins.json, recorded by rft_model/golden/record_dem_law_pins.py before the law
was vectorised): R_T (periodic and the paper's window, Sec. 4.3), the seeds' R_T and uncertainties, the
cycles, and the central run's trajectory, rigid and with series compliance.  Not a timing test."""
from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pytest

from rft_model.dem_law import CALIBRATION_FILE

REPO = Path(__file__).resolve().parents[2]
PINS = REPO / "rft_model" / "golden" / "dem_law_pins.json"
#: relative, with an absolute floor of REL times the column's scale (a force near zero, a position at 0)
REL = 1e-12

spec = importlib.util.spec_from_file_location("record_dem_law_pins", REPO / "rft_model" / "golden" / "record_dem_law_pins.py")
R = importlib.util.module_from_spec(spec)
spec.loader.exec_module(R)


@pytest.fixture(scope="module")
def now():
    assert CALIBRATION_FILE.exists(), "the repository ships the DEM calibration (rft_model/calibration/dem_calibrated.json)"
    return R.record()


def _close(a, b, scale):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and bool(np.all(np.abs(a - b) <= REL * np.maximum(np.abs(b), scale)))


@pytest.mark.parametrize("case", [R.case_key(n, s, k) for n, s, k, _ in R.CASES])
def test_predictions_equal_the_pinned_values(now, case):
    want, got = json.loads(PINS.read_text())["cases"][case], now[case]
    assert got["cycles_to_periodic"] == want["cycles_to_periodic"] and got["cycles_run"] == want["cycles_run"]
    for key in ("translation_ratio", "translation_ratio_paper_window", "translation_ratio_u",
                "translation_ratio_paper_window_u"):
        assert _close(got[key], want[key], 0.0), key
    assert _close(got["translation_ratio_per_seed"], want["translation_ratio_per_seed"], 0.0)
    for c in ("displacement_m", "stroke_m", "work_J"):
        assert _close([y[c] for y in got["cycles"]], [y[c] for y in want["cycles"]], 0.0), c
    for col, w in want["trajectory"].items():
        scale = max(float(np.max(np.abs(w))), 1e-300)
        assert _close(got["trajectory"][col], w, scale), col
        assert _close(got["last_row"][col], want["last_row"][col], scale), col
    assert not math.isnan(got["translation_ratio"])
