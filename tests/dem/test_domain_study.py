"""The domain study of the closed fold and the baseline's pour scatter that the one-pour
studies are read against: each shipped domain case moves exactly one boundary of the baseline's bed (and adds
only the views' dumps), the rows' changes and their sd units are computed as for every row, and the fold
study pairs a closed fold with its open control on the same pour only.
"""
from __future__ import annotations

import json

import pytest

from validation.analysis.dem_studies import BASELINE, domain_study, fold_study, pour_scatter, scatter_note
from validation.paths import DEM_ARCHIVE
from validation.records.dem_archive import bed_extent
from validation.spec import plans


def test_each_domain_case_moves_one_boundary_of_the_baseline_bed():
    """The summary's extent (records.dem_archive.bed_extent) of each domain case differs from the baseline's in
    one of its three settings (tests/dem/test_plans.py holds the rest of each case to the baseline)."""
    base = next(c for c in plans.plan("fold-study") if c.name == BASELINE)
    cases = plans.plan("domain-study")
    moved = []
    for c in cases:
        a, b = bed_extent(c), bed_extent(base)
        diff = [k for k in a if a[k] != b[k]]
        assert len(diff) == 1, (c.name, a, b)
        moved.append((diff[0], a[diff[0]] > b[diff[0]]))
    # the floor twice deeper, the sides twice wider, the ends once shorter and twice longer
    assert sorted(moved) == sorted([("floor_estimate_mm", True)] * 2 + [("box_y_mm", True)] * 2
                                   + [("box_x_mm", False)] + [("box_x_mm", True)] * 2)


def _run(seed, theta, closing, force=-0.4):
    return {"seed": seed, "status": "fresh", "spheres_lost": 0, "provenance": {"n_spheres": 100, "wall_s": 1.0},
            "facts": {"theta_min_deg": theta, "closing_distance_mm": closing, "force_x_total_end_N": force}}


def _synthetic_summary(base_runs) -> dict:
    """A synthetic summary (made up here, not DEM output): the baseline on the given pours, its open control on
    the first pour, a floor row and a side row on the first pour."""
    def case(name, study, runs, fold="closed", floor=8.9, box_y=100.0):
        return {"name": name, "study": study, "fold": fold, "grain_d_mm": 4.0, "d_min_mm": 2.5, "gap_mm": 5.0,
                "box_x_mm": 200.0, "box_y_mm": box_y, "floor_estimate_mm": floor, "runs": runs}
    return {"cases": [case(BASELINE, "fold", base_runs),
                      case("open", "fold", [_run(15485863, 5.0, 50.0), _run(67867979, 1.0, 40.0)], fold="open-slot"),
                      case("floor", "domain", [_run(15485863, 4.0, 55.0)], floor=20.2),
                      case("side", "domain", [_run(15485863, 3.6, 44.0)], box_y=140.0)]}


def test_domain_rows_are_changes_from_the_baseline_pour_in_baseline_sd():
    base = [_run(15485863, 3.0, 45.0), _run(49979687, 5.0, 50.0), _run(67867979, 1.0, 40.0)]
    s = domain_study(_synthetic_summary(base))
    sc = s["baseline_scatter"]
    assert sc["n_pours"] == 3 and sc["theta_min_deg"]["sd"] == pytest.approx(2.0)
    floor, side = s["rows"]
    assert (floor["boundary"], floor["clearance_change_mm"]) == ("floor", pytest.approx(11.3))
    assert (side["boundary"], side["clearance_change_mm"]) == ("side", pytest.approx(20.0))
    assert floor["theta_min_deg_change"] == pytest.approx(1.0)
    assert floor["theta_min_deg_change_sd"] == pytest.approx(0.5) and floor["theta_min_deg_within_one_sd"] is True
    assert floor["closing_distance_mm_change_sd"] == pytest.approx(10.0 / 5.0)
    assert floor["closing_distance_mm_within_one_sd"] is False
    assert "sd over 3 pours" in s["scatter"]


