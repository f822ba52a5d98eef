"""The harness as a scheduler runs it (python -m validation): names, verdicts, exit statuses, output safety,
signals and children, history, cache honesty, Dask.  Real LIGGGHTS and the real built FMU; the scenes are
kept small (rft-only burrows of one cycle, the tiny DEM bed) so that the suite stays short."""
from __future__ import annotations

import json
import random
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from validation.paths import SUITES_FILE
from validation.run.fidelities import DEM_RUN_CACHE
from validation.run.liggghts import CACHE_DIR
from validation.spec.scenes import shipped_scenes
from validation.spec.suites import load_suites

REPO = Path(__file__).resolve().parents[2]
PY = sys.executable


def _cli(*args, cwd=REPO, timeout=600):
    return subprocess.run([PY, "-m", "validation", *map(str, args)], capture_output=True, text=True, cwd=cwd,
                          timeout=timeout)


def _run(*args) -> tuple[int, str, str]:
    """python -m validation run ... --quiet: (exit status, stdout, stderr)."""
    p = _cli("run", *args, "--quiet")
    return p.returncode, p.stdout, p.stderr


def _scene(tmp_path, name="tiny_burrow", **over) -> Path:
    data = {"name": name, "kind": "burrow", "design": "45-FJ", "stroke_mm": 30, "n_cycles": 1,
            "fidelities": ["rft"],
            "gates": [{"metric": "translation_ratio_rft", "op": "within", "value": [0.0, 1.0],
                       "why": "a ratio of travels"}]}
    data.update(over)
    p = tmp_path / f"{name}.json"
    p.write_text(json.dumps(data))
    return p


def _summary(out: Path) -> dict:
    return json.loads((out / "summary.json").read_text())


# ---------------------------------------------------------------------------------------------------------
# names, list, suites

def test_list_names_every_scene_and_suite_first():
    p = _cli("list")
    assert p.returncode == 0
    lines = p.stdout.strip().splitlines()
    names = [ln.split("\t")[0] for ln in lines]
    scenes, suites = shipped_scenes(), load_suites()
    assert names == list(scenes) + list(suites)
    assert {"quick", "paper", "nightly", "all"} <= set(suites)
    assert set(suites["all"]["scenes"]) == set(scenes)                  # every shipped scene is in a suite
    assert not any(scenes[n].heavy for n in suites["quick"]["scenes"])
    assert all(scenes[n].heavy for n in suites["paper"]["scenes"])
    assert suites["nightly"]["compare_history"] and suites["nightly"]["scenes"] == suites["quick"]["scenes"]
    assert "rft_predictions" in suites["quick"]["scenes"] and SUITES_FILE.exists()


def test_every_shipped_scene_carries_gates():
    for name, sc in shipped_scenes().items():
        assert sc.gates, name
        assert all(g.why for g in sc.gates)


# ---------------------------------------------------------------------------------------------------------
# bad input: exit 2, one line, nothing run, nothing written (the child's own stderr, whole)

BAD = [
    ("malformed JSON", "{not json", "not valid JSON"),
    ("unknown key", {"grain": 3}, "unknown key 'grain'"),
    ("out of range", {"stroke_mm": -5}, "stroke_mm must be"),
    ("string for a number", {"period_s": "2"}, "period_s must be a number"),
    ("shell injection in a DEM number", {"kind": "foot-drag", "fidelities": ["rft", "dem"], "n_cycles": None,
                                         "dem": {"theta_start_deg": "25\nshell touch /tmp/pwned"}},
     "dem.theta_start_deg must be a number"),
    ("heavy not a boolean", {"heavy": "no"}, "heavy must be a JSON boolean"),
    ("DEM stroke too long for the tiny bed, in mm", {"kind": "foot-drag", "fidelities": ["rft", "dem"],
                                                     "stroke_mm": 60}, "mm for the DEM bed 'tiny'"),
    ("sine with rft", {"waveform": "sine", "fidelities": ["rft", "fmu"]}, "waveform 'sine'"),
    ("vtk without dem", {"effects": {"vtk_every_mm": 5}}, "simulated by dem only"),
    ("gate without why", {"gates": [{"metric": "a", "op": "<", "value": 1}]}, "needs 'why'"),
    ("gate op", {"gates": [{"metric": "a", "op": "==", "value": 1, "why": "x"}]}, "op must be one of"),
    ("gate reference", {"gates": [{"metric": "a", "op": "<", "value": 1, "why": "x", "reference": "R_T 47 %"}]},
     "id of a published point"),
]


