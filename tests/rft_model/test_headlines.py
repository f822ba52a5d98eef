"""The RFT model's headline figures against their golden file (rft_model/golden/headlines.json).

Tolerances (rft_model.headlines.TOLERANCES): 0.05 deg for an optimum theta_max, 0.15 mm for a stroke or a
mobilisation length, 5e-4 (0.05 points) for a translation ratio.  A failure here means a headline
prediction moved: if the move is intended, regenerate deliberately (make golden-rft) and review the diff.
"""
from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

from rft_model import forces
from rft_model import headlines as H

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def now():
    return H.headline_figures(("work_map", "translation_ratio", "effects"))


def test_headline_figures_match_the_golden_file(now):
    golden = H.read_golden()
    bad = H.compare(now, {g: golden[g] for g in now})
    assert not bad, "headline figures moved:\n" + "\n".join(bad)


def test_the_golden_mobilisation_lengths_still_reproduce_the_published_R_T():
    """The calibration pinned by what it means (cheaper than re-solving it): the model at each golden d_m
    gives the published R_T within the R_T tolerance (R_T moves about 4 points per mm of d_m here)."""
    from rft_model.designs import design
    from rft_model.locomotion import burrow
    from rft_model.references import BURROWER_RUNS, paper_period_s, value
    golden = H.read_golden()["mobilisation_calibration"]
    for s_mm, (rt_id, _) in BURROWER_RUNS.items():
        dm_mm = golden[f"d_m_reproducing_{rt_id}"]["value"]
        rt = burrow(design("45-FJ"), s_mm * 1e-3, paper_period_s(s_mm), mobilisation_m=dm_mm * 1e-3).translation_ratio
        assert rt == pytest.approx(value(rt_id), abs=H.TOLERANCES["fraction"]), rt_id


def test_the_golden_file_holds_every_readme_figure():
    g = H.read_golden()
    assert len(g["work_map"]) == len(H.WORKMAP_STROKES_MM) + 1
    assert len(g["translation_ratio"]) == len(H.RT_CASES) * len(H.MOBILISATION_MM)
    assert len(g["effects"]) == 2 * (len(H.EFFECTS_MOBILISATION_MM) + 2 * len(H.COMPLIANCE_BAND_N_PER_M))
    assert all(v["value"] is not None for v in g["mobilisation_calibration"].values())


def test_a_30_percent_stronger_penetration_moves_the_work_map_out_of_tolerance(monkeypatch):
    """The golden comparison is not vacuous: penetrating work x 1.3 moves the 60 mm optimum by several
    degrees and the 60-beats-45 stroke by over 10 mm, and compare() names both."""
    plain = forces.StageForces.plate_penetrate
    monkeypatch.setattr(forces.StageForces, "plate_penetrate", lambda self, th: 1.3 * plain(self, th))
    bad = H.compare(H.headline_figures(("work_map",)), {"work_map": H.read_golden()["work_map"]})
    names = " ".join(bad)
    assert "optimum_theta_max_at_60mm" in names and "stroke_where_60_beats_45" in names


def test_only_the_deliberate_command_writes_the_golden_file():
    p = subprocess.run(["git", "-C", str(ROOT), "grep", "-l", "write_golden("], capture_output=True, text=True)
    assert set(p.stdout.split()) == {"rft_model/headlines.py", "tests/rft_model/test_headlines.py"}


def test_the_paper_laws_effects_are_pinned_and_ordered(now):
    """The paper law's R_T over the paper's cycle window and with the stated compliance band (README; the
    golden comparison above holds them)."""
    e = now["effects"]
    # the band lowers R_T, the stiffer end less: 2,000 < 10,000 N/m < rigid
    rigid = now["translation_ratio"]["45-FJ_30mm_dm0mm"]["value"]
    assert e["45-FJ_30mm_dm0mm_k2000N_per_m"]["value"] < e["45-FJ_30mm_dm0mm_k10000N_per_m"]["value"] < rigid