def test_a_setting_on_several_pours_is_read_by_its_mean_in_standard_errors():
    """The side row on two pours: its mean's change from the baseline's mean over its three pours, in units of
    sd * sqrt(1/2 + 1/3) (sd the baseline's); a setting on one pour has no such line."""
    base = [_run(15485863, 3.0, 45.0), _run(49979687, 5.0, 50.0), _run(67867979, 1.0, 40.0)]
    summary = _synthetic_summary(base)
    summary["cases"][3]["runs"].append(_run(49979687, 1.6, 38.0))
    s = domain_study(summary)
    (m,) = s["per_setting"]
    assert (m["boundary"], m["n_pours"], m["seeds"]) == ("side", 2, [15485863, 49979687])
    assert m["closing_distance_mm"]["mean"] == pytest.approx(41.0)
    assert m["closing_distance_mm_change"] == pytest.approx(-4.0)
    assert m["closing_distance_mm_change_se"] == pytest.approx(-4.0 / (5.0 * (1 / 2 + 1 / 3) ** 0.5))
    assert m["theta_min_deg_change_se"] == pytest.approx(-0.4 / (2.0 * (1 / 2 + 1 / 3) ** 0.5))


def test_one_baseline_pour_gives_changes_but_no_verdict():
    s = domain_study(_synthetic_summary([_run(15485863, 3.0, 45.0)]))
    assert s["rows"][0]["theta_min_deg_change"] == pytest.approx(1.0)
    assert s["rows"][0]["theta_min_deg_change_sd"] is None and s["rows"][0]["theta_min_deg_within_one_sd"] is None
    assert s["scatter"] == scatter_note(pour_scatter(None))


def test_closed_minus_open_pairs_runs_on_the_same_pour_only():
    base = [_run(15485863, 3.0, 45.0), _run(49979687, 5.0, 50.0), _run(67867979, 2.0, 40.0)]
    f = fold_study(_synthetic_summary(base))
    assert [(d["seed"], d["theta_min_closed_minus_open_deg"]) for d in f["closed_minus_open"]] == \
        [(15485863, pytest.approx(-2.0)), (67867979, pytest.approx(1.0))]
    (pc,) = [c for c in f["per_case"] if c["name"] == BASELINE]
    assert pc["theta_min_deg"]["mean"] == pytest.approx(10.0 / 3)


def test_the_archived_summary_holds_the_domain_study_as_the_archive_gives_it():
    summary = json.loads((DEM_ARCHIVE / "summary.json").read_text())
    assert summary["domain_study"] == json.loads(json.dumps(domain_study(summary)))


def test_each_candidate_cause_says_whether_any_of_its_runs_reaches_the_band():
    """The closed angle's causes on the synthetic summary: the closed folds (the baseline's three pours) and the
    open control, one of whose runs is set inside the band here; the causes no run varies say so."""
    from validation.analysis.dem_studies import UNTESTED_CAUSES, closed_angle_causes
    summary = _synthetic_summary([_run(15485863, 3.0, 45.0), _run(49979687, 5.0, 50.0), _run(67867979, 1.0, 40.0)])
    summary["cases"][1]["runs"][0]["facts"]["theta_min_deg"] = 8.0
    rows = {r["cause"]: r for r in closed_angle_causes(summary, band_lo_deg=7.0)}
    fold = rows["the grains too coarse for the margin"]
    assert (fold["n_runs"], fold["theta_min_hi_deg"], fold["verdict"]) == (3, 5.0, "no run reaches the band (3 runs)")
    assert rows["the open slot (nothing closing the fold end)"]["verdict"] == "reaches the band in 1 of 2 runs"
    assert rows["the bed bounding the foot"]["n_runs"] == 2                  # the floor and side rows
    assert rows["the hinge damping"]["verdict"] == "not run"
    assert all(rows[c]["verdict"] == v for c, _what, v in UNTESTED_CAUSES)
