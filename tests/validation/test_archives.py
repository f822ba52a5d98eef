"""One staleness policy for every archive (validation.records.archives): a comment line appended to a file
that shapes a result makes exactly the results it shapes stale, in every archive (a copy of the checkout)."""
from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from validation.records import archives, dem_archive, hybrid_archive
from validation.spec.plans import plan, summary_cases

REPO = Path(__file__).resolve().parents[2]
CODE = ("validation", "rft_model", "fmu", "reports", "liggghts_inputs")


@pytest.fixture(scope="module")
def today():
    """Every archived result's status with the checkout as it is (the reference the edits are held to)."""
    return {(a, c, s): st for st, a, c, s in archives.results()}


@pytest.fixture
def checkout(tmp_path):
    root = tmp_path / "checkout"
    for part in CODE:
        shutil.copytree(REPO / part, root / part, ignore=shutil.ignore_patterns("reference-data", "__pycache__",
                                                                                "build", "calibration"))
    return root


def _library_hinge_runs() -> set:
    return {("dem", c.name, str(s)) for c in plan("all") for s in c.seeds if c.scene.hinge != "deck"}


def _fold_runs(which) -> set:
    """Every summarised run that reads in.fold (closed) or in.zone (graded): the fold study's, the sensitivity
    study's, any plan's the all plan summarises."""
    return {("dem", c.name, str(s)) for c in summary_cases() for s in c.seeds
            if (c.scene.fold == "closed" if which == "closed" else c.bed.graded)}


def _all_dem_runs(today) -> set:
    return {k for k in today if k[0] == "dem"}


#: The calibration study reads the archive through records.dem_archive, whose plan of the DEM check imports the
#: calibrated law and with it the burrower: its recipe holds rft_model/forces.py (conservative, and derived).
CALIBRATION = {("calibration", "dem-calibrated", "15485863,49979687,67867979,86028121")}
COUPLED = {("coupled", "hybrid-45fj-30mm", "-"), ("coupled", "hybrid-45fj-100mm", "-"),
           ("coupled", "hybrid-45fj-30mm-step12", "-"), ("coupled-study", "hybrid-test", "-")}


@pytest.mark.parametrize("rel, shaped", [
    ("validation/run/hinge.py", lambda today: _library_hinge_runs() | COUPLED),
    ("fmu/generate.py", lambda today: COUPLED),
    ("liggghts_inputs/in.foot", lambda today: _all_dem_runs(today) | COUPLED),
    ("liggghts_inputs/in.fold", lambda today: _fold_runs("closed")),
    ("liggghts_inputs/in.zone", lambda today: _fold_runs("graded")),
    ("rft_model/forces.py", lambda today: COUPLED | CALIBRATION),
])
def test_a_changed_file_stales_exactly_the_results_it_shapes(today, checkout, rel, shaped):
    with open(checkout / rel, "a") as f:
        f.write("# a comment line\n")
    after = {(a, c, s): st for st, a, c, s in archives.results(checkout)}
    assert set(after) == set(today)
    went_stale = {k for k in after if after[k] == "stale" and today[k] != "stale"}
    assert went_stale == {k for k in shaped(today) if today[k] == "fresh"}
    # the same by each archive's hash, whether or not its results are fresh today
    coupled = bool(shaped(today) & COUPLED)
    assert (hybrid_archive.code_hash(checkout) != hybrid_archive.code_hash()) == coupled
    assert (hybrid_archive.study_code_hash(checkout) != hybrid_archive.study_code_hash()) == coupled
    for case in plan("all"):
        changed = dem_archive.run_code_hash(case, case.seeds[0], checkout) != \
            dem_archive.run_code_hash(case, case.seeds[0])
        assert changed == (("dem", case.name, str(case.seeds[0])) in shaped(today)), case.name


def test_every_archived_result_is_fresh_or_says_why(today):
    """The shipped archives: every planned DEM run archived and fresh, or archived as a failure."""
    assert set(today.values()) <= set(archives.STATUSES)
    assert {k for k, st in today.items() if st == "stale" and k[0] == "dem"} == set()


def test_archive_status_prints_one_line_per_result(today):
    p = subprocess.run([sys.executable, "-m", "validation", "archive", "status"], cwd=REPO, capture_output=True,
                       text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    lines = [ln.split() for ln in p.stdout.splitlines()]
    assert all(len(ln) == 4 and ln[0] in archives.STATUSES for ln in lines)
    assert {(a, c, s): st for st, a, c, s in lines} == today
