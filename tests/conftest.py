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
SHARED_BY_LOCK = ("tiny_bed", "tiny_reversal")
#: The tiny reversal scene the quick suite runs (its DEM run is also the reversal of tests/dem/test_scenes.py).
TINY_REVERSAL_SCENE = REPO / "validation" / "scenes" / "45FJ_reversal_tiny.json"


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


@pytest.fixture
def plan_dir(tmp_path, monkeypatch):
    """A copy of the shipped plans (validation/plans/) that the plan and ladder loaders read instead, for a test
    to edit."""
    import shutil

    from validation.paths import PLAN_DIR
    from validation.spec import ladders, plans
    d = tmp_path / "plans"
    shutil.copytree(PLAN_DIR, d)
    monkeypatch.setattr(plans, "PLAN_DIR", d)
    monkeypatch.setattr(ladders, "PLAN_DIR", d)
    return d


@pytest.fixture(autouse=True)
def _dem_tests_find_the_tiny_bed(request):
    """A test marked dem starts with the tiny bed in the cache (poured at most once per session)."""
    if request.node.get_closest_marker("dem"):
        request.getfixturevalue("tiny_bed")


@pytest.fixture(scope="session")
def tiny_reversal(tmp_path_factory, pytestconfig, tiny_bed):
    """The real LIGGGHTS run of the shipped tiny reversal (validation/scenes/45FJ_reversal_tiny.json) as the harness
    makes it (validation.run.fidelities.dem_drag: run once, then kept in the DEM run cache, build/dem-cache/runs,
    while nothing that shapes it changes), read back whole from its cache entry (validation.run.liggghts.load_run:
    the table and figures run_scene returns).  Under a lock shared by the session's workers, like the tiny bed:
    the quick suite (quick_run) and tests/dem/test_scenes.py then share one run, not one each."""
    from validation.run.fidelities import DEM_RUN_CACHE, dem_drag, dem_run_key
    from validation.run.liggghts import load_run
    from validation.spec.dem import dem_specs
    from validation.spec.scenes import load_scene
    scene = load_scene(TINY_REVERSAL_SCENE)
    foot, bed = dem_specs(scene)
    with open(_shared_root(tmp_path_factory, _worker(pytestconfig)) / "tiny-reversal.lock", "a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        dem_drag(scene, tmp_path_factory.mktemp("tiny-reversal"), progress=False)
    return load_run(DEM_RUN_CACHE / dem_run_key(foot, bed, scene.dem["ranks"]))


@pytest.fixture(scope="session")
def quick_run(tmp_path_factory, tiny_reversal):
    """``python -m validation run quick`` into a fresh folder, with a lab's own scene beside it (SYNTHETIC data sets,
    tests/fixtures) and its JUnit XML as base/junit.xml: (base, completed process, wall s).  Its one DEM run, the
    tiny reversal, is in the DEM run cache before it starts (tiny_reversal: made once, here or for test_scenes)."""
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
    scope = {}
    for item in items:
        scope[item.nodeid] = item.nodeid
        if wide[item.nodeid]:
            group = find(wide[item.nodeid][0])
            scope[item.nodeid] = group.split("::")[-1] + "@" + group.split("::")[0]
            item.add_marker(pytest.mark.xdist_group(scope[item.nodeid]))
    if hasattr(config, "workerinput"):      # an xdist worker (its collection is the order the workers are fed)
        items[:] = costliest_first(items, scope)


#: CPU seconds (LIGGGHTS and the commands a test starts included) of the costliest tests, set-up (the fixtures a
#: test is the first to need) and call, measured with TEST_CPU_LOG (below) on 2026-12-20 with the bed cache warm;
#: test_scenes without the tiny reversal it now shares (tiny_reversal); test_wheel's (no pip byte-compiling) and
#: test_burrower's (the checkpoint schedule) measured again alone, nice 19 at load 6 to 9.  A file's figure would
#: be shared among its tests, a test id's is its own.  It only orders the work: xdist hands a worker the next group
#: (or lone test) in collection order whenever it runs short, so the costliest go first and neither worker is
#: left with a long one at the end while the other idles.  A test not listed costs nothing here.
CPU_S = {
    "tests/dem/test_dem_dask.py::test_dask_campaign_archives_on_the_client": 193,
    "tests/dem/test_scenes.py::test_table_has_units_and_rows_every_half_mm": 43,
    "tests/validation/test_ci_native.py::test_fresh_reruns_the_cached_dem_run_with_progress_every_10_s_and_the_report_says_where_reuse_came_from": 87,
    "tests/dem/test_foot_views.py::test_the_slab_holds_the_grains_within_one_diameter_of_mid_height": 63,
    "tests/validation/test_wheel.py::test_the_wheel_carries_every_file_the_suite_reads": 20,
    "tests/reports/test_figures.py::test_no_figure_of_the_quick_report_hides_data_and_every_axis_has_its_unit": 46,
    "tests/dem/test_legs.py::test_legs_of_different_lengths_alternate_and_end_where_they_add_up": 42,
    "tests/validation/test_hybrid.py::test_hybrid_test_scene_runs_end_to_end": 29,
    "tests/validation/test_cost.py::test_the_cost_suite_carries_the_contracts_pareto": 23,
    "tests/dem/test_dem_fold.py::test_tiny_closed_fold_run_loses_no_sphere": 23,
    "tests/dem/test_burrower.py::test_campaign_archives_in_the_contract": 7,
    "tests/validation/test_harness.py::test_history_compares_a_figure_with_the_same_scene_hash_only": 20,
    "tests/dem/test_resumable.py::test_resumed_run_equals_unbroken": 19,
    "tests/validation/test_harness.py::test_exit_1_from_an_injected_regression": 19,
    "tests/validation/test_wheel.py::test_burrower_validate_lists_and_runs_quick_scenes_outside_the_checkout": 28,
    "tests/validation/test_harness.py::test_a_warm_run_reuses_the_predictions_and_the_dem_check_and_says_so": 16,
    "tests/validation/test_harness.py::test_out_is_replaced_only_while_it_holds_only_the_harness_files": 15,
    "tests/dem/test_burrower.py::test_dask_campaign_archives_on_the_client": 16,
    "tests/validation/test_harness.py::test_exit_0_with_a_known_failure_and_1_when_it_passes_unexpectedly": 14,
    "tests/validation/test_harness.py::test_dask_local_cluster_gives_the_same_figures_as_a_local_run": 13,
    "tests/dem/test_reference.py::test_a_dense_pour_packs_tighter_and_every_bed_reports_its_packing": 13,
    "tests/validation/test_harness.py::test_two_concurrent_runs_on_one_history_file": 12,
    "tests/validation/test_ci_native.py::test_the_dem_reference_scene_says_when_and_with_which_engine_its_archived_runs_ran": 11,
    "tests/validation/test_harness.py::test_sigkill_of_the_harness_kills_its_children_and_the_next_start_sweeps": 9,
    "tests/reports/test_renders.py::test_rendering_a_quick_run_imports_nothing_of_the_job_side": 9,
    "tests/validation/test_harness.py::test_exit_3_a_failed_dem_scene_beside_one_that_passes": 8,
    "tests/validation/test_ci_native.py::test_run_writes_junit_and_a_bad_target_is_exit_2": 8,
    "tests/validation/test_harness.py::test_a_cached_dem_run_says_so_and_costs_nothing_in_history": 8,
    "tests/dem/test_burrower.py::test_locked_control_plates_do_not_move": 6,
    "tests/dem/test_burrower.py::test_resumed_run_equals_unbroken": 8,
    "tests/validation/test_verdicts.py::test_a_known_failure_with_a_missing_figure_exits_3_end_to_end": 6,
    "tests/validation/test_ci_native.py::test_the_output_folder_is_readable_by_others": 6,
    "tests/validation/test_harness.py::test_a_schema_1_history_is_kept_aside_and_the_run_recorded": 6,
    "tests/validation/test_harness.py::test_exit_1_from_a_failing_gate_with_its_observed_value": 6,
    "tests/validation/test_readme.py::test_every_block_of_the_repository_readme_is_its_data_today": 5,
    "tests/validation/test_readme.py::test_check_fails_naming_the_block_whose_digit_changed": 5,
    "tests/validation/test_ci_native.py::test_help_gives_the_exit_statuses_and_the_suites": 5,
    "tests/validation/test_harness.py::test_a_signal_during_a_dem_scene_stops_every_child_and_leaves_no_temporary_folder[SIGTERM]": 5,
    "tests/validation/test_harness.py::test_a_signal_during_a_dem_scene_stops_every_child_and_leaves_no_temporary_folder[SIGINT]": 5,
    "tests/rft_model/test_model.py::test_translation_ratio_is_a_physical_fraction_for_every_design": 5,
}


def costliest_first(items, scope: dict) -> list:
    """The items with their scopes (xdist groups, or the test alone) in decreasing cost (CPU_S), each scope's tests
    in their collected order, scopes of equal cost in the order collected."""
    per_file: dict[str, int] = {}
    for item in items:
        per_file[item.nodeid.split("::")[0]] = per_file.get(item.nodeid.split("::")[0], 0) + 1
    cost: dict[str, float] = {}
    order: dict[str, int] = {}
    for i, item in enumerate(items):
        f = item.nodeid.split("::")[0]
        own = CPU_S.get(item.nodeid, CPU_S.get(f, 0.0) / per_file[f])
        cost[scope[item.nodeid]] = cost.get(scope[item.nodeid], 0.0) + own
        order.setdefault(scope[item.nodeid], i)
    return sorted(items, key=lambda it: (-cost[scope[it.nodeid]], order[scope[it.nodeid]]))


# --- CPU cost per test and per fixture (opt-in: TEST_CPU_LOG=path appends one tab-separated line per phase) ---
def _cpu_s() -> float:
    """User + system CPU seconds of this process and of its waited-for children (LIGGGHTS, the harness's commands)."""
    import resource
    me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def _cpu_log(config, kind: str, name: str, cpu_s: float, wall_s: float) -> None:
    import os
    path = os.environ.get("TEST_CPU_LOG")
    if path:
        with open(path, "a") as f:
            f.write(f"{kind}\t{name}\t{cpu_s:.2f}\t{wall_s:.2f}\t{_worker(config)}\n")


class _FixtureCpu:
    """A plugin of the whole session (a conftest's own hooks do not see the session-scoped fixtures' set-up)."""

    @pytest.hookimpl(wrapper=True)
    def pytest_fixture_setup(self, fixturedef, request):
        """The fixture's own set-up (the fixtures it requests are set up, and logged, before this hook)."""
        c0, t0 = _cpu_s(), time.monotonic()
        try:
            return (yield)
        finally:
            if fixturedef.scope != "function" or _cpu_s() - c0 > 1.0:
                _cpu_log(request.config, f"fixture:{fixturedef.scope}", f"{fixturedef.baseid}::{fixturedef.argname}",
                         _cpu_s() - c0, time.monotonic() - t0)


def pytest_configure(config):
    import os
    if os.environ.get("TEST_CPU_LOG") and not config.pluginmanager.has_plugin("fixture-cpu"):
        config.pluginmanager.register(_FixtureCpu(), "fixture-cpu")


@pytest.hookimpl(wrapper=True)
def pytest_runtest_call(item):
    c0, t0 = _cpu_s(), time.monotonic()
    try:
        return (yield)
    finally:
        _cpu_log(item.config, "call", item.nodeid, _cpu_s() - c0, time.monotonic() - t0)


@pytest.hookimpl(wrapper=True)
def pytest_runtest_setup(item):
    c0, t0 = _cpu_s(), time.monotonic()
    try:
        return (yield)
    finally:
        _cpu_log(item.config, "setup", item.nodeid, _cpu_s() - c0, time.monotonic() - t0)
