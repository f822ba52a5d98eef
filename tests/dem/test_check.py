"""The DEM check of the calibrated law (validation.studies.dem_check), defined, not run here.

The analysis is held to SYNTHETIC runs (tests/support/synthetic_dem.py; not DEM): tables made of the calibrated
law's own history on the predicted legs (so E must vanish for it), one seed with a known offset in one
leg (so E must show it), and the plan's one line while the calibration is missing.  The calibration is
the SYNTHETIC fixture tests/fixtures/dem_calibrated_synthetic.json.
"""
from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from reports.figures import fig_dem_check
from rft_model import design
from rft_model.dem_law import CALIBRATION_FILE
from tests.support import synthetic_dem as S
from validation.records import cache
from validation.spec import plans
from validation.studies import dem_check as C

REPO = Path(__file__).resolve().parents[2]
FIX = json.loads((REPO / "tests" / "fixtures" / "dem_calibrated_synthetic.json").read_text())
OFFSET_N, OFFSET_LEG = 0.5, 2


@pytest.fixture(scope="module")
def synthetic_check(tmp_path_factory):
    runs = tmp_path_factory.mktemp("check") / "runs"
    m = plans.predicted_motion(FIX)
    law = C.laws_for(FIX)["dem-calibrated"]
    s_at = [np.arange(1, int(round(L / S.STEP_M)) + 1) * S.STEP_M for L in m["legs_m"]]
    s_at = [np.append(s[s < L - 1e-9], L) for s, L in zip(s_at, m["legs_m"])]
    hist = C.law_history(law, m["legs_m"], m["first_dir"], math.radians(m["theta_start_deg"]), s_at)
    case = plans.CHECK_CASE
    scene = {"legs_m": m["legs_m"], "first_dir": m["first_dir"], "theta_start_deg": m["theta_start_deg"]}
    for j, seed in enumerate((11, 13)):
        legs = [{"direction": m["first_dir"] * (-1) ** k, "s_m": h["s_m"], "theta_rad": h["theta_rad"],
                 "r_N": h["r_N"] + (OFFSET_N if (j == 1 and k == OFFSET_LEG) else 0.0)} for k, h in enumerate(hist)]
        S.write_run(runs / case / str(seed), legs, scene, seed)
    return runs, m


def test_the_check_drives_the_predicted_legs_in_the_calibration_configuration():
    case = plans.check_cases(calibration=FIX)[0]
    m = plans.predicted_motion(FIX)
    assert case.study == "check" and len(case.seeds) == plans.CHECK_SEEDS == 4
    assert list(case.scene.legs) == m["legs_m"] and len(m["legs_m"]) == 2 * plans.CHECK_CYCLES
    assert case.scene.first_dir == m["first_dir"] == 1            # the front pair pushes first (+x penetrates)
    assert case.scene.theta_start == pytest.approx(m["theta_start_deg"])
    cal = [c for c in plans.plan("calibration") if c.name.startswith("cal-matrix-anchor")][0]
    assert case.bed == cal.bed and case.scene.active_margin_m == cal.scene.active_margin_m
    assert case.name not in {c.name for c in plans.plan("all")}        # not in the lead's plans


def test_analysis_of_synthetic_runs_finds_zero_for_the_generating_law_and_the_known_offset(synthetic_check):
    runs, m = synthetic_check
    res = C.analyse(runs, calibration=FIX)
    assert res["status"] == "done" and res["seeds"] == [11, 13]
    a, b = res["per_seed"]["11"]["dem-calibrated"], res["per_seed"]["13"]["dem-calibrated"]
    assert [r["kind"] for r in a] == ["from rest"] + ["reversal"] * 5
    for ra, rb in zip(a, b):
        assert abs(ra["force_N"]["mean_E_in_window"]) < 0.01 and abs(ra["theta_deg"]["mean_E_in_window"]) < 0.01
        want = -OFFSET_N if ra["leg"] == OFFSET_LEG else 0.0        # E = S - D, the DEM 0.5 N higher
        assert rb["force_N"]["mean_E_in_window"] == pytest.approx(want, abs=0.01)
    assert a[1]["window_mm"] == pytest.approx(min(20.0, m["legs_m"][1] * 1e3), rel=1e-9)
    # the paper law on the same legs is far from these (synthetic) forces: the check separates the laws
    assert max(abs(r["force_N"]["mean_E_in_window"]) for r in res["per_seed"]["11"]["paper"]) > 0.3
    leg2 = res["legs"]["dem-calibrated"][OFFSET_LEG]["force_N"]["mean_E_in_window"]
    assert leg2["mean"] == pytest.approx(-OFFSET_N / 2, abs=0.01) and leg2["sd"] == pytest.approx(OFFSET_N / math.sqrt(2), abs=0.01)


