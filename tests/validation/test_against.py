"""Scenes against the paper's published points and a lab's data (validation.analysis.against), and gates on them."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from rft_model.references import published
from validation.job import kinds
from validation.spec.gates import SceneError
from validation.spec.scenes import load_scene, parse_scene

REPO = Path(__file__).resolve().parents[2]
#: A scene of a lab's own, on SYNTHETIC data sets (tests/support/make_lab_fixtures.py): test fixtures, not shipped.
LAB_DATA = REPO / "tests" / "fixtures" / "lab"
LAB_SCENE = REPO / "tests" / "fixtures" / "scenes" / "45FJ_lab_synthetic.json"


def test_a_scene_naming_lab_data_runs_and_reports_E_against_each_data_set(tmp_path):
    m = kinds.run(load_scene(LAB_SCENE), tmp_path)
    video = m["lab_references"]["45FJ_video_synthetic"]
    force = m["lab_references"]["45FJ_force_synthetic"]
    assert video["synthetic"] and force["synthetic"]
    assert video["per_fidelity"]["rft"]["rms_E"] < video["u_D"]          # the fixture is RFT + noise + a slow start
    assert force["per_fidelity"]["rft"]["rms_E_over_u_D"] > 1.0         # ... + invented mounding: E shows it
    assert (tmp_path / "E_45FJ_force_synthetic_rft.csv").exists()
    op = m["published_points"]["open_distance_45FJ_mm"]
    assert op["D"] == published("open_distance_45FJ_mm").value and op["E"]["rft"] == pytest.approx(op["S"]["rft"] - op["D"])


def test_burrow_scene_E_is_in_the_published_unit_with_u_D(tmp_path):
    sc = parse_scene({"kind": "burrow", "name": "b30", "stroke_mm": 30, "n_cycles": 2, "fidelities": ["rft"]})
    m = kinds.run(sc, tmp_path)
    e = m["published_points"]["RT_45FJ_30mm_pct"]
    assert e["unit"] == "%" and e["u_D"] == published("RT_45FJ_30mm_pct").tolerance
    assert e["E"]["rft"] == pytest.approx(100 * m["translation_ratio_rft"] - e["D"])


def test_a_gate_holding_E_to_u_D_reads_the_tolerance_from_the_references():
    g = {"metric": "published_points.RT_45FJ_100mm_pct.E.rft", "op": "|x| <=", "value": "u_D",
         "reference": "RT_45FJ_100mm_pct", "why": "w"}
    sc = parse_scene({"kind": "burrow", "name": "b", "gates": [g]})
    assert sc.gates[0].value == published("RT_45FJ_100mm_pct").tolerance
    with pytest.raises(SceneError, match="reference must be the id of a published point"):
        parse_scene({"kind": "burrow", "name": "b", "gates": [dict(g, value=1.0, reference="Table 1")]})
    with pytest.raises(SceneError, match="u_D"):
        parse_scene({"kind": "burrow", "name": "b", "gates": [dict(g, op="<")]})


def test_a_scene_naming_a_broken_data_set_is_refused_in_one_line_naming_file_row_column(tmp_path):
    import shutil
    lab = tmp_path / "lab"
    shutil.copytree(LAB_DATA, lab)
    f = lab / "video_45FJ_reversal.csv"
    lines = f.read_text().splitlines()
    lines[9] = lines[9].replace(lines[9].split(",")[2], "NaN", 1)
    f.write_text("\n".join(lines) + "\n")
    data = json.loads(LAB_SCENE.read_text())
    data["references"] = ["lab/video_45FJ_reversal.json"]
    scene = tmp_path / "scene.json"
    scene.write_text(json.dumps(data))
    p = subprocess.run([sys.executable, "-m", "validation", "run", str(scene), "--out", str(tmp_path / "out"),
                        "--history", str(tmp_path / "h.sqlite")], capture_output=True, text=True, cwd=REPO)
    assert p.returncode == 2, p.stderr
    line = p.stderr.strip().splitlines()
    assert len(line) == 1 and "video_45FJ_reversal.csv: row 10, column 'y_bar'" in line[0], line
    assert not (tmp_path / "out").exists() and not (tmp_path / "h.sqlite").exists()


def test_the_lab_data_are_part_of_the_scene_content(tmp_path):
    import shutil
    shutil.copytree(LAB_DATA, tmp_path / "lab")
    data = json.loads(LAB_SCENE.read_text())
    data["references"] = ["lab/video_45FJ_reversal.json"]
    scene = tmp_path / "scene.json"
    scene.write_text(json.dumps(data))
    before = load_scene(scene).content_hash
    f = tmp_path / "lab" / "video_45FJ_reversal.csv"
    f.write_text(f.read_text().replace("0.0000,", "0.0001,", 1))
    assert load_scene(scene).content_hash != before
    moved = tmp_path / "elsewhere"
    shutil.copytree(tmp_path, moved, ignore=shutil.ignore_patterns("elsewhere"))
    assert load_scene(moved / "scene.json").content_hash == load_scene(scene).content_hash   # not the paths
