"""Verdicts that cannot lie: a gate without a finite figure is an error (never a known failure or a pass), a
per-seed figure is judged as a distribution against u_val and a seed split is no agreement, a calibration
fit on a bound quotes no uncertainty, a gate is a validation or says it is a sanity check."""
from __future__ import annotations

import copy
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from rft_model.references import published
from validation.analysis.uncertainty import fit_diagnostics, seed_distribution
from validation.job.gates import exit_status, scene_status, verdict
from validation.spec.gates import Gate, SceneError, parse_gate
from validation.spec.scenes import shipped_scenes

REPO = Path(__file__).resolve().parents[2]
#: The DEM-calibrated R_T of 45-FJ at 100 mm per seed, %, as the four-pour calibration gives it (the issue's).
SPLIT_SEEDS_PCT = [61.2, 25.2, 55.4, 27.6]
METRIC = "prediction_table.seed_distributions.dem_calibrated.45-FJ_100mm.E_mean_pct"


#: The robot's R_T at 100 mm and its tolerance, % (rft_model.references, Sec. 4.3).
D_PCT, U_D_PCT = published("RT_45FJ_100mm_pct").value, published("RT_45FJ_100mm_pct").tolerance


def _dist(values, D=D_PCT, u_D=U_D_PCT, ref="RT_45FJ_100mm_pct"):
    return seed_distribution(values, range(len(values)), reference=ref, D_pct=D, u_D_pct=u_D)


def _metrics(dist) -> dict:
    return {"prediction_table": {"seed_distributions": {"dem_calibrated": {"45-FJ_100mm": dist}}}}


def _u_val_gate(**kw) -> Gate:
    return Gate(metric=METRIC, op="|x| <=", value="u_val", why="w", reference="RT_45FJ_100mm_pct", **kw)


@pytest.mark.parametrize("metrics", [{}, {"E": {"rft": None}}, {"E": {"rft": float("nan")}}, {"E": {"rft": "1"}}])
@pytest.mark.parametrize("known_failure", ["", "a known discrepancy"])
def test_a_gate_without_a_finite_figure_is_an_error_and_exit_3(metrics, known_failure):
    g = verdict(Gate(metric="E.rft", op="|x| <=", value=1.0, why="w", known_failure=known_failure), metrics)
    assert g["verdict"] == "error" and g["observed"] is None and g["note"]
    assert scene_status([g]) == "error" and exit_status({"s": {"status": scene_status([g])}}) == 3
    # an error outranks a failed gate in the same scene
    failed = verdict(Gate(metric="x", op="<", value=0.0, why="w"), {"x": 1.0})
    assert scene_status([failed, g]) == "error"


def test_a_known_failure_with_a_missing_figure_exits_3_end_to_end(tmp_path):
    """A burrow scene run at rft only: its known-failure gate on the FMU's E is a path of the kind (accepted
    before the run) that this scene does not write: error, status 3, never known-fail."""
    data = json.loads((REPO / "validation" / "scenes" / "45FJ_burrow_30mm.json").read_text())
    data.update(name="rft_only_30mm", fidelities=["rft"])
    data["gates"] = [g for g in data["gates"] if g["metric"].endswith(".E.fmu")]
    assert data["gates"] and data["gates"][0]["known_failure"]
    scene = tmp_path / "rft_only.json"
    scene.write_text(json.dumps(data))
    p = subprocess.run([sys.executable, "-m", "validation", "run", str(scene), "--out", str(tmp_path / "out"),
                        "--history", str(tmp_path / "h.sqlite"), "--quiet"], cwd=REPO, capture_output=True,
                       text=True, timeout=300)
    assert p.returncode == 3, p.stdout + p.stderr
    e = json.loads((tmp_path / "out" / "summary.json").read_text())["scenes"]["rft_only_30mm"]
    assert e["status"] == "error" and e["gates"][0]["verdict"] == "error"
    assert "published_points.RT_45FJ_30mm_pct.E.fmu" in e["error"]


