"""The cost ladders (validation.studies.cost): the suite end to end with the real FMU and the archived DEM
runs, the child's measured cost, the front."""
import json
import subprocess
import sys
from pathlib import Path

import pytest

from validation.analysis import pareto
from validation.spec.metrics import SCHEMA, allowed, leaf_paths, matches
from validation.studies import cost

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def cost_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("cost") / "out"
    p = subprocess.run([sys.executable, "-m", "validation", "run", "cost", "--out", str(out), "--quiet", "--history",
                        str(out.parent / "h.sqlite")], cwd=REPO, capture_output=True, text=True, timeout=900)
    return p.returncode, json.loads((out / "summary.json").read_text()), p.stderr


def _only_the_stale_gate_failed(s) -> bool:
    """A stale archived coupled point (the FMU sources changed since make hybrid-heavy) fails the
    cost_burrow_30mm gate on stale points: flagged in the report, not a failure of the suite (the policy of
    tests/test_hybrid_archive.py); every other gate must pass."""
    from validation.records import hybrid_archive
    failed = [(n, g["metric"]) for n, sc in s["scenes"].items() for g in sc.get("gates", []) if g["verdict"] != "pass"]
    return (failed == [("cost_burrow_30mm", "checks.stale_points")]
            and "stale" in hybrid_archive.status().values())


@pytest.mark.fmu
def test_the_cost_suite_carries_the_contracts_pareto(cost_run):
    rc, s, err = cost_run
    assert rc == 0 or (rc == 1 and _only_the_stale_gate_failed(s)), err
    for name in ("cost_reversal", "cost_burrow_30mm"):
        pts = s["scenes"][name]["metrics"]["pareto"]
        assert len(pts) >= 3
        for p in pts:
            assert {"fidelity", "setting", "wall_s", "cpu_s", "peak_rss_mb", "error", "fresh"} <= set(p)
            assert p["wall_s"] > 0
            if p["fresh"]:                           # measured in its own child process
                assert 0 < p["cpu_s"] <= p["wall_s"] * 1.05 + 0.01 and p["peak_rss_mb"] > 10
    burrow = s["scenes"]["cost_burrow_30mm"]["metrics"]
    fmu = [p for p in burrow["pareto"] if p["fidelity"] == "fmu"]
    assert len(fmu) == len(cost.FMU_STEPS_PER_PERIOD)
    # every figure the ladders write is a path of the cost kind's schema, and every path of it is written
    written = [p for sc in s["scenes"].values() for p in leaf_paths(sc["metrics"])]
    assert [p for p in written if not allowed("cost", p)] == []
    assert [p for p in SCHEMA["cost"] if not any(matches(p, w) for w in written)] == []
    # a finer communication step costs more work per run, never a different R_T
    assert max(p["translation_ratio"] for p in fmu) - min(p["translation_ratio"] for p in fmu) < 1e-12


@pytest.mark.fmu
def test_rft_is_worst_at_the_reversal_and_far_cheaper_than_dem(cost_run):
    """Sec. 4.2: RFT's error against the DEM concentrates after the loading reversal; every DEM point costs
    orders of magnitude more wall time than RFT."""
    _, s, _ = cost_run
    pts = s["scenes"]["cost_reversal"]["metrics"]["pareto"]
    rft = next(p for p in pts if p["setting"] == "paper law")
    e = rft["error"]["vs_finest_dem"]["force_rms_N"]
    assert e["reversal"] > e["steady"]
    dem = [p for p in pts if p["fidelity"] == "dem"]
    assert dem and min(p["wall_s"] for p in dem) > 100 * rft["wall_s"]


def test_the_front_keeps_only_undominated_points():
    """Synthetic points (made up here, not results): B is dearer than A and no better, so it is off."""
    pts = [{"setting": "A", "wall_s": 1.0, "e": 2.0}, {"setting": "B", "wall_s": 2.0, "e": 2.0},
           {"setting": "C", "wall_s": 3.0, "e": 1.0}, {"setting": "D", "wall_s": 0.5, "e": 5.0},
           {"setting": "E", "wall_s": 0.1, "e": 1.0, "stale": True}]
    assert pareto.pareto_front(pts, lambda p: p["e"]) == ["D", "A", "C"]


def test_a_bad_ladder_is_refused():
    with pytest.raises(ValueError, match="ladder must be one of reversal, burrow-30mm"):
        cost.ladder("nonsense")
