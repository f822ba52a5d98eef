"""The lab-data importers (validation.spec.importers) on the synthetic fixtures of tests/support/make_lab_fixtures.py."""
from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rft_model.designs import design
from rft_model.forces import stage_path
from tests.support import make_lab_fixtures as MF
from validation.spec.importers import (
    DataError,
    import_dataset,
    load_dataset,
    path_and_legs,
)

LAB = MF.OUT
VIDEO, FORCE = LAB / "video_45FJ_reversal.json", LAB / "ft_45FJ_reversal.json"


def test_the_fixtures_are_what_the_script_writes_and_say_they_are_synthetic(tmp_path):
    MF.write(tmp_path)
    for f in sorted(LAB.iterdir()):
        assert (tmp_path / f.name).read_bytes() == f.read_bytes(), f"{f.name}: rerun tests/support/make_lab_fixtures.py"
        text = f.read_text()
        assert "SYNTHETIC" in (text.splitlines()[0] if f.suffix == ".csv" else json.loads(text)["description"])
    assert load_dataset(VIDEO).synthetic and load_dataset(FORCE).synthetic


def test_video_gives_theta_of_x_per_plate_as_it_was_generated():
    df = import_dataset(VIDEO)
    assert set(df.leg) == {0, 1}
    turn = df.displacement_mm[df.leg == 0].iloc[-1]
    assert turn == pytest.approx(MF.STROKE_MM, abs=1.0)
    d = design("45-FJ").with_(depth_m=MF.DEPTH_MM * 1e-3)
    p = stage_path(d, "reversal", 2 * MF.STROKE_MM * 1e-3, n=2001, reverse_at_m=MF.STROKE_MM * 1e-3)
    truth = np.degrees(np.interp(df.displacement_mm, p["x_m"] * 1e3, p["theta_rad"]))
    late = df.displacement_mm > 60          # after the fixture's invented slow start has died out
    rms = float(np.sqrt(np.mean((df.theta_deg[late] - truth[late]) ** 2)))
    assert rms < 0.6                         # 0.4 deg tracking noise per plate
    assert np.allclose(df.theta_left_deg, df.theta_right_deg, atol=2.0)


def test_force_log_is_intruder_subtracted_and_normalised_by_the_closed_force():
    df = import_dataset(FORCE)
    d = design("45-FJ").with_(depth_m=MF.DEPTH_MM * 1e-3)
    p = stage_path(d, "reversal", 2 * MF.STROKE_MM * 1e-3, n=2001, reverse_at_m=MF.STROKE_MM * 1e-3)
    x_mm, feet = p["x_m"] * 1e3, 2 * p["force_plate_N"]               # the pair without its intruder
    lo, hi = load_dataset(FORCE).extra["F_c_window_mm"]
    assert df.attrs["F_c_N"] == pytest.approx(float(np.mean(feet[(x_mm >= lo) & (x_mm <= hi)])), rel=0.01)
    assert df.attrs["sample_rate_Hz"] == pytest.approx(MF.RATE_HZ, rel=1e-3)
    window = (df.displacement_mm >= lo) & (df.displacement_mm <= hi)
    assert float(df.force_over_Fc[window].mean()) == pytest.approx(1.0, abs=1e-9)
    # the intruder is gone: early in the closing leg the feet alone carry what the model's plates carry
    closing = (df.leg == 1) & (df.displacement_mm > 120) & (df.displacement_mm < 180)
    truth = np.interp(df.displacement_mm[closing], x_mm, feet)
    assert float(np.mean(df.resistance_N[closing] - truth)) == pytest.approx(0.0, abs=0.02)
    # the fixture's invented mounding shows late in the opening
    late_open = (df.leg == 0) & (df.displacement_mm > 80)
    extra = df.resistance_N[late_open] - np.interp(df.displacement_mm[late_open], x_mm, feet)
    assert float(extra.mean()) > 0.5