def test_the_seed_distribution_of_the_split_calibration():
    d = _dist(SPLIT_SEEDS_PCT)
    assert d["n"] == 4 and d["mean_pct"] == pytest.approx(42.35)
    assert d["sd_pct"] == pytest.approx(18.59, abs=0.01) and d["u_num_pct"] == pytest.approx(d["sd_pct"] / 2)
    assert d["u_val_pct"] == pytest.approx(math.hypot(d["u_num_pct"], U_D_PCT))
    assert d["E_mean_pct"] == pytest.approx(42.35 - D_PCT)
    assert d["seed_split"] and d["clusters_pct"] == [[25.2, 27.6], [55.4, 61.2]]
    assert "61.2, 25.2, 55.4, 27.6" in d["summary"] and "split" in d["summary"]


@pytest.mark.parametrize("values", [[45.0, 46.5, 48.5, 46.0], [10.8, 2.1, 19.6, 11.6], [30.0, 60.0]])
def test_no_split_without_two_clusters_of_two(values):
    assert not _dist(values)["seed_split"]


def test_a_split_distribution_is_no_pass_though_its_mean_is_within_u_val():
    d = _dist(SPLIT_SEEDS_PCT)
    assert abs(d["E_mean_pct"]) <= d["u_val_pct"]                  # the mean alone would pass
    g = verdict(_u_val_gate(), _metrics(d))
    assert g["verdict"] == "fail" and g["value"] == pytest.approx(d["u_val_pct"]) and g["seed_split"]
    assert g["seeds"] == d["summary"]
    assert verdict(_u_val_gate(known_failure="the seeds split"), _metrics(d))["verdict"] == "known-fail"
    # seeds that agree: the same gate passes (and a known failure then passes unexpectedly)
    ok = _dist([45.0, 46.5, 48.5, 46.0])
    assert verdict(_u_val_gate(), _metrics(ok))["verdict"] == "pass"
    assert verdict(_u_val_gate(known_failure="k"), _metrics(ok))["verdict"] == "unexpected-pass"
    # a distribution held to another reference, or without u_val, gives no verdict
    other = _dist(SPLIT_SEEDS_PCT, ref="RT_45FJ_30mm_pct")
    assert verdict(_u_val_gate(), _metrics(other))["verdict"] == "error"
    bare = seed_distribution(SPLIT_SEEDS_PCT, range(4))
    assert verdict(_u_val_gate(), _metrics(dict(bare, E_mean_pct=0.0)))["verdict"] == "error"


def test_the_shipped_calibrated_gates_judge_the_seed_mean_against_u_val():
    gates = {g.metric: g for g in shipped_scenes()["rft_predictions"].gates}
    for s in ("100", "30"):
        g = gates[f"prediction_table.seed_distributions.dem_calibrated.45-FJ_{s}mm.E_mean_pct"]
        assert g.value == "u_val" and g.reference == f"RT_45FJ_{s}mm_pct" and g.known_failure and g.kind == "validation"


def _calibration(levels_mm=(0.0, 10.0, 20.0, 40.0, 70.0), d_inf=0.02, seed_d_inf=0.02):
    params = {"anchor_N": [1.9, 2.7], "penetrate_N": [1.7, 2.6], "anchor_mobilisation_m": [0.006, 0.03, 0.04],
              "penetrate_mobilisation_m": [0.006, d_inf, 0.5]}
    seeds = [1, 2]
    per_seed = {str(s): copy.deepcopy(params) for s in seeds}
    per_seed["2"]["penetrate_mobilisation_m"][1] = seed_d_inf
    pts = [{"mode": m, "seed": s, "s_prev_mm": x, "d_mm": 5.0} for m in ("anchor", "penetrate") for s in seeds
           for x in levels_mm]
    u = {k: [0.01] * len(v) for k, v in params.items()}
    return {"parameters": params, "u": u, "per_seed": per_seed, "seeds": seeds,
            "fit_quality": {"mobilisation_points": pts}}


def test_a_fit_on_a_bound_quotes_no_uncertainty():
    free = fit_diagnostics(_calibration())["parameters"]["penetrate_mobilisation_d_inf_m"]
    assert free["u_quoted"] and free["u"] == 0.01 and not free["on_bound"]
    pooled = fit_diagnostics(_calibration(d_inf=0.3, seed_d_inf=0.3))
    p = pooled["parameters"]["penetrate_mobilisation_d_inf_m"]
    assert p["on_bound"] and p["bound"] == 0.3 and p["u"] is None and p["seeds_on_bound"] == 2
    assert any("penetrate d_inf" in n and "not quoted" in n for n in pooled["notes"])
    one_seed = fit_diagnostics(_calibration(seed_d_inf=0.3))["parameters"]["penetrate_mobilisation_d_inf_m"]
    assert not one_seed["on_bound"] and one_seed["seeds_on_bound"] == 1 and one_seed["u"] is None


