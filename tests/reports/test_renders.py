"""The report renders what the job wrote and computes nothing: ``python -m reports`` loads no module of
validation.studies, validation.job or validation.run, no module of reports/ imports one or is over 500 lines,
and a failing figure is one line, with summary.json left as it was."""
from __future__ import annotations

import ast
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
FORBIDDEN = ("validation.studies", "validation.job", "validation.run")


def _forbidden(module: str) -> bool:
    return any(module == f or module.startswith(f + ".") for f in FORBIDDEN)


def test_no_module_of_reports_imports_the_job_side_or_is_over_500_lines():
    for path in sorted((REPO / "reports").glob("*.py")):
        text = path.read_text()
        assert len(text.splitlines()) <= 500, f"{path.name}: {len(text.splitlines())} lines"
        for node in ast.walk(ast.parse(text)):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import) else
                     [node.module or ""] + [f"{node.module}.{a.name}" for a in node.names]
                     if isinstance(node, ast.ImportFrom) and not node.level else [])
            assert not [n for n in names if _forbidden(n)], f"{path.name}:{node.lineno} imports {names}"


def test_importing_the_report_loads_nothing_of_the_job_side():
    code = ("import sys, reports.__main__, reports.scene_report, reports.figures, reports.dem_reference, "
            "reports.hybrid_study; print(' '.join(sorted(sys.modules)))")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO, timeout=120)
    assert p.returncode == 0, p.stderr
    assert not [m for m in p.stdout.split() if _forbidden(m)]


@pytest.mark.dem
@pytest.mark.fmu
def test_rendering_a_quick_run_imports_nothing_of_the_job_side(quick_run, tmp_path):
    """`python -X importtime -m reports` on a copy of the quick run's folder: every module it imports is
    listed on stderr; none is of validation.studies, job or run, and the page is the same."""
    base, p, _ = quick_run
    assert (base / "out" / "summary.json").exists(), p.stdout + p.stderr
    out = tmp_path / "out"
    shutil.copytree(base / "out", out)
    r = subprocess.run([sys.executable, "-X", "importtime", "-m", "reports", str(out)], capture_output=True,
                       text=True, cwd=REPO, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    imported = [ln.rsplit("|", 1)[1].strip() for ln in r.stderr.splitlines() if ln.startswith("import time:")]
    assert "reports.scene_report" in imported and "validation.records.hybrid_archive" in imported
    assert not [m for m in imported if _forbidden(m)]
    assert (out / "index.html").read_bytes() == (base / "out" / "index.html").read_bytes()


@pytest.mark.dem
@pytest.mark.fmu
def test_a_corrupted_csv_fails_the_report_in_one_line_and_leaves_summary_json_whole(quick_run, tmp_path):
    base, p, _ = quick_run
    out = tmp_path / "out"
    shutil.copytree(base / "out", out)
    before = (out / "summary.json").read_bytes()
    (out / "scenes" / "45FJ_burrow_100mm" / "rft.csv").write_text("not,a\nburrower,table\n")
    r = subprocess.run([sys.executable, "-m", "reports", str(out)], capture_output=True, text=True, cwd=REPO,
                       timeout=600)
    assert r.returncode == 1 and r.stdout == ""
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("python -m reports: error:") and "Traceback" not in r.stderr
    assert (out / "summary.json").read_bytes() == before


@pytest.mark.fmu
def test_a_failing_report_makes_the_run_exit_3_in_one_line_with_summary_json_whole(tmp_path):
    """A report that fails (here a stand-in `reports` package first on the child's path, which exits 1 with
    one line as the real one does) leaves the run's summary.json written and the run's exit status 3."""
    fake = tmp_path / "reports"
    fake.mkdir()
    (fake / "__init__.py").write_text("")
    (fake / "__main__.py").write_text("import sys\nprint('python -m reports: error: a figure failed', file=sys.stderr)\n"
                                      "sys.exit(1)\n")
    env = dict(os.environ, PYTHONPATH=str(tmp_path))
    r = subprocess.run([sys.executable, "-m", "validation", "run", "45FJ_burrow_100mm", "--out", str(tmp_path / "out"),
                        "--history", str(tmp_path / "h.sqlite"), "--jobs", "1"], capture_output=True, text=True,
                       cwd=tmp_path, env=env, timeout=600)
    assert r.returncode == 3, r.stdout + r.stderr
    errors = [ln for ln in r.stderr.splitlines() if "error:" in ln]
    assert len(errors) == 1 and "the report failed: python -m reports: error: a figure failed" in errors[0]
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["scenes"]["45FJ_burrow_100mm"]["status"] in ("pass", "known-fail")
    assert not (tmp_path / "out" / "index.html").exists()
