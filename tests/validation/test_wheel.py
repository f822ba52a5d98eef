"""The installable package: the wheel built from the tracked tree carries every file the suite reads, and
installed (not editable) in a fresh venv outside the checkout, ``burrower-validate`` lists the scenes and
runs quick scenes from a folder outside the checkout, the archived DEM runs still fresh there."""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from validation.paths import FMU_PATHS

REPO = Path(__file__).resolve().parents[2]
#: The folders the wheel ships whole, beside the packages (what tests/ and the build need stays out).
SHIPPED = ("validation", "rft_model", "reports", "fmu", "liggghts_inputs")
NOT_SHIPPED = ("fmu/tests/",)


def _tracked() -> list[str]:
    out = subprocess.run(["git", "-C", str(REPO), "ls-files", "-co", "--exclude-standard"], capture_output=True,
                         text=True, check=True).stdout.splitlines()
    return [f for f in out if (REPO / f).is_file()]


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(venv, wheel, build folder, a folder outside the checkout): the wheel of a copy of the tracked tree,
    installed with its dependencies (from the configured index) into a fresh venv."""
    base = tmp_path_factory.mktemp("wheel")
    assert REPO not in base.parents
    src = base / "src"
    for f in _tracked():
        (src / f).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(REPO / f, src / f)
    dist = base / "dist"
    subprocess.run([sys.executable, "-m", "pip", "wheel", str(src), "--no-deps", "-w", str(dist), "-q"], check=True,
                   capture_output=True, timeout=600)
    wheel = next(dist.glob("*.whl"))
    # the fresh venv without a pip of its own (ensurepip's install is CPU spent on nothing the tests use): this
    # pip installs into it (--python); --no-compile: pip would byte-compile every module of every dependency
    # (most of this fixture's CPU): the files installed are the same, and the modules the CLI imports are
    # compiled when it first imports them
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(base / "venv")], check=True, timeout=300)
    subprocess.run([sys.executable, "-m", "pip", "--python", str(base / "venv" / "bin" / "python"), "install", "-q",
                    "--no-compile", str(wheel)], check=True, capture_output=True, timeout=900)
    build = base / "build"
    (build / "fmu").mkdir(parents=True)
    for p in FMU_PATHS.values():                # a build product: made in the checkout (make fmu), as the README says
        shutil.copy2(p, build / "fmu" / p.name)
    away = base / "away"
    away.mkdir()
    return base / "venv", wheel, build, away


def _cli(venv: Path, build: Path, away: Path, *args):
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env["BURROWER_BUILD"] = str(build)
    return subprocess.run([str(venv / "bin" / "burrower-validate"), *map(str, args)], capture_output=True, text=True,
                          cwd=away, env=env, timeout=900)


@pytest.mark.slow
@pytest.mark.fmu
def test_the_wheel_carries_every_file_the_suite_reads(installed):
    _, wheel, _, _ = installed
    names = set(zipfile.ZipFile(wheel).namelist())
    want = {f for f in _tracked() if f.startswith(tuple(d + "/" for d in SHIPPED)) and not f.startswith(NOT_SHIPPED)}
    assert not want - names, sorted(want - names)[:10]
    for must in ("validation/suites.json", "validation/scenes/45FJ_burrow_30mm.json", "liggghts_inputs/in.foot",
                 "validation/reference-data/dem/summary.json", "validation/plans/ladders/reversal.json",
                 "fmu/src/model.c", "fmu/readme.md", "rft_model/calibration/dem_calibrated.json"):
        assert must in names, must
    ep = [n for n in names if n.endswith("entry_points.txt")][0]
    assert "burrower-validate = validation.__main__:_main" in zipfile.ZipFile(wheel).read(ep).decode()


@pytest.mark.slow
@pytest.mark.fmu
def test_burrower_validate_lists_and_runs_quick_scenes_outside_the_checkout(installed):
    venv, _, build, away = installed
    where = subprocess.run([str(venv / "bin" / "python"), "-c", "import validation.paths as p; print(p.REPO, p.INSTALLED)"],
                           capture_output=True, text=True, cwd=away, check=True).stdout.split()
    assert Path(where[0]).is_relative_to(venv) and where[1] == "True"        # not the checkout: the installed tree
    p = _cli(venv, build, away, "list")
    assert p.returncode == 0, p.stderr
    names = [ln.split("\t")[0] for ln in p.stdout.splitlines()]
    assert {"quick", "45FJ_burrow_30mm", "45FJ_reversal_tiny", "dem_reference"} <= set(names)
    # a lab's own scene and data sets, in its own folder (SYNTHETIC fixtures of tests/, not shipped)
    shutil.copytree(REPO / "tests" / "fixtures" / "lab", away / "lab")
    shutil.copy(REPO / "tests" / "fixtures" / "scenes" / "45FJ_lab_synthetic.json", away / "my_lab_scene.json")
    (away / "my_lab_scene.json").write_text((away / "my_lab_scene.json").read_text().replace('"../lab/', '"lab/'))
    p = _cli(venv, build, away, "run", "45FJ_burrow_30mm", "my_lab_scene.json", "dem_reference", "--out", "out", "--quiet")
    assert p.returncode == 0, p.stdout + p.stderr
    assert p.stdout.splitlines()[-1] == f"report: {away / 'out'}/index.html"
    s = json.loads((away / "out" / "summary.json").read_text())
    assert s["scenes"]["45FJ_burrow_30mm"]["gates"][0]["observed"] < 1e-9              # the FMU against rft_model
    assert s["scenes"]["45FJ_lab_synthetic"]["status"] == "known-fail"                  # a user's scene and data
    assert s["scenes"]["dem_reference"]["metrics"]["stale_runs"] == 0                   # same hashes as the checkout
    assert (build / "history.sqlite").exists() and not (venv / "lib" / "build").exists()
