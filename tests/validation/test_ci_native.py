"""What a CI system and its operator read: the JUnit XML against the schema CI systems validate it with, the
output folder's mode, --help, the one-line messages, the last line, time estimates from history, progress
during a long scene, and --fresh with each reused result's date, commit and engine."""
from __future__ import annotations

import json
import os
import shutil
import stat
import subprocess
import sys
import threading
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import xmlschema

from reports.cells import count, plural
from validation.job import estimate
from validation.job.execute import _Progress
from validation.records import history, junit
from validation.paths import DEM_CACHE
from validation.spec.scenes import parse_scene, shipped_scenes

REPO = Path(__file__).resolve().parents[2]
PY = sys.executable
SCHEMA = REPO / "tests" / "fixtures" / "junit-10.xsd"


def _cli(*args, cwd=REPO, timeout=600, env=None):
    return subprocess.run([PY, "-m", "validation", *map(str, args)], capture_output=True, text=True, cwd=cwd,
                          timeout=timeout, env=env)


def _scene(tmp_path, name="tiny_burrow", **over) -> Path:
    data = {"name": name, "kind": "burrow", "design": "45-FJ", "stroke_mm": 30, "n_cycles": 1, "fidelities": ["rft"],
            "gates": [{"metric": "translation_ratio_rft", "op": "within", "value": [0.0, 1.0], "why": "a ratio"}]}
    data.update(over)
    p = tmp_path / f"{name}.json"
    p.write_text(json.dumps(data))
    return p


def _gate(metric, verdict, observed, **extra):
    return {"metric": metric, "op": "<", "value": 1.0, "observed": observed, "verdict": verdict, "why": "w", **extra}


# ---- JUnit XML -------------------------------------------------------------------------------------------
SUMMARY = {"suite": "s", "wall_s": 12.5, "compare_history": True, "history": {"drift": {"b": [
    {"figure": "x", "now": 2.0, "baseline": 1.0, "runs": 3, "change": 1.0, "tolerance": 0.1, "regressed": True}]}},
    "scenes": {
        "a": {"status": "fail", "wall_s": 1.0, "gates": [
            _gate("m.pass", "pass", 0.5), _gate("m.fail", "fail", 3.0),
            _gate("m.known", "known-fail", 4.0, known_failure="the model lacks mobilisation"),
            _gate("m.unexpected", "unexpected-pass", 0.1, known_failure="r")]},
        "b": {"status": "fail", "wall_s": 2.0, "gates": [_gate("m.within", "pass", 0.2)], "regressions": ["x"]},
        "c": {"status": "error", "wall_s": None, "gates": [], "error": "LIGGGHTS ERROR: lost atoms",
              "log": "scenes/c/dem/log.foot"}}}


def test_junit_of_every_verdict_is_valid_against_the_schema(tmp_path):
    path = junit.write(tmp_path / "j.xml", SUMMARY)
    xmlschema.XMLSchema(SCHEMA).validate(path)
    root = ET.parse(path).getroot()
    cases = {(c.get("classname"), c.get("name")): c for c in root.iter("testcase")}
    assert set(cases) == {("a", "m.pass"), ("a", "m.fail"), ("a", "m.known"), ("a", "m.unexpected"),
                          ("b", "m.within"), ("b", "history drift: x"), ("c", "simulation")}
    assert list(cases["a", "m.pass"]) == []
    fail = cases["a", "m.fail"].find("failure")
    assert "observed 3, bound < 1" in fail.get("message")
    skip = cases["a", "m.known"].find("skipped")
    assert skip.get("message") == "known failure: the model lacks mobilisation" and "observed 4" in skip.text
    assert cases["a", "m.unexpected"].find("failure").get("type") == "unexpected-pass"
    drift = cases["b", "history drift: x"].find("failure").get("message")
    assert "= 2 against a baseline of 1" in drift and "tolerance 0.1" in drift
    err = cases["c", "simulation"].find("error")
    assert err.get("message") == "LIGGGHTS ERROR: lost atoms" and "log.foot" in err.text
    suites = {s.get("name"): s for s in root.iter("testsuite")}
    assert (suites["a"].get("tests"), suites["a"].get("failures"), suites["a"].get("skipped")) == ("4", "2", "1")
    assert (root.get("tests"), root.get("failures"), root.get("errors")) == ("7", "3", "1")


def test_the_schema_refuses_what_ci_systems_refuse(tmp_path):
    """The check is not vacuous: a testcase without its name is not JUnit."""
    bad = tmp_path / "bad.xml"
    bad.write_text('<testsuites><testsuite name="a" tests="1" failures="0" errors="0"><testcase classname="a"/>'
                   "</testsuite></testsuites>")
    with pytest.raises(xmlschema.XMLSchemaValidationError):
        xmlschema.XMLSchema(SCHEMA).validate(bad)


