"""Bad input and failures of the DEM runner: cheap tests, most without a LIGGGHTS run, the rest stopped within a
second or two by LIGGGHTS itself (a real LIGGGHTS ERROR, never a mock)."""
from __future__ import annotations

import json
import shutil
import subprocess
import sys
from dataclasses import replace

import pytest

from validation.paths import DECK_DIR, REPO
from validation.run.liggghts import (
    CorruptBedError,
    LiggghtsError,
    bed_key,
    check_bed,
    ensure_bed,
    liggghts_command,
    run_child,
)
from validation.run.meshes import write_foot_meshes
from validation.spec.dem import TINY_BED, BedSpec, FootScene


@pytest.mark.parametrize("change, name", [
    (dict(stroke_m=-0.01), "stroke_m"),
    (dict(speed_m_s=5.0), "speed_m_s"),
    (dict(theta_start_deg=80.0), "theta_start_deg"),
    (dict(drive="sideways"), "drive"),
    (dict(hinge="magic"), "hinge"),
    (dict(design_name="99-FJ"), "design"),
    (dict(out_every_m=1e-3), "out_every_m"),
    (dict(n_reversals=-1), "n_reversals"),
    (dict(active_wall_strip_m=0.02), "active_wall_strip_m"),                        # no active zone to widen
    (dict(active_margin_m=0.02, active_wall_strip_m=1e-4), "active_wall_strip_m"),  # under a grain
])
def test_scene_out_of_range_names_parameter(change, name):
    with pytest.raises(ValueError, match=name):
        replace(FootScene(stroke_m=0.02), **change).validate(TINY_BED)


@pytest.mark.parametrize("change, name", [
    (dict(grain_d_m=0.05), "grain_d_m"),
    (dict(friction=-0.1), "friction"),
    (dict(restitution=0.0), "restitution"),
    (dict(poisson=0.5), "poisson"),
    (dict(seed=15485864), "seed"),
    (dict(n_spheres=10.5), "n_spheres"),
])
def test_bed_out_of_range_names_parameter(change, name):
    with pytest.raises(ValueError, match=name):
        replace(TINY_BED, **change).validate()


def test_time_step_above_rayleigh_limit_is_refused_in_python():
    with pytest.raises(ValueError, match=r"dt_fraction.*0\.2"):
        replace(TINY_BED, dt_fraction=0.25).validate()


def test_literal_paper_bed_is_too_shallow_for_the_foot():
    """10,000 spheres of 2 mm in 20 x 10 cm lie 3.5 mm deep (Sec. 3.3.2 says 3.5 cm): refused, with the count."""
    with pytest.raises(ValueError, match="n_spheres must be at least"):
        FootScene().validate(BedSpec())
    FootScene().validate(BedSpec.paper_reading())


@pytest.mark.dem
def test_deck_refuses_time_step_above_rayleigh_limit(tmp_path):
    """The deck checks too, for runs by hand: its ERROR line becomes a LiggghtsError."""
    log = tmp_path / "log.bed"
    cmd = liggghts_command(DECK_DIR / "in.bed", dict(TINY_BED.deck_vars(), dt_fraction=0.3), log)
    with pytest.raises(LiggghtsError) as info:
        run_child(cmd, tmp_path, log, timeout_s=60, progress=False)
    assert info.value.error_line.startswith("ERROR: time step")
    assert "Rayleigh" in info.value.error_line


@pytest.mark.dem
def test_liggghts_error_becomes_exception_with_error_line(tmp_path):
    write_foot_meshes(tmp_path, 0.03, 0.02, 0.001, 0.005)
    log = tmp_path / "log.foot"
    cmd = liggghts_command(DECK_DIR / "in.foot", {"grain_d": 0.005}, log)
    cmd += ["-var", "bed_restart", str(tmp_path / "no-such.restart"), "-var", "deck_dir", str(DECK_DIR)]
    with pytest.raises(LiggghtsError) as info:
        run_child(cmd, tmp_path, log, timeout_s=60, progress=False)
    assert info.value.error_line.startswith("ERROR")
    assert "restart" in info.value.error_line.lower()
    assert info.value.log_path == log and log.exists()


@pytest.mark.dem
def test_corrupt_cached_bed_is_detected_and_rebuilt(tmp_path):
    good = ensure_bed(TINY_BED, timeout_s=300)           # the shared tiny bed
    cache = tmp_path / "cache"
    shutil.copytree(good.folder, cache / good.folder.name)
    entry = cache / good.folder.name
    with open(entry / "bed.restart", "ab") as f:
        f.write(b"garbage")
    with pytest.raises(CorruptBedError, match="checksum"):
        check_bed(entry)
    with pytest.raises(CorruptBedError):
        ensure_bed(TINY_BED, cache_dir=cache, rebuild_corrupt=False)
    (entry / "manifest.json").write_text("{not json")
    with pytest.raises(CorruptBedError, match="manifest"):
        check_bed(entry)