@pytest.mark.parametrize("what, change, expect", BAD, ids=[b[0] for b in BAD])
def test_bad_input_is_one_line_exit_2_and_writes_nothing(tmp_path, what, change, expect):
    if isinstance(change, str):
        path = tmp_path / "bad.json"
        path.write_text(change)
    else:
        data = json.loads(_scene(tmp_path).read_text())
        data.update(change)
        if data.get("kind") == "foot-drag":
            for k in ("period_s", "n_cycles"):
                data.pop(k, None)
        path = tmp_path / "bad.json"
        path.write_text(json.dumps({k: v for k, v in data.items() if v is not None}))
    out, db = tmp_path / "out", tmp_path / "h.sqlite"
    proc = _cli("run", str(path), "--out", str(out), "--history", str(db))
    assert proc.returncode == 2
    err = proc.stderr
    assert len(err.strip().splitlines()) == 1 and expect in err, err
    assert "Traceback" not in err
    assert not out.exists() and not db.exists()
    assert not Path("/tmp/pwned").exists()


def test_a_history_file_that_is_not_one_is_refused_before_anything_runs(tmp_path):
    notes = tmp_path / "notes.txt"
    notes.write_text("not a database")
    proc = _cli("run", str(_scene(tmp_path)), "--out", str(tmp_path / "o"), "--history", str(notes))
    assert proc.returncode == 2
    err = proc.stderr
    assert len(err.strip().splitlines()) == 1 and "not an SQLite file" in err
    assert notes.read_text() == "not a database" and not (tmp_path / "o").exists()


def test_unknown_name_lists_what_exists(tmp_path):
    proc = _cli("run", "quik", "--out", str(tmp_path / "o"), "--history", str(tmp_path / "h"))
    assert proc.returncode == 2
    err = proc.stderr
    assert len(err.strip().splitlines()) == 1 and "unknown scene or suite 'quik'" in err and "quick" in err
    assert not (tmp_path / "h").exists()


# ---------------------------------------------------------------------------------------------------------
# --out

def test_out_holding_a_users_file_is_refused_and_untouched(tmp_path):
    out = tmp_path / "notes"
    out.mkdir()
    (out / "my-notes.txt").write_text("do not lose")
    proc = _cli("run", str(_scene(tmp_path)), "--out", str(out), "--history", str(tmp_path / "h"))
    assert proc.returncode == 2 and "did not write" in proc.stderr
    assert sorted(p.name for p in out.iterdir()) == ["my-notes.txt"]
    assert (out / "my-notes.txt").read_text() == "do not lose"


def test_out_dot_in_the_checkout_is_refused(tmp_path):
    p = _cli("run", _scene(tmp_path), "--out", ".", "--history", tmp_path / "h")
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1 and "--out '.'" in p.stderr
    assert (REPO / ".git").is_dir() and (REPO / "README.md").exists()


def test_out_is_replaced_only_while_it_holds_only_the_harness_files(tmp_path):
    db, sc = tmp_path / "h", _scene(tmp_path)
    empty = tmp_path / "empty"
    empty.mkdir()
    assert _run(sc, "--out", empty, "--history", db)[0] == 0                        # filled in place
    assert (empty / "summary.json").exists() and (empty / ".burrower-validation").exists()
    assert _run(sc, "--out", empty, "--history", db)[0] == 0                        # ours: replaced
    assert _summary(empty)["history"]["run_id"] == 2
    (empty / "scenes" / "added-by-user.txt").write_text("mine")
    rc, _, err = _run(sc, "--out", empty, "--history", db)
    assert rc == 2 and "added-by-user.txt" in err
    assert (empty / "scenes" / "added-by-user.txt").read_text() == "mine"
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".tmp-")]