def test_run_writes_junit_and_a_bad_target_is_exit_2(tmp_path):
    sc = _scene(tmp_path)
    p = _cli("run", sc, "--out", tmp_path / "o", "--history", tmp_path / "h", "--quiet", "--junit", tmp_path / "x" / "j.xml")
    assert p.returncode == 0, p.stderr
    xmlschema.XMLSchema(SCHEMA).validate(tmp_path / "x" / "j.xml")
    suites = {x.get("name"): x for x in ET.parse(tmp_path / "x" / "j.xml").getroot().iter("testsuite")}
    assert [c.get("name") for c in suites["tiny_burrow"].iter("testcase")] == ["translation_ratio_rft"]
    assert set(suites) == {"tiny_burrow", "validation matrix"}       # the matrix: tests/reports/test_matrix.py
    p = _cli("run", sc, "--out", tmp_path / "o2", "--history", tmp_path / "h2", "--quiet", "--junit", tmp_path)
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1 and "--junit" in p.stderr
    assert not (tmp_path / "o2").exists() and not (tmp_path / "h2").exists()


@pytest.mark.dem
@pytest.mark.fmu
def test_junit_of_the_quick_suite_has_one_testcase_per_gate(quick_run):
    base, p, _ = quick_run
    assert p.returncode == 0, p.stderr
    xmlschema.XMLSchema(SCHEMA).validate(base / "junit.xml")
    summary = json.loads((base / "out" / "summary.json").read_text())
    root = ET.parse(base / "junit.xml").getroot()
    scenes = [x for x in root.iter("testsuite") if x.get("name") != "validation matrix"]   # tests/reports/test_matrix.py
    got = [(c.get("classname"), c.get("name")) for x in scenes for c in x.iter("testcase")]
    assert got == [(n, g["metric"]) for n, e in summary["scenes"].items() for g in e["gates"]]
    known = sum(g["verdict"] == "known-fail" for e in summary["scenes"].values() for g in e["gates"])
    assert sum(len(x.findall(".//skipped")) for x in scenes) == known > 0 and not root.findall(".//failure")


# ---- the smaller items -----------------------------------------------------------------------------------
def test_the_output_folder_is_readable_by_others(tmp_path):
    p = _cli("run", _scene(tmp_path), "--out", tmp_path / "o", "--history", tmp_path / "h", "--quiet")
    assert p.returncode == 0, p.stderr
    assert stat.S_IMODE(os.stat(tmp_path / "o").st_mode) == 0o755
    assert p.stdout.splitlines()[-1] == f"report: {tmp_path / 'o'}/index.html"


def test_help_gives_the_exit_statuses_and_the_suites():
    for args in (("--help",), ("run", "--help")):
        out = _cli(*args).stdout
        for status in ("0 every gate passed", "1 a gate failed", "2 bad input", "3 a simulation", "4 an infrastructure"):
            assert status in out, (args, status)
        for suite in ("quick", "nightly", "paper", "all"):
            assert f"  {suite}: " in out, (args, suite)
    assert "history.sqlite" in _cli("run", "--help").stdout