def test_a_fit_with_as_many_parameters_as_levels_is_exactly_determined():
    over = fit_diagnostics(_calibration())["sides"]["anchor"]
    assert over["mobilisation_levels"] == 5 and over["mobilisation_determination"] == "over-determined"
    exact = fit_diagnostics(_calibration(levels_mm=(0.0, 10.0, 10.4, 40.0)))
    side = exact["sides"]["anchor"]
    assert side["mobilisation_levels"] == 3 and side["mobilisation_determination"] == "exactly determined"
    assert side["per_seed"]["1"]["determination"] == "exactly determined"
    assert any("exactly determined" in n for n in exact["notes"])


def test_a_validation_gate_wider_than_u_D_must_say_why():
    g = {"metric": "published_points.RT_45FJ_100mm_pct.E.rft", "op": "|x| <=", "value": 25.0,
         "reference": "RT_45FJ_100mm_pct", "why": "close enough"}
    with pytest.raises(SceneError, match="wider than u_D 1.1 of RT_45FJ_100mm_pct"):
        parse_gate("gates[1]", g)
    assert parse_gate("gates[1]", dict(g, kind="sanity")).kind == "sanity"
    assert parse_gate("gates[1]", dict(g, why="A bound wider than u_D: the model is far off.")).value == 25.0
    with pytest.raises(SceneError, match="kind must be one of validation, sanity"):
        parse_gate("gates[1]", dict(g, kind="smoke"))


def test_the_shipped_can_hardly_fail_gates_are_sanity_checks():
    scenes = shipped_scenes()
    kinds = {(n, g.metric): g.kind for n, sc in scenes.items() for g in sc.gates}
    for n, sc in scenes.items():
        if sc.kind == "hybrid-burrow":
            assert kinds[(n, "translation_ratio")] == "sanity" and kinds[(n, "cycle_count")] == "sanity"
    assert kinds[("cost_reversal", "checks.n_points")] == "sanity"
    mob = {g.metric: g for g in scenes["45FJ_burrow_100mm_mobilised"].gates}["published_points.RT_45FJ_100mm_pct.E.rft"]
    assert mob.kind == "validation" and mob.value == pytest.approx(1.1) and mob.known_failure


@pytest.mark.dem
@pytest.mark.fmu
def test_the_quick_suite_shows_the_calibrated_R_T_per_seed_and_no_plain_pass_at_100mm(quick_run):
    base, p, _ = quick_run
    assert p.returncode == 0, p.stderr[-2000:]
    s = json.loads((base / "out" / "summary.json").read_text())
    e = s["scenes"]["rft_predictions"]
    dists = e["metrics"]["prediction_table"]["seed_distributions"]["dem_calibrated"]
    for row in ("45-FJ_100mm", "45-FJ_30mm"):
        d = dists[row]
        assert d["n"] == 4 and len(d["per_seed_pct"]) == 4 and {"mean_pct", "sd_pct", "u_val_pct"} <= set(d)
    gates = {g["metric"]: g for g in e["gates"]}
    g100 = gates[METRIC]
    if dists["45-FJ_100mm"]["seed_split"]:
        assert g100["verdict"] != "pass" and "split" in g100["seeds"]
    fit = e["metrics"]["calibration_fit"]
    assert fit["parameters"]["penetrate_mobilisation_d_inf_m"]["u"] is None           # it sits on its bound
    html = (base / "out" / "index.html").read_text()
    assert "R_T per seed" in html and "Sanity checks" in html and "bounds and determination" in html
    # the sanity checks are listed apart from the validation gates
    gates_part, sanity_part = html.split('<h2 id="sanity">')[0], html.split('<h2 id="sanity">')[1].split("<h2>")[0]
    assert "comparison.translation_ratio.fmu" in sanity_part and "comparison.translation_ratio.fmu" not in \
        gates_part.split("<h2>Gates</h2>")[1]