# ---------------------------------------------------------------------------------------------------------
# verdicts and exit statuses

def test_exit_0_with_a_known_failure_and_1_when_it_passes_unexpectedly(tmp_path):
    kf = {"metric": "translation_ratio_rft", "op": ">", "value": 2.0, "why": "impossible on purpose",
          "known_failure": "R_T cannot exceed 1"}
    rc, _, err = _run(_scene(tmp_path, gates=[kf]), "--out", tmp_path / "a", "--history", tmp_path / "h")
    assert rc == 0, err
    e = _summary(tmp_path / "a")["scenes"]["tiny_burrow"]
    assert e["status"] == "known-fail" and e["gates"][0]["verdict"] == "known-fail"
    assert e["gates"][0]["observed"] == pytest.approx(e["metrics"]["translation_ratio_rft"])
    rc, out, _ = _run(_scene(tmp_path, gates=[dict(kf, op="<")]), "--out", tmp_path / "b", "--history", tmp_path / "h")
    assert rc == 1 and "UNEXPECTED PASS" in out
    assert _summary(tmp_path / "b")["scenes"]["tiny_burrow"]["gates"][0]["verdict"] == "unexpected-pass"


def test_exit_1_from_a_failing_gate_with_its_observed_value(tmp_path):
    """Through the command line, as a scheduler sees it."""
    sc = _scene(tmp_path, gates=[{"metric": "translation_ratio_rft", "op": "<", "value": 0.1, "why": "too strict"}])
    p = _cli("run", sc, "--out", tmp_path / "o", "--history", tmp_path / "h")
    assert p.returncode == 1
    s = _summary(tmp_path / "o")
    g = s["scenes"]["tiny_burrow"]["gates"][0]
    assert s["exit_status"] == 1 and g["verdict"] == "fail" and 0.1 < g["observed"] <= 1.0
    assert s["scenes"]["tiny_burrow"]["status"] == "fail"


def test_exit_1_from_an_injected_regression(tmp_path):
    sc, db = _scene(tmp_path), tmp_path / "h.sqlite"
    assert _run(sc, "--out", tmp_path / "a", "--history", db)[0] == 0
    con = sqlite3.connect(db)
    with con:
        con.execute("UPDATE figure SET value = value + 0.01 WHERE name = 'translation_ratio_rft'")
    con.close()
    rc, out, _ = _run(sc, "--out", tmp_path / "c", "--history", db, "--compare-history")
    assert rc == 1 and "drifted beyond its tolerance" in out
    s = _summary(tmp_path / "c")
    drift_row = [r for r in s["history"]["drift"]["tiny_burrow"] if r["figure"] == "translation_ratio_rft"][0]
    line = [ln for ln in out.splitlines() if "drifted" in ln][0]        # the value now and its baseline, in the line
    assert f"now {drift_row['now']:.6g}" in line and f"baseline {drift_row['baseline']:.6g}" in line, line
    assert "median of the last 1 run)" in line and "tolerance" in line
    assert s["scenes"]["tiny_burrow"]["status"] == "fail"
    assert s["scenes"]["tiny_burrow"]["regressions"] == ["translation_ratio_rft"]
    assert s["history"]["regressions"] == {"tiny_burrow": ["translation_ratio_rft"]}
    row = [r for r in s["history"]["drift"]["tiny_burrow"] if r["figure"] == "translation_ratio_rft"][0]
    assert row["regressed"] and row["change"] == pytest.approx(-0.01, abs=1e-9) and row["runs"] == 1
    # without --compare-history (quick, not nightly) the drift is reported and flagged, not gated
    rc, _, _ = _run(sc, "--out", tmp_path / "c", "--history", db)
    assert rc == 0 and _summary(tmp_path / "c")["scenes"]["tiny_burrow"]["regressions"] == ["translation_ratio_rft"]
    runs = sqlite3.connect(db).execute("SELECT exit_status FROM run ORDER BY id").fetchall()
    assert [r[0] for r in runs] == [0, 1, 0]


