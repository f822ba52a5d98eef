"""The coupled burrower: ``python -m validation run hybrid-test`` end to end, with the real LIGGGHTS
(the front pair's foot in the tiny bed, stepped through the library interface in its child process) and the
real built FMU (dynamic mode, through fmpy) as master; and the hybrid scene's checks of bad input."""
import json
import subprocess
import sys
from pathlib import Path

import pytest

from validation.spec.gates import SceneError
from validation.spec.metrics import allowed, leaf_paths
from validation.spec.scenes import parse_scene

REPO = Path(__file__).resolve().parents[2]
SCENE = json.loads((REPO / "validation" / "scenes" / "hybrid-test.json").read_text())


@pytest.mark.dem
@pytest.mark.fmu
def test_hybrid_test_scene_runs_end_to_end(tmp_path):
    p = subprocess.run([sys.executable, "-m", "validation", "run", "hybrid-test", "--out", str(tmp_path / "out"),
                        "--history", str(tmp_path / "h.sqlite")], capture_output=True, text=True, cwd=REPO,
                       timeout=600)
    assert p.returncode == 0, p.stderr[-2000:]
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    e = summary["scenes"]["hybrid-test"]
    assert e["status"] == "pass", e.get("error")
    from validation.records import hybrid_archive
    assert summary["hybrid_code_hash_at_start"] == hybrid_archive.code_hash()       # what hybrid-heavy archives
    m = e["metrics"]
    gated = {g["metric"]: g for g in e["gates"]}
    # the three figures, each held to its tolerance by a gate
    for metric in ("translation_ratio", "force_balance.residual_max_rel", "energy.abs_residual"):
        assert gated[metric]["verdict"] == "pass", gated[metric]
    assert m["translation_ratio"] == pytest.approx(m["translation_ratio_per_cycle"][-1], abs=1e-9)
    assert m["cycle_count"] == 2 and not m["diverged"]
    assert m["cost"]["exchanges"] == round(2 * m["period_s_used"] / m["comm_step_s"])
    # the RFT pair's balance is exact (the FMU's own scheme); the DEM pair's carries the coupling's lag
    assert m["force_balance"]["rear_residual_max_N"] < 1e-9
    assert 0 < m["force_balance"]["residual_max_N"]
    assert m["energy"]["dem_dissipated_J"] > 0 and m["energy"]["rft_dissipated_J"] > 0
    assert len(m["slip_at_reversals"]) == 4
    assert (tmp_path / "out" / "scenes" / "hybrid-test" / "hybrid.csv").exists()
    # every figure it writes is a path of its kind's schema (validation.spec.metrics)
    assert [p for p in leaf_paths(m) if not allowed("hybrid-burrow", p)] == []


@pytest.mark.parametrize("change, message", [
    ({"coupling": {"dem_pairs": "both"}}, "coupling.dem_pairs must be one of front"),
    ({"coupling": {"steps_per_exchange": 200}}, "below the FMU's stable step"),
    ({"stroke_mm": 30}, "does not fit the bed 'tiny'"),
    ({"coupling": {"pair_mass_kg": 0}}, r"coupling.pair_mass_kg must be a number in \[1e-06, 1000\] kg"),
])
def test_bad_hybrid_scene_is_refused_in_one_line(change, message):
    import re
    data = {**SCENE, **change}
    with pytest.raises(SceneError) as e:
        parse_scene(data)
    assert re.search(message, str(e.value)) and "\n" not in str(e.value)