def test_not_run_yet_and_calibration_needed_are_one_line_each(tmp_path):
    res = C.analyse(tmp_path / "runs", calibration=FIX)
    assert res["status"] == "not run yet" and "make dem-check" in res["note"]
    if not CALIBRATION_FILE.exists():
        p = subprocess.run([sys.executable, "-m", "validation", "dem", "reference", "--plan", "check", "--status"],
                           capture_output=True, text=True, cwd=REPO, timeout=120)
        assert p.returncode == 2 and p.stdout == "" and len(p.stderr.strip().splitlines()) == 1
        assert "make dem-calibration" in p.stderr and "Traceback" not in p.stderr


def test_histories_lay_the_legs_end_to_end_and_the_generating_law_meets_the_synthetic_dem(synthetic_check, tmp_path):
    runs, m = synthetic_check
    h = C.histories(runs, calibration=FIX)
    assert h["seeds"] == [11, 13]
    assert h["travel_m"] == pytest.approx(np.concatenate([[0.0], np.cumsum(m["legs_m"])[:-1]]).tolist(), abs=1e-12)
    for dem_leg, law_leg, start, L in zip(h["dem"][11], h["laws"]["dem-calibrated"], h["travel_m"], m["legs_m"]):
        assert dem_leg["mode"] == law_leg["mode"]
        assert dem_leg["path_m"][-1] == pytest.approx(start + L, abs=1e-12) == law_leg["path_m"][-1]
        # both end at s = L of the same law: the synthetic DEM is that law's own table (tests/support/synthetic_dem.py)
        assert dem_leg["r_N"][-1] == pytest.approx(law_leg["r_N"][-1], abs=1e-9)
        assert dem_leg["theta_rad"][-1] == pytest.approx(law_leg["theta_rad"][-1], abs=1e-9)
    assert C.histories(tmp_path / "none", calibration=FIX) == {}
    fig_dem_check(tmp_path / "check.png", json.loads(json.dumps(C._as_lists(h))))        # as dem_check.json holds it
    assert (tmp_path / "check.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_readme_table_shows_the_synthetic_offset(synthetic_check):
    runs, m = synthetic_check
    res = C.analyse(runs, calibration=FIX)
    text = C.readme_table(res, sensitivity=[])
    rows = [ln for ln in text.splitlines() if ln.startswith(f"| {OFFSET_LEG} (reversal")]
    cal = [ln for ln in rows if "| dem-calibrated |" in ln][0]
    # E of the offset leg: seeds 0 and -0.5 N, mean -0.25 ± 0.35 N
    assert "| -0.25 ± 0.35 |" in cal and len(rows) == len(C.LAWS)
    e = C.mean_abs_force_E(res)
    assert set(e) == set(C.LAWS) and e["dem-calibrated"] == pytest.approx(OFFSET_N / 2 / 5, abs=0.01)


def test_kinematics_sensitivity_maps_the_dem_facts_into_the_design_in_si():
    """With the experiment's own kinematics written as DEM facts (a SYNTHETIC summary), the 'DEM' rows are the
    experiment's rows exactly (units: deg and mm into rad and m); a smaller closed angle changes R_T."""
    d = design("45-FJ")
    same = {"experiment_comparison": [
        {"id": "theta_min_45FJ", "S": math.degrees(d.theta_min_rad)},
        {"id": "opening_distance_45FJ", "S": d.opening_distance_m * 1e3},
        {"id": "closing_distance_45FJ", "S": d.closing_distance_m * 1e3}]}
    rows = C.kinematics_sensitivity(FIX, same)
    half = len(rows) // 2
    assert half == len(C.SENSITIVITY_STROKES_MM)
    for a, b in zip(rows[:half], rows[half:]):
        assert a["translation_ratio"] == pytest.approx(b["translation_ratio"], rel=1e-12, abs=1e-15)
    other = json.loads(json.dumps(same))
    other["experiment_comparison"][0]["S"] = 1.0
    assert C.kinematics_sensitivity(FIX, other)[half]["translation_ratio"] != rows[0]["translation_ratio"]
    with pytest.raises(ValueError, match="no theta_min_45FJ"):
        C.dem_kinematics_design({"experiment_comparison": []})


def test_the_checks_result_is_computed_once_per_state_of_its_inputs(tmp_path, monkeypatch):
    """dem_check.result goes through the one cache (validation.records.cache): a second call reads it, a
    changed input computes it again.  (The result is a stub here.)"""
    calls = []
    monkeypatch.setattr(cache, "FOLDER", tmp_path / "cache")
    monkeypatch.setattr(C, "_result", lambda: (calls.append(1), {"analysis": {"status": "stub", "seeds": (1, 2)}})[1])
    data = tmp_path / "table.csv.gz"
    data.write_bytes(b"1")
    monkeypatch.setattr(C, "inputs", lambda runs=None: [data])
    first = C.result()
    assert first == {"analysis": {"status": "stub", "seeds": [1, 2]}} and len(calls) == 1      # strict JSON
    assert C.result() == first and len(calls) == 1                                             # read back
    data.write_bytes(b"2")
    assert C.result() == first and len(calls) == 2                                             # an input changed