@pytest.mark.dem
def test_exit_3_a_failed_dem_scene_beside_one_that_passes(tmp_path):
    dem = tmp_path / "dem_fails.json"
    dem.write_text(json.dumps({"name": "dem_fails", "kind": "foot-drag", "design": "45-FJ", "drag": "opening",
                               "stroke_mm": 10, "speed_mm_s": 33.3, "fidelities": ["rft", "dem"],
                               "dem": {"bed": "tiny", "timeout_s": 1, "theta_start_deg": 25},
                               "gates": [{"metric": "comparison.opening_distance_mm.dem", "op": ">", "value": 0,
                                          "why": "opens"}]}))
    out, db = tmp_path / "o", tmp_path / "h.sqlite"
    rc, stdout, err = _run(dem, _scene(tmp_path), "--out", out, "--history", db, "--jobs", "2")
    assert rc == 3, err
    s = _summary(out)
    bad, good = s["scenes"]["dem_fails"], s["scenes"]["tiny_burrow"]
    assert s["exit_status"] == 3 and good["status"] == "pass" and bad["status"] == "error"
    assert "time limit of 1 s exceeded" in bad["error"]
    assert (out / bad["log"]).exists() and str(out / bad["log"]).startswith(str(out))
    assert "dem_fails: error" in stdout
    assert sqlite3.connect(db).execute("SELECT exit_status FROM run").fetchall() == [(3,)]


# ---------------------------------------------------------------------------------------------------------
# history