@pytest.mark.dem
def test_time_limit_kills_the_run_and_leaves_no_partial_cache_entry(tmp_path):
    with pytest.raises(LiggghtsError, match="time limit"):
        ensure_bed(TINY_BED, cache_dir=tmp_path, timeout_s=1.0)
    assert list(tmp_path.iterdir()) == []


def test_cli_bad_input_is_one_line_and_status_2():
    proc = subprocess.run([sys.executable, "-m", "validation", "dem", "run", "--stroke-mm", "-5"], cwd=REPO,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "stroke_m" in lines[0] and "Traceback" not in proc.stderr


def test_meshes_are_closed_boxes(tmp_path):
    paths = write_foot_meshes(tmp_path, 0.03, 0.02, 0.001, 0.005)
    for path in paths.values():
        assert path.read_text().count("facet normal") == 12


def test_only_numbers_reach_var_values():
    with pytest.raises(TypeError):
        liggghts_command(DECK_DIR / "in.bed", {"grain_d": "0.004; shell rm -rf /"}, REPO / "x.log")
    with pytest.raises(ValueError):
        liggghts_command(DECK_DIR / "in.bed", {"bad name": 1.0}, REPO / "x.log")
    assert json.dumps(TINY_BED.deck_vars())


@pytest.mark.dem
def test_unchanged_bed_is_not_rebuilt():
    first = ensure_bed(TINY_BED, timeout_s=300)
    again = ensure_bed(TINY_BED, timeout_s=300)
    assert again.folder == first.folder and again.manifest == first.manifest
    assert bed_key(replace(TINY_BED, friction=0.5)) != bed_key(TINY_BED)   # what shapes the bed is hashed


@pytest.mark.parametrize("args, says", [
    (["--plan", "nope"], "--plan must be one of"),
    (["--case", "nope"], "--case must be a case of plan tiny"),
    (["--perturbations", "0"], "--perturbations must be an integer in [1, 8]"),
])
def test_ranks_study_bad_input_is_one_line_status_2_and_writes_nothing(tmp_path, args, says):
    out = tmp_path / "study.json"
    proc = subprocess.run([sys.executable, "-m", "validation", "study", "ranks", *args, "--out", str(out)],
                          cwd=REPO, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert proc.stderr.strip().count("\n") == 0 and says in proc.stderr
    assert "Traceback" not in proc.stderr and not out.exists()


@pytest.mark.parametrize("cases, says", [
    (["no-such-case"], "--case 'no-such-case' is not a case of plan 'domain-study'; its cases: domain-floor20-"),
    (["domain-end30-45-FJ-closing-surface-zone-d2.5"] * 2, "--case names a case twice"),
])
def test_reference_case_filter_refuses_a_case_the_plan_lacks(cases, says):
    """`dem reference --case` names cases of the plan: anything else is one line, exit 2, and nothing runs."""
    args = [a for c in cases for a in ("--case", c)]
    proc = subprocess.run([sys.executable, "-m", "validation", "dem", "reference", "--plan", "domain-study", *args,
                           "--max-runs", "0"], cwd=REPO, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.startswith("error: " + says) and proc.stderr.count("\n") == 1, proc.stderr


def test_reference_case_filter_lists_only_the_named_cases_in_their_order():
    """--status with --case lists the named cases' runs and no other: pour by pour (plan_runs' order), the cases of
    each pour in the order given."""
    names = ["domain-end80-45-FJ-closing-surface-zone-d2.5", "domain-end30-45-FJ-closing-surface-zone-d2.5"]
    proc = subprocess.run([sys.executable, "-m", "validation", "dem", "reference", "--plan", "domain-study",
                           "--case", names[0], "--case", names[1], "--status"], cwd=REPO, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    listed = [line.split()[1] for line in proc.stdout.splitlines()]
    assert listed == names * 2         # both have two pours


def test_active_wall_strip_reaches_the_deck_only_where_it_is_set():
    """A scene without the wall strip passes in.foot the -var values it passed before the strip existed (its
    archived runs' inputs are unchanged); one with it passes active_wall_strip."""
    plain = FootScene(stroke_m=0.02, active_margin_m=0.02).validate(TINY_BED)
    assert "active_wall_strip" not in plain.deck_vars(TINY_BED, 0.03)
    assert "active_wall_strip_m" not in plain.as_dict()
    strip = replace(plain, active_wall_strip_m=0.015).validate(TINY_BED)
    assert strip.deck_vars(TINY_BED, 0.03)["active_wall_strip"] == 0.015