def test_a_scene_file_that_is_not_json_names_line_and_column(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{\n "name": "x",\n "kind": "burrow",\n\n "design": "45-FJ')
    p = _cli("run", bad, "--out", tmp_path / "o", "--history", tmp_path / "h")
    assert p.returncode == 2
    line = p.stderr.strip()
    assert "\n" not in line and "Unterminated string starting at line 5, column 12" in line, line


def test_counts_are_singular_and_plural():
    assert count(1, "pass") == "1 pass" and count(6, "known-fail") == "6 known failures"
    assert count(1, "known-fail") == "1 known failure" and plural(1, "scene") == "1 scene"
    assert plural(7, "scene") == "7 scenes"
    listing = _cli("list").stdout
    assert "\t1 scene\t" in listing or "\t1 scene," in listing      # the hybrid suite holds one scene
    assert "1 scenes" not in listing


# ---- time estimates from history -------------------------------------------------------------------------
def test_the_estimate_is_the_median_of_the_last_fresh_runs_of_the_same_scene_hash(tmp_path):
    db = tmp_path / "h.sqlite"
    sc = parse_scene({"kind": "burrow", "name": "b", "n_cycles": 1, "fidelities": ["rft"]})
    other = parse_scene({"kind": "burrow", "name": "b", "n_cycles": 2, "fidelities": ["rft"]})
    assert estimate.estimate(sc, db) == (estimate.WORKER_START_S + estimate.MEASURED_KIND_S["burrow"],
                                         "measured default")
    for wall, cached in ((10.0, False), (30.0, False), (20.0, False), (999.0, True)):
        entry = {"status": "pass", "kind": "burrow", "metrics": {}, "gates": [], "wall_s": wall, "cached": cached}
        history.record_run(db, "s", "2026-01-01T00:00:00Z", wall, {"b": entry}, {"b": sc}, False, lambda e: 0)
    assert estimate.estimate(sc, db) == (estimate.WORKER_START_S + 20.0, "history")       # a cached run is not a cost
    assert estimate.estimate(other, db)[1] == "measured default"                           # another scene hash
    assert not (tmp_path / "none.sqlite").exists() and estimate.estimate(sc, tmp_path / "none.sqlite")[1] == "measured default"
    assert not (tmp_path / "none.sqlite").exists()


def test_every_shipped_scene_has_a_measured_default():
    for sc in shipped_scenes().values():
        assert estimate.measured_default_s(sc) > 0


# ---- progress during a long scene, --fresh, and where a reused result came from --------------------------
def _timed_run(*args, env=None) -> tuple[int, list[tuple[float, str]], str]:
    """The CLI with its stderr lines timed as they arrive: (status, [(t, line)], stdout)."""
    proc = subprocess.Popen([PY, "-m", "validation", *map(str, args)], cwd=REPO, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env)
    lines, out = [], []
    reader = threading.Thread(target=lambda: out.append(proc.stdout.read()))
    reader.start()
    t0 = time.monotonic()
    for line in proc.stderr:
        lines.append((time.monotonic() - t0, line.rstrip("\n")))
    rc = proc.wait(timeout=900)
    reader.join()
    return rc, lines, out[0]


@pytest.mark.dem
def test_fresh_reruns_the_cached_dem_run_with_progress_while_it_runs_and_the_report_says_where_reuse_came_from(tmp_path):
    # a copy of the DEM cache of its own (BURROWER_BUILD): --fresh replaces an entry, and the other tests read
    # the checkout's cache as the quick suite left it
    build = tmp_path / "build"
    if DEM_CACHE.is_dir():
        shutil.copytree(DEM_CACHE, build / "dem-cache", ignore=shutil.ignore_patterns(".tmp-*"))
    env = dict(os.environ, BURROWER_BUILD=str(build))
    runs = build / "dem-cache" / "runs"
    rc, lines, out = _timed_run("run", "45FJ_reversal_tiny", "--fresh", "--out", tmp_path / "a", "--history",
                                tmp_path / "h", "--jobs", "1", env=env)
    assert rc == 0, "\n".join(t for _, t in lines)
    harness = [(t, ln) for t, ln in lines if ln.startswith("validation: [")]       # the harness's own lines
    # the progress lines come while the scene runs, not in a burst at its end nor never: the first arrives a
    # whole heartbeat before the scene's own line, and the harness's own elapsed figures step by a heartbeat.
    # Load stretches the gaps (a starved heartbeat thread, a slower run), so no gap's length is asserted.
    beats = [(t, ln) for t, ln in harness if "running 45FJ_reversal_tiny (" in ln and "of about" in ln]
    done = next(t for t, ln in harness if ln.split("] ", 1)[-1].startswith("45FJ_reversal_tiny: "))
    assert harness[-1][0] > 20 and beats and done - beats[0][0] >= _Progress.HEARTBEAT_S, (done, harness)
    stamps = [float(ln.rsplit(", ", 1)[-1].split(" s elapsed")[0]) for _, ln in beats]
    assert all(b - a >= _Progress.HEARTBEAT_S - 1.0 for a, b in zip(stamps, stamps[1:])), stamps
    e = json.loads((tmp_path / "a" / "summary.json").read_text())["scenes"]["45FJ_reversal_tiny"]
    assert e["cached"] is False and "reused" not in e
    key = e["metrics"]["per_fidelity"]["dem"]["dem_run"]
    attrs = json.loads((runs / key / "attrs.json").read_text())
    assert attrs["run_utc"].startswith(time.strftime("%Y-%m-%d", time.gmtime())) and attrs["engine"].startswith("LIGGGHTS")
    # the next run without --fresh reuses it, and says when, from which commit and with which engine it ran
    p = _cli("run", "45FJ_reversal_tiny", "--out", tmp_path / "b", "--history", tmp_path / "h", "--quiet", env=env)
    assert p.returncode == 0, p.stderr
    e2 = json.loads((tmp_path / "b" / "summary.json").read_text())["scenes"]["45FJ_reversal_tiny"]
    assert e2["cached"] is True
    assert e2["reused"]["dem"] == {"date": attrs["run_utc"], "commit": attrs["run_commit"], "engine": attrs["engine"]}
    page = (tmp_path / "b" / "index.html").read_text()
    assert f"reused, not run now: made {attrs['run_utc']}" in page and attrs["engine"] in page
    # history holds the fresh run's wall time, and the estimate now comes from it
    sc = shipped_scenes()["45FJ_reversal_tiny"]
    assert estimate.estimate(sc, tmp_path / "h") == (pytest.approx(estimate.WORKER_START_S + e["wall_s"]), "history")


@pytest.mark.dem
def test_the_dem_reference_scene_says_when_and_with_which_engine_its_archived_runs_ran(tmp_path):
    p = _cli("run", "dem_reference", "--out", tmp_path / "o", "--history", tmp_path / "h", "--quiet")
    assert p.returncode == 0, p.stderr
    r = json.loads((tmp_path / "o" / "summary.json").read_text())["scenes"]["dem_reference"]["reused"]["dem"]
    assert " to " in r["date"] and "LIGGGHTS" in r["engine"] and r["runs"] > 0
    assert "archived runs)" in (tmp_path / "o" / "index.html").read_text()
