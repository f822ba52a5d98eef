"""Shared fixtures: the tiny bed and the quick suite, each made once per session (the harness's, the report's
and the DEM tests read them).

``make test`` runs the tests on two workers (pytest-xdist, ``-n 2 --dist loadgroup``).  Every test that uses a
fixture of this suite with module or session scope is pinned, with every other test that shares one of those
fixtures, to one worker (an ``xdist_group`` named after them, set here at collection): a fixture with a wider
scope is made once per session, never once per worker, and the tests sharing its folder never run on two
workers at once.  The one exception is the tiny bed, which every worker's DEM tests use: it lives in the bed
cache (build/dem-cache), and the first worker that needs it pours it while the others wait on a lock file.
"""
from __future__ import annotations

import fcntl
import subprocess
import sys
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
#: A lab's own scene on SYNTHETIC data sets (tests/support/make_lab_fixtures.py), run beside the quick suite.
LAB_SCENE = REPO / "tests" / "fixtures" / "scenes" / "45FJ_lab_synthetic.json"
#: Fixtures of wider scope that every worker may make (each is shared through a lock, not a group).
SHARED_BY_LOCK = ("tiny_bed",)


def _shared_root(tmp_path_factory, worker_id: str) -> Path:
    """A folder every worker of this session sees (xdist gives each worker a subfolder of one base)."""
    base = tmp_path_factory.getbasetemp()
    return base if worker_id == "master" else base.parent


def _worker(config) -> str:
    """This process's xdist worker ("gw0", ...), or "master" (no xdist, or its controller)."""
    info = getattr(config, "workerinput", None)
    return info["workerid"] if info else "master"


@pytest.fixture(scope="session")
def tiny_bed(tmp_path_factory, pytestconfig):
    """The tiny bed (validation.spec.dem.TINY_BED), poured once per bed cache: under a lock file shared by the
    session's workers, so one pours it and the others then find it in the cache."""
    from validation.run.liggghts import ensure_bed
    from validation.spec.dem import TINY_BED
    with open(_shared_root(tmp_path_factory, _worker(pytestconfig)) / "tiny-bed.lock", "a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        return ensure_bed(TINY_BED, timeout_s=300)


@pytest.fixture(autouse=True)
def _dem_tests_find_the_tiny_bed(request):
    """A test marked dem starts with the tiny bed in the cache (poured at most once per session)."""
    if request.node.get_closest_marker("dem"):
        request.getfixturevalue("tiny_bed")


@pytest.fixture(scope="session")
def quick_run(tmp_path_factory, tiny_bed):
    """``python -m validation run quick`` into a fresh folder, with a lab's own scene beside it (SYNTHETIC data sets,
    tests/fixtures) and its JUnit XML as base/junit.xml: (base, completed process, wall s)."""
    base = tmp_path_factory.mktemp("quick")
    t0 = time.monotonic()
    p = subprocess.run([sys.executable, "-m", "validation", "run", "quick", str(LAB_SCENE), "--out", str(base / "out"),
                        "--history", str(base / "h.sqlite"), "--jobs", "2", "--junit", str(base / "junit.xml")],
                       capture_output=True, text=True,
                       cwd=REPO, timeout=900)
    return base, p, time.monotonic() - t0


@pytest.fixture(scope="session")
def tiny_archive(tmp_path_factory):
    """A tiny build (``python -m validation dem reference --plan tiny``) interrupted after one run (--max-runs 1),
    then resumed by a second command: (archive, its --status lines between the two, the two commands' stderr).
    Once per session: the archive tests read it, and the dask campaign compares its run with the first run here."""
    archive = tmp_path_factory.mktemp("archive")
    cmd = [sys.executable, "-m", "validation", "dem", "reference", "--plan", "tiny", "--archive", str(archive),
           "--jobs", "1"]
    first = subprocess.run(cmd + ["--max-runs", "1"], cwd=REPO, capture_output=True, text=True, timeout=600)
    assert first.returncode == 0, first.stderr[-2000:]
    status_1 = subprocess.run(cmd + ["--status"], cwd=REPO, capture_output=True, text=True).stdout.split("\n")
    second = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=600)
    assert second.returncode == 0, second.stderr[-2000:]
    return archive, status_1, first.stderr, second.stderr


def _wide_fixtures(item) -> set[str]:
    """The fixtures of this suite with module or session scope that a test uses (directly or through others),
    each named by where it is defined."""
    info = getattr(item, "_fixtureinfo", None)
    out = set()
    for name, defs in (info.name2fixturedefs.items() if info else ()):
        d = defs[-1]
        where = Path(str(getattr(d, "baseid", "") or ""))
        if d.scope in ("module", "session") and name not in SHARED_BY_LOCK and str(where).startswith("tests"):
            out.add(f"{d.baseid}::{name}")
    return out


@pytest.hookimpl(tryfirst=True)          # before any plugin reads the marks (xdist before 3.9 did, here)
def pytest_collection_modifyitems(config, items):
    """Each set of tests linked by a shared fixture of wider scope becomes one xdist_group (the group of a test
    that shares none is its own, so xdist spreads it freely)."""
    parent: dict[str, str] = {}

    def find(x):
        while parent.setdefault(x, x) != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    wide = {item.nodeid: sorted(_wide_fixtures(item)) for item in items}
    for fixtures in wide.values():
        for f in fixtures[1:]:
            parent[find(f)] = find(fixtures[0])
    for item in items:
        if wide[item.nodeid]:
            group = find(wide[item.nodeid][0])
            item.add_marker(pytest.mark.xdist_group(group.split("::")[-1] + "@" + group.split("::")[0]))
