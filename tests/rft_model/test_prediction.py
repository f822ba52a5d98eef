"""The prediction table (rft_model.prediction; tests/validation/test_readme.py holds the README's block to
it): the calibrated columns work (on a SYNTHETIC calibration fixture: tests/fixtures/
dem_calibrated_synthetic.json, plausible constants, not DEM) and say so in one cell, never a number, until
the real calibration is fitted.
"""
from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from rft_model import prediction as P
from tests.support import synthetic_dem as S
from validation.records import dem_archive

REPO = Path(__file__).resolve().parents[2]
FIXTURE = REPO / "tests" / "fixtures" / "dem_calibrated_synthetic.json"


def test_calibrated_columns_on_a_synthetic_calibration_with_the_seeds_uncertainty_and_orderings():
    fix = json.loads(FIXTURE.read_text())
    assert fix["synthetic"] is True and set(fix) >= {"archive_digest", "seeds", "parameters", "per_seed", "u"}
    # the six designs at 100 mm (what the orderings need; the 30 mm row costs the most and adds nothing here)
    t = P.prediction_table(fix, laws=["dem_calibrated"], rows=[r for r in P.ROWS if r[1] == 100.0])
    for r in t["rows"]:
        c = r["laws"]["dem_calibrated"]
        assert math.isfinite(c["translation_ratio"]) and math.isfinite(c["translation_ratio_paper_window"])
        # the two seeds differ by 4 %: a non-zero, small uncertainty
        assert 0 < c["translation_ratio_u"] < 0.1 and c["note"] == ""
    o = t["orderings"]["dem_calibrated"]
    assert set(o) == {"order_45FJ_best"} | {f"order_FJ_beats_noFJ_{a}deg" for a in P.THETA_MAX_DEG}
    assert all(isinstance(v["holds"], bool) and v["holds"] == (v["margin_points"] > 0) for v in o.values())
    e = t["minus_published_points"]["dem_calibrated"]
    row = t["rows"][0]
    assert e["RT_45FJ_100mm_pct"] == pytest.approx(100 * (row["laws"]["dem_calibrated"]["translation_ratio"]
                                                          - row["paper_translation_ratio"]), rel=1e-12)
    md = P.markdown(t)
    rows_md = [ln for ln in md.splitlines() if ln.split("|")[1:2] and ln.split("|")[1].strip() in P.DESIGNS]
    assert "SYNTHETIC" in md and "calibration not" not in md
    assert len(rows_md) == 6 and all(ln.count(" ± ") == 2 for ln in rows_md)


def test_without_a_calibration_the_calibrated_columns_are_one_note_never_a_number(tmp_path):
    cal, status = dem_archive.calibration_status(tmp_path / "absent.json", runs=tmp_path / "runs")
    assert cal is None and status == "calibration not archived: 0 of 2 seeds"
    S.write_archive(tmp_path / "runs", seeds=(11, 13))          # archived (synthetic), not fitted
    assert dem_archive.calibration_status(tmp_path / "absent.json", runs=tmp_path / "runs")[1] == \
        "calibration archived, not fitted: make dem-calibration"
    # rft_model alone reads no archive: it says what to run
    assert P.calibration_status(tmp_path / "absent.json") == \
        (None, "calibration not fitted: make dem-reference, then make dem-calibration")
    t = P.prediction_table(None, status, laws=list(P.CALIBRATED_LAWS), rows=[("45-FJ", 30.0)])
    cells = P._row_cells(t, t["rows"][0])
    assert cells[2:2 + len(P.CALIBRATED_LAWS)] == [status] + [""] * (len(P.CALIBRATED_LAWS) - 1)
    assert all(c["translation_ratio"] is None for c in t["rows"][0]["laws"].values())
    assert all(v is None for v in t["minus_published_points"]["dem_calibrated"].values())


def test_cli_refuses_a_missing_calibration_file_in_one_line(tmp_path):
    p = subprocess.run([sys.executable, "-m", "rft_model.prediction", "--calibration", str(tmp_path / "absent.json")],
                       capture_output=True, text=True, cwd=REPO, timeout=60)
    assert p.returncode == 2 and p.stdout == "" and len(p.stderr.strip().splitlines()) == 1
    assert "absent.json" in p.stderr and "Traceback" not in p.stderr


def test_no_gate_holds_a_fitted_parameter_to_the_published_R_T_it_was_fitted_to():
    """The mobilisation lengths that reproduce a published R_T are figures, never inputs of a gate on it."""
    for f in sorted((REPO / "validation" / "scenes").glob("*.json")):
        for g in json.loads(f.read_text()).get("gates", []):
            if str(g.get("reference", "")).startswith("RT_"):
                assert "reproducing" not in g["metric"], (f.name, g["metric"])