def test_two_concurrent_runs_on_one_history_file(tmp_path):
    db = tmp_path / "h.sqlite"
    procs = [subprocess.Popen([PY, "-m", "validation", "run", str(_scene(tmp_path, name=f"s{i}")), "--out",
                               str(tmp_path / f"o{i}"), "--history", str(db), "--quiet"], cwd=REPO,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for i in range(2)]
    for p in procs:
        assert p.wait(300) == 0, p.stderr.read()
    con = sqlite3.connect(db)
    assert con.execute("PRAGMA integrity_check").fetchone() == ("ok",)
    assert con.execute("SELECT count(*) FROM run").fetchone() == (2,)
    per_run = con.execute("SELECT run_id, count(DISTINCT scene) FROM figure GROUP BY run_id").fetchall()
    assert len(per_run) == 2 and all(n == 1 for _, n in per_run)
    assert {json.loads((tmp_path / f"o{i}" / "summary.json").read_text())["history"]["run_id"]
            for i in range(2)} == {1, 2}


def test_history_compares_a_figure_with_the_same_scene_hash_only(tmp_path):
    db = tmp_path / "h.sqlite"
    assert _run(_scene(tmp_path), "--out", tmp_path / "a", "--history", db)[0] == 0
    # same name, other content: a different hash, so no drift row against the first
    assert _run(_scene(tmp_path, stroke_mm=31), "--out", tmp_path / "b", "--history", db)[0] == 0
    s = _summary(tmp_path / "b")
    assert s["history"]["drift"] == {}
    assert len(s["history"]["trend"]["tiny_burrow"]["translation_ratio_rft"]) == 1
    assert _run(_scene(tmp_path), "--out", tmp_path / "c", "--history", db)[0] == 0
    trend = _summary(tmp_path / "c")["history"]["trend"]["tiny_burrow"]["translation_ratio_rft"]
    assert [p["run"] for p in trend] == [1, 3]
    prov = sqlite3.connect(db).execute("SELECT commit_id, dirty, versions, suite, started_utc, ended_utc "
                                       "FROM run WHERE id = 3").fetchone()
    assert prov[0] and prov[1] in (0, 1) and "numpy" in json.loads(prov[2]) and prov[3] == str(tmp_path / "tiny_burrow.json")


def test_a_schema_1_history_is_kept_aside_and_the_run_recorded(tmp_path):
    db = tmp_path / "old.sqlite"
    con = sqlite3.connect(db)
    with con:
        con.executescript("CREATE TABLE runs (id INTEGER PRIMARY KEY, started_utc TEXT, commit_id TEXT, wall_s REAL);"
                          "CREATE TABLE figures (run_id INTEGER, scene TEXT, name TEXT, value REAL);"
                          "INSERT INTO runs VALUES (1, 'then', 'abc', 1.0);")
    con.close()
    assert _cli("run", str(_scene(tmp_path)), "--out", str(tmp_path / "o"), "--history", str(db), "--quiet").returncode == 0
    con = sqlite3.connect(db)
    assert con.execute("SELECT commit_id FROM runs_v1").fetchall() == [("abc",)]
    assert con.execute("SELECT count(*) FROM run").fetchone() == (1,)
    assert con.execute("PRAGMA user_version").fetchone() == (2,)


# ---------------------------------------------------------------------------------------------------------
# signals and children

def _descendants(pid: int) -> set[int]:
    """Every live process whose parent chain reaches pid (from /proc)."""
    parent = {}
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                stat = (d / "stat").read_text()
                parent[int(d.name)] = int(stat[stat.rindex(")") + 2:].split()[1])
            except (OSError, ValueError):
                pass
    out, frontier = set(), {pid}
    while frontier:
        kids = {p for p, pp in parent.items() if pp in frontier} - out
        out |= kids
        frontier = kids
    return out


def _alive(pid: int) -> bool:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat[stat.rindex(")") + 2] != "Z"


def _comm(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/comm").read_text().strip()
    except OSError:
        return ""


def _start_dem_run(tmp_path):
    """A harness running a DEM scene that is never in the cache, once LIGGGHTS runs: (proc, its processes)."""
    sc = tmp_path / "dem_long.json"
    sc.write_text(json.dumps({"name": "dem_long", "kind": "foot-drag", "drag": "opening", "stroke_mm": 30,
                              "speed_mm_s": round(random.uniform(20, 30), 6), "fidelities": ["rft", "dem"],
                              "dem": {"bed": "tiny", "theta_start_deg": 25},
                              "gates": [{"metric": "comparison.opening_distance_mm.dem", "op": ">", "value": 0,
                                         "why": "opens"}]}))
    proc = subprocess.Popen([PY, "-m", "validation", "run", str(sc), "--out", str(tmp_path / "o"), "--history",
                             str(tmp_path / "h.sqlite")], cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline:
        kids = _descendants(proc.pid)
        if any(_comm(k) == "liggghts" for k in kids):
            time.sleep(1.0)
            return proc, _descendants(proc.pid)
        assert proc.poll() is None, proc.stderr.read()
        time.sleep(0.2)
    proc.kill()
    raise AssertionError("LIGGGHTS never started")


def _temp_folders(pids) -> list[Path]:
    found = []
    for parent in (DEM_RUN_CACHE, CACHE_DIR):
        if parent.exists():
            found += [p for p in parent.iterdir() if p.name.startswith(".tmp-")
                      and int(p.name.split("-")[1]) in pids]
    return found


@pytest.mark.dem
@pytest.mark.parametrize("sig, status", [(signal.SIGTERM, 143), (signal.SIGINT, 130), (signal.SIGHUP, 129)],
                         ids=["SIGTERM", "SIGINT", "SIGHUP"])
def test_a_signal_during_a_dem_scene_stops_every_child_and_leaves_no_temporary_folder(tmp_path, sig, status):
    proc, kids = _start_dem_run(tmp_path)
    pids = kids | {proc.pid}
    assert _temp_folders(pids)                                   # the run's folder exists while it runs
    proc.send_signal(sig)
    rc = proc.wait(30)
    err = proc.stderr.read()
    assert rc == status, err
    assert err.strip().splitlines()[-1].startswith(f"python -m validation run: interrupted by {sig.name}")
    assert "Traceback" not in err
    t0 = time.monotonic()
    while [k for k in kids if _alive(k)] and time.monotonic() - t0 < 5:
        time.sleep(0.1)
    assert not [k for k in kids if _alive(k)], [(_comm(k), k) for k in kids if _alive(k)]
    assert not _temp_folders(pids)
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".tmp-")]
    assert not (tmp_path / "o").exists() and not (tmp_path / "h.sqlite").exists()


@pytest.mark.dem
def test_sigkill_of_the_harness_kills_its_children_and_the_next_start_sweeps(tmp_path):
    proc, kids = _start_dem_run(tmp_path)
    assert any(_comm(k) == "liggghts" for k in kids)
    proc.kill()
    proc.wait(10)
    t0 = time.monotonic()
    while [k for k in kids if _alive(k)] and time.monotonic() - t0 < 5:
        time.sleep(0.1)
    assert not [k for k in kids if _alive(k)], [(_comm(k), k) for k in kids if _alive(k)]
    pids = kids | {proc.pid}
    stale = _temp_folders(pids) + [p for p in tmp_path.iterdir() if p.name.startswith(".tmp-")]
    assert stale                                                 # SIGKILL leaves them ...
    assert _run(_scene(tmp_path), "--out", tmp_path / "o2", "--history", tmp_path / "h2")[0] == 0
    assert not [p for p in stale if p.exists()]                 # ... and the next start sweeps them


# ---------------------------------------------------------------------------------------------------------
# the quick suite end to end (CI runs the main job), cache honesty, Dask

@pytest.fixture(scope="module")
def quick(quick_run):
    return quick_run            # tests/conftest.py: one run of the quick suite per session


@pytest.mark.dem
@pytest.mark.fmu
def test_quick_suite_end_to_end(quick):
    base, p, _ = quick             # its wall time is held to a budget by make bench (validation.studies.bench)
    assert p.returncode == 0, p.stdout + p.stderr
    s = _summary(base / "out")
    assert s["schema_version"] == 2 and s["exit_status"] == 0
    assert set(s["scenes"]) == set(load_suites()["quick"]["scenes"]) | {"45FJ_lab_synthetic"}    # + the lab scene of tests/
    for name, e in s["scenes"].items():
        for key in ("status", "fidelities", "gates", "metrics", "wall_s", "cached", "effects_simulated"):
            assert key in e, (name, key)
        assert e["status"] in ("pass", "known-fail") and e["gates"]
        for g in e["gates"]:
            assert set(g) >= {"metric", "op", "value", "observed", "verdict"}
    assert s["scenes"]["45FJ_burrow_100mm"]["gates"][0]["observed"] < 1e-9              # FMU vs rft_model
    kf = [g for g in s["scenes"]["rft_predictions"]["gates"] if g["verdict"] == "known-fail"]
    assert any(g["reference"] == "RT_45FJ_100mm_pct" and g["reference_point"]["kind"] == "experiment" for g in kf)
    assert s["scenes"]["45FJ_burrow_100mm_mobilised"]["effects_simulated"] == ["mobilisation"]
    assert (base / "out" / "index.html").exists()
    assert p.stdout.splitlines()[-1] == f"report: {base / 'out'}/index.html"      # the path alone, last


@pytest.mark.dem
def test_a_cached_dem_run_says_so_and_costs_nothing_in_history(quick, tmp_path):
    base, p, _ = quick
    assert p.returncode == 0
    db = base / "h.sqlite"
    first = _summary(base / "out")["scenes"]["45FJ_reversal_tiny"]
    rc, _, err = _run("45FJ_reversal_tiny", "--out", tmp_path / "o", "--history", db)
    assert rc == 0, err
    e = _summary(tmp_path / "o")["scenes"]["45FJ_reversal_tiny"]
    assert e["cached"] is True and e["cached_fidelities"] == ["dem"]
    original = e["cached_run_wall_s"]["dem"]
    assert original == pytest.approx(first["metrics"]["per_fidelity"]["dem"]["run_wall_s"])
    assert e["metrics"]["per_fidelity"]["dem"]["wall_s"] < original
    con = sqlite3.connect(db)
    run2 = _summary(tmp_path / "o")["history"]["run_id"]
    names = {n for (n,) in con.execute("SELECT name FROM figure WHERE run_id = ? AND kind = 'cost'", (run2,))}
    assert "wall_s.rft" in names and "wall_s.dem" not in names
    # the same figures as the fresh run
    assert [g["observed"] for g in e["gates"]] == [g["observed"] for g in first["gates"]]


@pytest.mark.dem
def test_dask_local_cluster_gives_the_same_figures_as_a_local_run(quick, tmp_path):
    from distributed import LocalCluster
    base, p, _ = quick
    assert p.returncode == 0
    names = ["45FJ_burrow_30mm", "45FJ_reversal_tiny"]
    with LocalCluster(n_workers=1, threads_per_worker=2, processes=True, dashboard_address=None) as cluster:
        rc, _, err = _run(*names, "--dask", cluster.scheduler_address, "--out", tmp_path / "d",
                          "--history", tmp_path / "h")
    assert rc == 0, err
    local, remote = _summary(base / "out")["scenes"], _summary(tmp_path / "d")["scenes"]
    for n in names:
        assert [g["observed"] for g in remote[n]["gates"]] == [g["observed"] for g in local[n]["gates"]]
        assert remote[n]["metrics"].get("comparison") == local[n]["metrics"].get("comparison")
        assert (tmp_path / "d" / "scenes" / n / "figure.png").exists()


def test_a_warm_run_reuses_the_predictions_and_the_dem_check_and_says_so(quick, tmp_path):
    """After the quick run, the RFT predictions and the DEM check depend on nothing that changed: a second
    run reads both from the one cache (records.cache), says so on its progress line and in summary.json, and
    writes the same tables and figures."""
    base, p, _ = quick
    assert p.returncode == 0
    names = ["rft_predictions", "dem_reference"]
    run = _cli("run", *names, "--out", tmp_path / "o", "--history", tmp_path / "h.sqlite")
    assert run.returncode == 0, run.stderr
    first, again = _summary(base / "out")["scenes"], _summary(tmp_path / "o")["scenes"]
    for n, reused in zip(names, (["rft-predictions"], ["dem-check"])):
        assert again[n]["reused_results"] == reused
        assert f"{n}: " in run.stderr and f"reused {reused[0]} (records.cache)" in run.stderr
        assert [g["observed"] for g in again[n]["gates"]] == [g["observed"] for g in first[n]["gates"]]
    e = again["rft_predictions"]
    assert e["cached_fidelities"] == ["rft"]
    original = first["rft_predictions"]["metrics"]["per_fidelity"]["rft"]["run_wall_s"]
    assert e["metrics"]["per_fidelity"]["rft"]["run_wall_s"] == original         # the computation's, kept
    tables = sorted((base / "out" / "scenes" / "rft_predictions").glob("*.csv"))
    assert len(tables) == 9
    for t in tables:
        assert (tmp_path / "o" / "scenes" / "rft_predictions" / t.name).read_bytes() == t.read_bytes(), t.name
    check = json.loads((tmp_path / "o" / "scenes" / "dem_reference" / "dem_check.json").read_text())
    assert check == json.loads((base / "out" / "scenes" / "dem_reference" / "dem_check.json").read_text())
