"""Shared fixtures: the quick suite run once per session (the harness's and the report's tests read it)."""
from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
#: A lab's own scene on SYNTHETIC data sets (tests/support/make_lab_fixtures.py), run beside the quick suite.
LAB_SCENE = REPO / "tests" / "fixtures" / "scenes" / "45FJ_lab_synthetic.json"


@pytest.fixture(scope="session")
def quick_run(tmp_path_factory):
    """``python -m validation run quick`` into a fresh folder, with its JUnit XML as base/junit.xml: (base,
    completed process, wall s)."""
    base = tmp_path_factory.mktemp("quick")
    t0 = time.monotonic()
    p = subprocess.run([sys.executable, "-m", "validation", "run", "quick", str(LAB_SCENE), "--out", str(base / "out"),
                        "--history", str(base / "h.sqlite"), "--jobs", "2", "--junit", str(base / "junit.xml")],
                       capture_output=True, text=True,
                       cwd=REPO, timeout=900)
    return base, p, time.monotonic() - t0
