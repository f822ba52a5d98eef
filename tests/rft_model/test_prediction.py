"""The prediction table of issue 10, item 5 (rft_model.prediction): the README holds the generator's
table, the calibrated columns work (on a SYNTHETIC calibration fixture: tests/fixtures/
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

from tests.support import synthetic_dem as S
from rft_model import prediction as P
from validation.records import dem_archive

REPO = Path(__file__).resolve().parents[2]
FIXTURE = REPO / "tests" / "fixtures" / "dem_calibrated_synthetic.json"


def _grid(md: str) -> list[list[str]]:
    """The Markdown block as lines; table lines split into cells."""
    return [[c.strip() for c in ln.strip().strip("|").split("|")] if ln.startswith("|") else [ln]
            for ln in md.strip().splitlines()]


def test_readme_prediction_table_is_the_generators():
    """README.md's block is what `python -m rft_model.prediction --readme` writes from today's calibration
    state.  Cost: the paper-law columns are computed in full (seconds); with a fitted calibration its
    columns are recomputed for 45-FJ at 100 mm only (each takes seconds per seed: the full table is a
    command, not a test), the other calibrated cells are held to be numbers with an uncertainty."""
    cal, status = dem_archive.calibration_status()
    sub = None if cal is None else [("45-FJ", 100.0)]
    table = P.prediction_table(cal, status, calibrated_rows=sub)
    want, got = _grid(P.markdown(table)), _grid(P.readme_block())
    assert len(want) == len(got), "the README's prediction block has another shape: rerun --readme"
    n_laws = len(P.LAWS)
    for w, g in zip(want, got):
        if cal is None or len(w) == 1:
            assert w == g, "README prediction table is stale: python -m rft_model.prediction --readme"
            continue
        for j, (a, b) in enumerate(zip(w, g)):
            calibrated_col = 2 <= j < 2 + n_laws and list(P.LAWS)[j - 2] in P.CALIBRATED_LAWS
            if a == "n/a" and w[0] not in {d for d, _ in P.ROWS}:
                continue                      # an ordering of the calibrated law over rows not recomputed here
            if a or not calibrated_col:
                assert a == b, (w[:2], j)
            elif w[0] in {d for d, _ in P.ROWS}:
                assert "±" in b, (w[:2], j)            # a calibrated number with its seeds' uncertainty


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


def test_cli_readme_refuses_another_calibration_in_one_line():
    p = subprocess.run([sys.executable, "-m", "rft_model.prediction", "--readme", "--calibration", str(FIXTURE)],
                       capture_output=True, text=True, cwd=REPO, timeout=60)
    assert p.returncode == 2 and p.stdout == "" and len(p.stderr.strip().splitlines()) == 1
    assert "--readme" in p.stderr and "Traceback" not in p.stderr


def test_no_gate_holds_a_fitted_parameter_to_the_published_R_T_it_was_fitted_to():
    """The mobilisation lengths that reproduce a published R_T are figures, never inputs of a gate on it."""
    for f in sorted((REPO / "validation" / "scenes").glob("*.json")):
        for g in json.loads(f.read_text()).get("gates", []):
            if str(g.get("reference", "")).startswith("RT_"):
                assert "reproducing" not in g["metric"], (f.name, g["metric"])
