"""The reference is the case the plans flag ("reference": true), and every reader of it reads the flag: the
experiment comparison (analysis.dem_facts.reference_case), the cost ladder's finest DEM
(studies.cost.finest_dem_case) and the closed angle's claim (studies.claims).  Flipping the flags in a copy
of the plans moves them all, so the closed-fold reference takes over by that one edit."""
from __future__ import annotations

import json

import pytest

from validation.analysis.dem_facts import reference_case
from validation.paths import DEM_ARCHIVE
from validation.spec import plans
from validation.studies import claims, cost

OPEN_FJ, CLOSED_FJ = "ref-45-FJ-reversal-buried-d4", "refc-45-FJ-reversal-buried-closed-zone-d2.5"


def _flag(plan_dir, name: str, value: bool):
    path = plan_dir / f"{name}.json"
    data = json.loads(path.read_text())
    for c in data["cases"]:
        c["reference"] = value
    path.write_text(json.dumps(data))


def test_today_every_reader_names_the_case_the_plans_flag():
    summary = json.loads((DEM_ARCHIVE / "summary.json").read_text())
    assert plans.reference_case("45-FJ").name == OPEN_FJ
    assert {d: c.name for d, c in plans.reference_cases().items()} == {
        d: reference_case(summary, d)["name"] for d in ("45-FJ", "45-noFJ")}
    assert cost.finest_dem_case().name == reference_case(summary, "45-FJ")["name"]
    pours = [r["facts"]["theta_min_deg"] for r in reference_case(summary, "45-FJ")["runs"]]
    assert claims._theta_min(summary)["reference"] == pours and len(pours) == 4


def test_flipping_the_flags_in_the_plans_moves_every_reader(plan_dir):
    _flag(plan_dir, "reference", False)
    _flag(plan_dir, "reference-closed", True)
    assert {d: c.name for d, c in plans.reference_cases().items()} == {
        "45-FJ": CLOSED_FJ, "45-noFJ": "refc-45-noFJ-reversal-buried-closed-zone-d2.5"}
    case = cost.finest_dem_case()
    assert case.name == CLOSED_FJ and case.scene.fold == "closed" and len(case.scene.legs) == 3
    # the ladder compares the opening and the closing only: the closed-fold drag's reopening leg is not in it
    table = cost._rft_reversal_table(0.0)
    assert sorted(table["leg"].unique()) == [0, 1]
    assert table["displacement_mm"].max() == pytest.approx(1e3 * sum(case.scene.legs[:2]))


def test_two_flagged_cases_of_a_design_are_refused_in_one_line(plan_dir):
    _flag(plan_dir, "reference-closed", True)
    with pytest.raises(ValueError, match=rf"^validation/plans flag two reference cases of 45-FJ: {OPEN_FJ} and "
                                         rf"{CLOSED_FJ}; flag one per design$"):
        plans.reference_case("45-FJ")


def test_the_closed_angle_claim_reads_the_flagged_case_not_a_name():
    """A synthetic summary (two cases of 45-FJ, the open-slot one no longer flagged): the claim's pours are
    the flagged case's."""
    summary = {"cases": [
        {"name": OPEN_FJ, "design": "45-FJ", "reference": False, "runs": [{"facts": {"theta_min_deg": 1.0}}]},
        {"name": CLOSED_FJ, "design": "45-FJ", "reference": True,
         "runs": [{"facts": {"theta_min_deg": 7.0}}, {"facts": {"theta_min_deg": 9.0}}]}]}
    th = claims._theta_min(summary)
    assert th["reference"] == [7.0, 9.0] and th["reference_sd"] == pytest.approx(2 ** 0.5)


def test_a_closed_fold_reference_run_leaves_the_grain_study_alone():
    """The committed summary with a closed-fold reference case added (a synthetic copy of the open-slot one on a
    graded bed, made here): the grain study, and so the experiment comparison's grid uncertainty, is the same."""
    from validation.analysis.dem_facts import grain_study
    summary = json.loads((DEM_ARCHIVE / "summary.json").read_text())
    before = grain_study(summary)
    ref = reference_case(summary, "45-FJ")
    summary["cases"].append({**ref, "name": CLOSED_FJ, "reference": False, "fold": "closed", "d_min_mm": 2.5})
    assert grain_study(summary) == before and before["sizes_mm"] == sorted(set(before["sizes_mm"]))
