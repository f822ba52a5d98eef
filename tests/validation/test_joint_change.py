"""What the closed joint changes (validation.analysis.joint_change): the open-slot reference's facts beside the
closed-fold reference's, per pour, with the pours not archived named, and the same table in summary.json,
the README and the report."""
from __future__ import annotations

import html
import json

import pytest

from rft_model.references import published
from validation.analysis.joint_change import joint_change
from validation.paths import DEM_ARCHIVE, REPO
from validation.records.dem_tables import joint_rows, joint_table
from validation.spec.plans import summary_cases


def _planned() -> list[dict]:
    return [{"name": c.name, "design": c.scene.design_name, "fold": c.scene.fold, "seeds": list(c.seeds),
             "legs": len(c.scene.legs), "reference": c.reference} for c in summary_cases() if c.study == "reference"]


def _run(seed, **facts):
    return {"seed": seed, "status": "fresh", "facts": facts}


def test_a_partly_archived_closed_fold_names_its_missing_pours():
    """A synthetic summary (made up here, not the archive's): the open-slot case on two pours, the closed-fold
    case on one of its four, a second closed pour failed."""
    planned = [{"name": "open", "design": "45-FJ", "fold": "open-slot", "seeds": [1, 2], "legs": 2, "reference": True},
               {"name": "closed", "design": "45-FJ", "fold": "closed", "seeds": [1, 2, 3, 4], "legs": 3,
                "reference": False}]
    summary = {"cases": [
        {"name": "open", "runs": [_run(1, theta_min_deg=1.0, opening_O1_sign=1.0),
                                  _run(2, theta_min_deg=3.0, opening_O1_sign=-1.0)]},
        {"name": "closed", "runs": [_run(1, theta_min_deg=9.0, opening_O1_sign=-1.0, reopening_deg_20mm=20.0)]}],
        "failed_runs": [{"case": "closed", "seed": 2, "error": "x"}]}
    block = joint_change(summary, planned)
    (d,) = block["designs"]
    rows = {r["fact"]: r for r in d["rows"]}
    th = rows["theta_min_deg"]
    assert th["open"]["stats"]["mean"] == 2.0 and th["closed"]["n_archived"] == 1
    assert [p["status"] for p in th["closed"]["pours"]] == ["fresh", "failed", "not archived", "not archived"]
    assert th["closed_minus_open"] == 7.0 and th["closed_minus_open_sd"] == pytest.approx(7.0 / 2 ** 0.5)
    band = published("theta_min_FJ_deg")
    assert th["band"]["D"] == band.value and th["closed"]["meets_band"] == (abs(9.0 - band.value) <= band.tolerance)
    assert rows["opening_O1_sign"]["open"]["meets_band"] is False and rows["opening_O1_sign"]["closed"]["meets_band"]
    assert rows["reopening_deg_20mm"]["open"]["in_drag"] is False
    text = {r[1]: r for r in joint_rows(block)}
    assert text["theta_min, deg"][5] == "9; 3 of 4 failed or not archived"
    assert text["opening distance, mm"][5] == "not reached; 3 of 4 failed or not archived"
    assert text["reopening 20 mm into the anchoring after a full close, deg"][3].startswith("not in this drag")


def test_the_summary_carries_the_table_of_both_reference_sets_and_the_readme_shows_it():
    summary = json.loads((DEM_ARCHIVE / "summary.json").read_text())
    assert summary["joint_change"] == json.loads(json.dumps(joint_change(summary, _planned())))
    designs = {d["design"]: d for d in summary["joint_change"]["designs"]}
    assert sorted(designs) == ["45-FJ", "45-noFJ"]
    assert designs["45-FJ"]["open_case"] == "ref-45-FJ-reversal-buried-d4"
    assert designs["45-FJ"]["closed_case"] == "refc-45-FJ-reversal-buried-closed-zone-d2.5"
    readme = (REPO / "README.md").read_text()
    assert "\n".join(joint_table(summary["joint_change"])).strip() in readme


def test_the_report_shows_the_table_after_the_experiment_comparison():
    from reports.dem_reference import section
    summary = json.loads((DEM_ARCHIVE / "summary.json").read_text())
    page = section(summary, [])
    at = page.index("<h3>What the closed joint changes</h3>")
    assert page.index("<h3>Reference configuration against the experiment</h3>") < at < page.index("<h3>Every case</h3>")
    rows = joint_rows(summary["joint_change"])
    assert rows and all(f"<td>{html.escape(c)}</td>" in page for r in rows for c in r)
