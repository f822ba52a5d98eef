"""The quasi-static master (validation.run.quasi_static) on RFT pairs: it reproduces rft_model's quasi-static
R_T within 1 point with both laws at 30 and 100 mm, and at a documented step and
regularisation past its defaults; the locked-foot controls (item 3 at the RFT level); the rail friction and
the bad inputs.  Every reference number comes from rft_model, run here."""
from __future__ import annotations

import pytest

from rft_model.designs import design
from rft_model.locomotion import burrow
from validation.analysis.quasi_static_split import front_share
from validation.run.quasi_static import (
    DEFAULT_SPLIT_WIDTH_REL,
    DEFAULT_STEP_M,
    MasterSettings,
    run_rft_master,
)
from validation.studies.master_study import N_CYCLES, STROKES_MM, TOL, feet, laws, period_s

D = design("45-FJ")
LAWS = laws(D)
#: The stability side (docs/coupling.md): three times the default step and ten times the default width,
#: each past the point where the lagged split starts to chatter on these pairs, must stay within 1 point.
HARD = MasterSettings(step_m=3 * DEFAULT_STEP_M, split_width_rel=10 * DEFAULT_SPLIT_WIDTH_REL)


def _ref(d, law, stroke_mm):
    r = burrow(d, stroke_mm * 1e-3, period_s(stroke_mm), n_cycles=N_CYCLES, law=law)
    return [c["displacement_m"] / c["stroke_m"] for c in r.cycles]


@pytest.mark.parametrize("settings", [MasterSettings(), HARD], ids=["default", "hard"])
@pytest.mark.parametrize("stroke_mm", STROKES_MM)
@pytest.mark.parametrize("law", sorted(LAWS))
def test_master_reproduces_quasi_static_rt(law, stroke_mm, settings):
    ref = _ref(D, LAWS[law], stroke_mm)
    r = run_rft_master(D, LAWS[law], stroke_mm * 1e-3, N_CYCLES, settings)
    assert len(r.translation_ratio_per_cycle) == N_CYCLES
    for got, want in zip(r.translation_ratio_per_cycle, ref):
        assert got == pytest.approx(want, abs=TOL)
    # R_T is the anchoring pairs' backslip: 1 - (s_ext + s_con) / stroke, per cycle
    for c, rt in enumerate(r.translation_ratio_per_cycle):
        slip = sum(h["backslip_m"] for h in r.half_strokes if h["cycle"] == c)
        assert rt == pytest.approx(1.0 - slip / (stroke_mm * 1e-3), abs=1e-9)


@pytest.mark.parametrize("foot", ["locked-closed", "locked-open"])
@pytest.mark.parametrize("law", sorted(LAWS))
def test_locked_feet_against_folding(law, foot, capsys):
    """Both pairs locked (at theta_min, at theta_max): the master gives rft_model's R_T for them too; the
    figures beside the folding foot's are printed (what they are, not a target)."""
    d = feet(D)[foot]
    lk = laws(d)[law]
    for stroke_mm in STROKES_MM:
        ref = _ref(d, lk, stroke_mm)
        r = run_rft_master(d, lk, stroke_mm * 1e-3, N_CYCLES)
        assert r.translation_ratio == pytest.approx(ref[-1], abs=TOL)
        fold = run_rft_master(D, LAWS[law], stroke_mm * 1e-3, N_CYCLES).translation_ratio
        with capsys.disabled():
            print(f"\n{law} {stroke_mm:g} mm: {foot} R_T {r.translation_ratio:.4f}, folding {fold:.4f}")


def test_rail_friction_holds_the_body():
    """A rail friction above both pairs' resistances keeps the body still: R_T = 0; none (the default)
    is the rail-free answer; a small one lowers R_T."""
    law = LAWS["paper"]
    free = run_rft_master(D, law, 0.03, 2).translation_ratio
    stuck = run_rft_master(D, law, 0.03, 2, MasterSettings(rail_friction_N=1e3))
    assert stuck.translation_ratio == pytest.approx(0.0, abs=1e-12)
    assert free == pytest.approx(run_rft_master(D, law, 0.03, 2, MasterSettings(rail_friction_N=0.0)).translation_ratio)
    assert run_rft_master(D, law, 0.03, 2, MasterSettings(rail_friction_N=0.3)).translation_ratio < free - TOL


def test_split_rule():
    assert front_share(1.0, 2.0, 0.0) == 1.0 and front_share(2.0, 1.0, 0.0) == 0.0
    assert front_share(1.0, 1.0, 0.1) == 0.5
    assert front_share(1.0, 1.5, 0.0, rail_friction_N=1.0) == 0.5
    assert 0.5 < front_share(1.0, 1.01, 0.1) < 0.6


@pytest.mark.parametrize("kw, word", [({"step_m": 0.0}, "step_m"), ({"split_width_rel": -1.0}, "split_width_rel"),
                                      ({"rail_friction_N": float("nan")}, "rail_friction_N")])
def test_bad_settings(kw, word):
    with pytest.raises(ValueError, match=word) as e:
        run_rft_master(D, LAWS["paper"], 0.03, 1, MasterSettings(**kw))
    assert "\n" not in str(e.value)
