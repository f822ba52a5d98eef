"""The sensitivity study of the closed fold: each shipped case changes exactly one setting
of its baseline (the hinge's damping or rate cap, or the grain-foot friction) and nothing else, its range was
fixed in the plan; the summary's rows and slopes are computed from the archive the same way for every row.
"""
from __future__ import annotations

import copy
import json

import pytest

from validation.analysis.dem_studies import SENSITIVITY_BASELINE, sensitivity_study
from validation.paths import DEM_ARCHIVE
from validation.spec import plans

#: where each setting lives in Case.as_dict()
_WHERE = {"hinge_damping_Nms": ("scene", "hinge_damping_Nms"), "omega_cap_rad_s": ("scene", "omega_cap_rad_s"),
          "friction_foot": ("bed", "friction_foot")}


def _without(d: dict, part: str, key: str) -> dict:
    d = copy.deepcopy(d)
    for k in ("name", "study", "note"):
        d.pop(k)
    d[part].pop(key)
    return d


def test_each_sensitivity_case_changes_one_setting_of_the_baseline_and_nothing_else():
    base = next(c for c in plans.plan("fold-study") if c.name == SENSITIVITY_BASELINE)
    cases = plans.plan("sensitivity-study")
    assert len(cases) == 6
    changed = []
    for c in cases:
        a, b = c.as_dict(), base.as_dict()
        diff = [s for s, (part, key) in _WHERE.items() if a[part][key] != b[part][key]]
        assert len(diff) == 1, (c.name, diff)
        part, key = _WHERE[diff[0]]
        assert _without(a, part, key) == _without(b, part, key), c.name
        assert c.seeds == base.seeds[:1]              # the baseline's first pour
        changed.append((diff[0], a[part][key] / b[part][key]))
    # each setting at both ends of its stated range (a decade for the hinge law, 0.4-0.9 for the friction)
    assert sorted(changed) == sorted([("hinge_damping_Nms", 10.0), ("hinge_damping_Nms", 0.1),
                                      ("omega_cap_rad_s", 0.2), ("omega_cap_rad_s", 5.0),
                                      ("friction_foot", 0.9 / 0.73), ("friction_foot", 0.4 / 0.73)])


def _synthetic_summary() -> dict:
    """A synthetic summary (made up here, not DEM output): the baseline and two damping rows."""
    def case(name, study, damping, theta, closing, seed=15485863):
        return {"name": name, "study": study, "hinge_damping_Nms": damping, "omega_cap_rad_s": 5.0,
                "friction_foot": 0.73,
                "runs": [{"seed": seed, "status": "fresh", "spheres_lost": 0,
                          "facts": {"theta_min_deg": theta, "closing_distance_mm": closing,
                                    "force_x_total_end_N": -0.4},
                          "provenance": {"n_spheres": 100, "wall_s": 1.0}}]}
    return {"cases": [case(SENSITIVITY_BASELINE, "fold", 1e-3, 3.0, 45.0),
                      case("sens-a", "sensitivity", 1e-2, 7.0, 60.0),
                      case("sens-b", "sensitivity", 1e-4, 2.0, 40.0)]}


def test_rows_are_changes_from_the_baseline_on_the_same_pour_and_slopes_per_decade():
    s = sensitivity_study(_synthetic_summary())
    assert [r["value"] for r in s["rows"]] == [1e-4, 1e-2]
    assert [r["theta_min_deg_change"] for r in s["rows"]] == pytest.approx([-1.0, 4.0])
    (slope,) = s["slopes"]
    assert slope["per"] == "decade"
    assert slope["theta_min_deg_per"] == pytest.approx((7.0 - 2.0) / 2.0)
    assert slope["closing_distance_mm_per"] == pytest.approx((60.0 - 40.0) / 2.0)


def test_a_row_that_changes_two_settings_or_another_pour_gives_no_change():
    summary = _synthetic_summary()
    summary["cases"][1]["friction_foot"] = 0.9          # two settings changed: not a sensitivity row
    summary["cases"][2]["runs"][0]["seed"] = 49979687     # another pour: no change from the baseline's pour
    s = sensitivity_study(summary)
    assert [r["name"] for r in s["rows"]] == ["sens-b"]
    assert s["rows"][0]["theta_min_deg_change"] is None
    assert s["slopes"] == []


def test_the_archived_summary_holds_the_study_as_the_archive_gives_it():
    summary = json.loads((DEM_ARCHIVE / "summary.json").read_text())
    assert summary["sensitivity_study"] == json.loads(json.dumps(sensitivity_study(summary)))


# ---- reopening_deg_20mm: the angle 20 mm into the anchoring that follows a full close ----

def _two_legs(close_deg, reopen_deg_per_mm, settled=True):
    """A synthetic two-leg table (made up here, not DEM output): a 60 mm penetrating leg that closes from
    45 deg to close_deg (flat over its last 20 mm when settled, still closing at 1 deg/mm otherwise), then a
    40 mm anchoring leg that opens at reopen_deg_per_mm."""
    import numpy as np
    import pandas as pd
    s0 = np.arange(0.0, 60.0 + 1e-9, 0.25)
    th0 = (np.maximum(close_deg, 45.0 - 45.0 / 40.0 * s0) if settled else 45.0 - 0.6 * s0)
    s1 = np.arange(0.0, 40.0 + 1e-9, 0.25)
    th1 = np.minimum(45.0, th0[-1] + reopen_deg_per_mm * s1)
    s = np.concatenate([s0, 60.0 + s1])
    th = np.concatenate([th0, th1])
    leg = np.concatenate([np.zeros_like(s0), np.ones_like(s1)]).astype(int)
    return pd.DataFrame({"displacement_mm": s, "theta_left_deg": th, "theta_right_deg": th, "leg": leg})


def test_reopening_is_the_angle_twenty_mm_into_the_anchoring_after_a_full_close():
    from validation.analysis.dem_facts import reopening_facts
    from validation.spec.dem import FootScene
    scene = FootScene(design_name="45-FJ", drive="closing", legs_m=(0.06, 0.04))
    f = reopening_facts(_two_legs(2.0, 0.5), scene)
    assert f["theta_before_reopening_deg"] == pytest.approx(2.0)
    assert f["reopening_deg_20mm"] == pytest.approx(2.0 + 0.5 * 20.0)
    # a foot still closing at the end of the penetrating leg has not closed fully: no reopening fact
    assert reopening_facts(_two_legs(2.0, 0.5, settled=False), scene) == {}
    # an opening-first run's first anchoring leg follows no close
    assert reopening_facts(_two_legs(2.0, 0.5), FootScene(design_name="45-FJ", drive="opening",
                                                            legs_m=(0.06, 0.04))) == {}