def test_speed_instead_of_position_gives_the_same_path(tmp_path):
    shutil.copytree(LAB, tmp_path / "lab")
    for key in ("run", "intruder_only"):
        f = tmp_path / "lab" / f"ft_45FJ_{key}.csv"
        lines = f.read_text().splitlines()
        t = np.array([float(r.split(",")[0]) for r in lines[2:]])
        x = np.array([float(r.split(",")[4]) for r in lines[2:]])
        v = np.gradient(x, t)
        f.write_text("\n".join(lines[:1] + [lines[1] + ",arm_vx"] + [r + f",{vi:.6f}" for r, vi in zip(lines[2:], v)]) + "\n")
    ds = json.loads(FORCE.read_text())
    ds["columns"] = {"time": "time", "force_x": "Fx", "speed": "arm_vx"}
    ds["units"] = {"time": "s", "force": "N", "speed": "mm/s"}
    (tmp_path / "lab" / "speed.json").write_text(json.dumps(ds))
    a, b = import_dataset(FORCE), import_dataset(tmp_path / "lab" / "speed.json")
    assert b.displacement_mm.iloc[-1] == pytest.approx(a.displacement_mm.iloc[-1], abs=0.5)
    assert b.attrs["F_c_N"] == pytest.approx(a.attrs["F_c_N"], rel=0.01)


def test_jitter_does_not_start_a_leg():
    x = np.concatenate([np.linspace(0, -50, 200), np.linspace(-50, 0, 200)])
    x = x + np.random.default_rng(3).normal(0, 0.1, x.size)
    path, leg = path_and_legs(x)
    assert leg.max() == 1 and path[-1] == pytest.approx(100, abs=1.0)


def _cli(ds):
    return subprocess.run([sys.executable, "-m", "validation", "import", str(ds)], capture_output=True, text=True,
                          cwd=Path(__file__).resolve().parents[2])


def _corrupt(tmp_path, json_name, csv_name, edit_csv=None, edit_json=None):
    lab = tmp_path / "lab"
    shutil.copytree(LAB, lab)
    if edit_csv:
        f = lab / csv_name
        f.write_text(edit_csv(f.read_text().splitlines()))
    if edit_json:
        f = lab / json_name
        d = json.loads(f.read_text())
        edit_json(d)
        f.write_text(json.dumps(d))
    return lab / json_name, lab / csv_name


def _set_cell(lines, row, col, value):
    cells = lines[row - 1].split(",")
    cells[col] = value
    lines[row - 1] = ",".join(cells)
    return "\n".join(lines) + "\n"


BAD = {
    "missing column": ("video_45FJ_reversal.json", "video_45FJ_reversal.csv",
                       lambda L: "\n".join([L[0], L[1].replace("y_tipR", "yR")] + L[2:]) + "\n", None,
                       ["row 2", "'y_tipR'", "missing"]),
    "time not increasing": ("video_45FJ_reversal.json", "video_45FJ_reversal.csv",
                            lambda L: _set_cell(L, 40, 0, "0.5"), None, ["row 40", "'t'", "does not increase"]),
    "NaN": ("ft_45FJ_reversal.json", "ft_45FJ_run.csv", lambda L: _set_cell(L, 77, 1, "NaN"), None,
            ["row 77", "'Fx'", "finite"]),
    "empty cell": ("ft_45FJ_reversal.json", "ft_45FJ_intruder_only.csv", lambda L: _set_cell(L, 9, 4, ""), None,
                   ["row 9", "'arm_x'", "not a number"]),
    "unknown unit": ("video_45FJ_reversal.json", "video_45FJ_reversal.csv", None,
                     lambda d: d["units"].update(length="px"), ["units.length", "'px'", "row 2", "'x_bar'"]),
    "unknown force unit": ("ft_45FJ_reversal.json", "ft_45FJ_run.csv", None,
                           lambda d: d["units"].update(force="lbf"), ["units.force", "'lbf'", "row 2", "'Fx'"]),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_a_bad_file_is_one_line_naming_file_row_and_column_and_exit_2(tmp_path, case):
    json_name, csv_name, edit_csv, edit_json, words = BAD[case]
    ds, data = _corrupt(tmp_path, json_name, csv_name, edit_csv, edit_json)
    p = _cli(ds)
    assert p.returncode == 2 and p.stdout == "", p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in p.stderr
    assert data.name in lines[0], lines[0]
    for w in words:
        assert w in lines[0], (w, lines[0])
    with pytest.raises(DataError):
        import_dataset(ds)
