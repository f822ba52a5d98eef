"""Backslip per half-stroke (validation.analysis.backslip): the one reading of a periodic R_T
as the anchoring pair's slip back, held against the quasi-static master's own bookkeeping of each half-stroke,
and the comparison's arithmetic on a synthetic table."""
from __future__ import annotations

import math

import pytest

from rft_model.designs import design
from validation.analysis.backslip import backslip_comparison, backslip_mm
from validation.run.quasi_static import run_rft_master
from validation.studies.master_study import laws


def test_backslip_is_what_the_master_measures_over_each_half_stroke():
    """The last cycle of a real RFT burrower run (the paper law, 30 mm): its R_T read as a backslip equals the
    mean of its two half-strokes' slips the master added up exchange by exchange."""
    d = design("45-FJ")
    r = run_rft_master(d, laws(d)["paper"], 0.030, 4)
    last = [h["backslip_m"] * 1e3 for h in r.half_strokes if h["cycle"] == 3]
    assert len(last) == 2
    assert backslip_mm(r.translation_ratio, 30.0) == pytest.approx(sum(last) / 2, abs=1e-9)


def _synthetic():
    """Made up here (not a model's or the paper's output): one stroke, one law, a DEM burrower with three feet."""
    pred = {"laws": {"law": "a law"},
            "rows": [{"design": "45-FJ", "stroke_mm": 30.0, "paper_translation_ratio": 0.3,
                      "laws": {"law": {"translation_ratio": 0.1, "translation_ratio_u": 0.02}}}]}

    def case(foot, mean, sd, n=4):
        return {"design": "45-FJ", "stroke_mm": 30.0, "foot": foot, "name": foot, "n_seeds": n, "n_seeds_planned": n,
                "backslip_mm": {"mean": mean, "sd": sd}, "translation_ratio": {"mean": 1 - 2 * mean / 30.0},
                "fresh": True}
    dem = {"cases": [case("folding", 12.0, 1.0), case("locked-open", 14.0, 2.0), case("locked-closed", 12.5, None, 1)]}
    return pred, dem


def test_the_comparison_gives_e_in_mm_and_points_and_folding_against_locked():
    pred, dem = _synthetic()
    (row,) = backslip_comparison(pred, dem)["rows"]
    assert row["experiment_backslip_mm"] == pytest.approx(10.5)
    (law,) = row["fidelities"]
    assert law["backslip_mm"] == pytest.approx(13.5) and law["u_mm"] == pytest.approx(0.3)
    assert law["E_experiment"]["mm"] == pytest.approx(3.0)
    assert law["E_experiment"]["points"] == pytest.approx(-20.0)          # 3 mm at 30 mm: 20 points less
    assert law["E_dem_burrower"]["mm"] == pytest.approx(1.5)
    lo, lc = row["folding_against_locked"]
    assert lo["folding_minus_locked_mm"] == pytest.approx(-2.0)
    assert lo["se_mm"] == pytest.approx(math.hypot(0.5, 1.0)) and lo["z"] == pytest.approx(-2.0 / math.hypot(0.5, 1.0))
    assert lc["folding_minus_locked_mm"] == pytest.approx(-0.5) and lc["se_mm"] is None   # one pour: no se


def test_without_a_dem_burrower_run_nothing_is_compared_with_it():
    pred, _ = _synthetic()
    (row,) = backslip_comparison(pred, {"cases": []})["rows"]
    assert row["fidelities"][0]["E_dem_burrower"] == {"mm": None, "points": None}
    assert all(c["folding_minus_locked_mm"] is None for c in row["folding_against_locked"])
