"""The schema of metric paths per scene kind (validation.spec.metrics) held to real runs both ways: every
leaf a kind's code writes is in its schema, and every pattern of its schema is written by some real run (the
quick suite, the archived heavy coupled runs); a mistyped gate metric is refused before anything runs."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from validation.records import hybrid_archive
from validation.records.history import KEY_FIGURES
from validation.spec import metrics as M
from validation.spec.gates import SceneError
from validation.spec.scenes import parse_scene, shipped_scenes

REPO = Path(__file__).resolve().parents[2]
#: Patterns the quick suite does not write, each with the reason (every other one must be written).
NOT_IN_QUICK = {
    "rft-predictions": {"calibration_fit.note": "written only while no calibration is fitted"},
    "dem-reference": {"per_fidelity.{fidelity}.run_commit": "null while no archived run's provenance holds a commit "
                                                           "(today's archived runs record none)"},
}
QUICK_KINDS = ("foot-drag", "burrow", "rft-predictions", "dem-reference")


def _strict(text: str):
    def refuse(name):
        raise ValueError(f"{name} is not JSON")
    return json.loads(text, parse_constant=refuse)


def unmatched_leaves(kind: str, metrics: dict) -> list[str]:
    return [p for p in M.leaf_paths(metrics) if not M.allowed(kind, p)]


def test_every_shipped_gate_and_key_figure_is_a_metric_of_its_kind():
    for name, sc in shipped_scenes().items():
        for g in sc.gates:
            assert M.allowed(sc.kind, g.metric), (name, g.metric)
    for kind, figs in KEY_FIGURES.items():
        for f in figs:
            assert M.allowed(kind, f), (kind, f)


def test_a_pattern_matches_whole_paths_and_named_segments_only():
    assert M.matches("published_points.{reference}.E.{fidelity}", "published_points.RT_45FJ_100mm_pct.E.rft")
    assert not M.matches("published_points.{reference}.E.{fidelity}", "published_points.RT_45FJ_100mm_pct.E.rtf")
    assert not M.matches("published_points.{reference}.E.{fidelity}", "published_points.no_such_point.E.rft")
    assert not M.matches("cases.*.n_seeds", "cases.a.b.n_seeds") and M.matches("cases.*.n_seeds", "cases.a.n_seeds")


def test_a_mistyped_metric_is_refused_in_one_line_naming_the_gate_and_the_nearest():
    data = json.loads((REPO / "validation" / "scenes" / "45FJ_burrow_100mm.json").read_text())
    data["gates"][2]["metric"] = "published_points.RT_45FJ_100mm_pct.E.rtf_typo"
    with pytest.raises(SceneError) as e:
        parse_scene(data)
    msg = str(e.value)
    assert "\n" not in msg and msg.startswith("gates[2].metric 'published_points.RT_45FJ_100mm_pct.E.rtf_typo'")
    assert "nearest allowed: published_points.{reference}.E.{fidelity}" in msg


def test_a_mistyped_metric_exits_2_before_anything_runs(tmp_path):
    data = json.loads((REPO / "validation" / "scenes" / "45FJ_burrow_100mm.json").read_text())
    data["gates"][0]["metric"] = "comparison.wrost"
    scene = tmp_path / "typo.json"
    scene.write_text(json.dumps(data))
    p = subprocess.run([sys.executable, "-m", "validation", "run", str(scene), "--out", str(tmp_path / "out"),
                        "--history", str(tmp_path / "h.sqlite")], cwd=REPO, capture_output=True, text=True, timeout=120)
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "gates[0].metric 'comparison.wrost'" in lines[0] and "comparison.worst" in lines[0]
    assert not (tmp_path / "out").exists() and not (tmp_path / "h.sqlite").exists()


def test_the_archived_coupled_runs_write_exactly_the_hybrid_schema():
    runs = hybrid_archive.load()
    assert runs, "the repository ships the heavy coupled runs"
    written = set()
    for r in runs:
        assert unmatched_leaves("hybrid-burrow", r["metrics"]) == [], r["scene"]
        written |= set(M.leaf_paths(r["metrics"]))
    unused = [p for p in M.SCHEMA["hybrid-burrow"] if not any(M.matches(p, w) for w in written)]
    assert unused == []


@pytest.mark.dem
@pytest.mark.fmu
def test_the_quick_suite_writes_exactly_its_kinds_schemas_in_strict_json(quick_run):
    base, p, _ = quick_run
    assert p.returncode == 0, p.stderr[-2000:]
    out = base / "out"
    summary = _strict((out / "summary.json").read_text())            # NaN, Infinity refused
    written = {k: set() for k in QUICK_KINDS}
    for name, e in summary["scenes"].items():
        comparison = _strict((out / "scenes" / name / "comparison.json").read_text())
        assert comparison["kind"] == e["kind"]
        assert unmatched_leaves(e["kind"], e["metrics"]) == [], name
        written[e["kind"]] |= set(M.leaf_paths(e["metrics"]))
    for kind in QUICK_KINDS:
        unused = [p for p in M.SCHEMA[kind] if p not in NOT_IN_QUICK.get(kind, {})
                  and not any(M.matches(p, w) for w in written[kind])]
        assert unused == [], kind
