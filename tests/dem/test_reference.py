"""The archived DEM reference set: resumable build, schema and provenance, staleness (real LIGGGHTS, tiny bed).
The tiny build itself is tests/conftest.py's tiny_archive (one per session: test_dem_dask compares with it)."""
import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from validation.records import dem_archive
from validation.spec import plans
from validation.studies import dem_reference as reference

REPO = Path(__file__).resolve().parents[2]
CONTRACT_FACTS = ("opening_distance_mm", "closing_distance_mm", "theta_min_deg", "packing_fraction")


def test_build_resumes_where_it_stopped(tiny_archive):
    archive, status_1, err_1, err_2 = tiny_archive
    assert [line.split()[0] for line in status_1 if line] == ["fresh", "missing"]
    assert "1 run(s) to do" in err_1 and "1 run(s) to do" in err_2      # the resumed build did only the second
    case = plans.plan("tiny")[0]
    assert all(dem_archive.archived_status(dem_archive.run_dir(archive, case, s), case, s) == "fresh"
               for s in case.seeds)


def test_summary_schema_and_provenance(tiny_archive):
    archive = tiny_archive[0]
    summary = json.loads((archive / "summary.json").read_text())
    assert summary["schema_version"] == 1
    (case,) = summary["cases"]
    for key, kind in (("design", str), ("drag", str), ("depth", str), ("grain_d_mm", float), ("reference", bool),
                      ("n_seeds", int), ("facts", dict)):
        assert isinstance(case[key], kind), key
    assert case["drag"] in ("opening", "closing", "reversal") and case["depth"] in ("surface", "buried")
    assert case["n_seeds"] == 2
    for fact in CONTRACT_FACTS:
        assert set(case["facts"][fact]) >= {"mean", "sd"}, fact
    seeds = set()
    for run in case["runs"]:
        prov = run["provenance"]
        assert prov["liggghts_version"].startswith("LIGGGHTS")
        assert prov["wall_s"] > 0 and len(prov["run_code_hash"]) == 16 and len(prov["deck_hash"]) == 16
        seeds.add(prov["seed"])
    assert len(seeds) == 2                                   # two independent pours
    # physics of the tiny reversal: the force changes sign, the angles stay within their stops
    assert case["facts"]["force_sign_change_at_reversal"]["mean"] == 1.0
    pf = case["facts"]["packing_fraction"]["mean"]
    assert 0.45 < pf < 0.70                                  # random packings of spheres lie between loose and close
    assert case["facts"]["theta_min_deg"]["mean"] <= 45.0 + 1.0


def test_changed_deck_marks_the_archive_stale(tiny_archive, tmp_path):
    """The tiny archive's runs go stale when a deck of a copy of the checkout changes (records.provenance)."""
    archive = tiny_archive[0]
    case = plans.plan("tiny")[0]
    root = tmp_path / "checkout"
    for part in ("validation", "rft_model", "fmu", "reports", "liggghts_inputs"):
        shutil.copytree(REPO / part, root / part, ignore=shutil.ignore_patterns("reference-data", "__pycache__"))
    folder = dem_archive.run_dir(archive, case, case.seeds[0])
    assert dem_archive.archived_status(folder, case, case.seeds[0], root) == "fresh"
    with open(root / "liggghts_inputs" / "in.foot", "a") as f:
        f.write("# a changed deck\n")
    assert dem_archive.archived_status(folder, case, case.seeds[0], root) == "stale"
    assert dem_archive.summarise(archive, [case], root)["cases"][0]["stale_runs"] == 2


def test_committed_archive_has_schema_and_provenance():
    """The versioned reference set in the repository (make dem-reference): every run carries its provenance,
    every case its facts with mean and spread; stale runs are counted, not hidden."""
    path = REPO / "validation" / "reference-data" / "dem" / "summary.json"
    assert path.exists(), "the repository ships the archived reference set (make dem-reference)"
    summary = json.loads(path.read_text())
    assert summary["schema_version"] == 1
    planned = {c.name: c for c in plans.summary_cases()}      # the all plan and the plans it summarises
    for case in summary["cases"]:
        assert case["name"] in planned
        assert case["n_seeds"] == len(case["runs"]) >= 1
        for run in case["runs"]:
            assert {"run_code_hash", "deck_hash", "seed", "liggghts_version", "wall_s"} <= set(run["provenance"])
            folder = dem_archive.run_dir(path.parent, planned[case["name"]], run["seed"])
            assert (folder / "table.csv.gz").exists() and (folder / "run.json").exists()
        for name, stats in case["facts"].items():
            if stats["mean"] is not None:
                assert math.isfinite(stats["mean"]), name


def test_a_pour_seed_equal_to_a_deck_template_seed_is_refused():
    """LIGGGHTS refuses an insertion whose seeds are not all different (found building the reference set)."""
    from validation.spec.dem import DECK_TEMPLATE_SEEDS, BedSpec
    for seed in DECK_TEMPLATE_SEEDS:
        with pytest.raises(ValueError, match="template seeds"):
            BedSpec(seed=seed).validate()
    assert not set(plans.SEEDS) & set(DECK_TEMPLATE_SEEDS)


def test_template_seeds_are_the_decks():
    """DECK_TEMPLATE_SEEDS is read back from in.bed's particletemplate / particledistribution lines."""
    import re

    from validation.spec.dem import DECK_TEMPLATE_SEEDS
    text = (REPO / "liggghts_inputs" / "in.bed").read_text()
    found = {int(m) for m in re.findall(r"particle(?:template/sphere|distribution/discrete)\s+(\d+)", text)}
    assert found == set(DECK_TEMPLATE_SEEDS)


def test_rft_side_of_a_dem_comparison_spans_the_dem_hinges():
    """The RFT anchoring plane of a scene with DEM runs tip to tip across the DEM's hinge gap (Eq. 2 with the
    hinges at +-(w_c/2 + gap)); an RFT-only scene keeps the paper's geometry (hinges on the intruder edges)."""
    from dataclasses import replace as dc_replace

    from rft_model.designs import design
    from validation.run.fidelities import rft_drag
    from validation.spec.dem import dem_specs
    from validation.spec.scenes import load_scene
    scene = load_scene(REPO / "validation" / "scenes" / "45FJ_reversal_tiny.json")
    foot, _ = dem_specs(scene)
    d = design(scene.design)
    df = rft_drag(scene)
    k = d.medium.alpha_x_N_per_m3 * (0.5 * d.h_m) * d.h_m                  # top edges at the surface
    def plane_m(frame, gap_m):
        return d.w_c_m + 2 * gap_m + 2 * d.l_m * np.sin(np.radians(frame["theta_deg"]))
    leg0 = df[df["leg"] == 0]
    assert foot.gap > 0 and len(leg0) > 10
    np.testing.assert_allclose(leg0["resistance_N"], k * plane_m(leg0, foot.gap), rtol=1e-12)
    rft_only = rft_drag(dc_replace(scene, fidelities=("rft",)))
    leg0 = rft_only[rft_only["leg"] == 0]
    np.testing.assert_allclose(leg0["resistance_N"], k * plane_m(leg0, 0.0), rtol=1e-12)


def test_a_dense_pour_packs_tighter_and_every_bed_reports_its_packing(tmp_path):
    """pour_friction: the bed first settles with low friction, then with the real one (in.bed); the bulk
    packing rises (measured here: 0.509 plain, 0.552 with pour_friction 0.1, tiny bed)."""
    from dataclasses import replace as dc_replace

    from validation.run.liggghts import ensure_bed, packing_fraction
    from validation.spec.dem import TINY_BED
    out = {}
    for name, spec in (("plain", TINY_BED), ("dense", dc_replace(TINY_BED, pour_friction=0.1))):
        bed = ensure_bed(spec, cache_dir=tmp_path, progress=False)
        out[name] = packing_fraction(bed.folder / "bed_atoms.txt", spec.box_x_m, spec.box_y_m, bed.surface_z_m)
    assert 0.45 < out["plain"] < out["dense"] - 0.02 < 0.66      # random loose < dense < random close packing
    with pytest.raises(ValueError, match="pour_friction"):
        dc_replace(TINY_BED, pour_friction=0.9).validate()      # above the grain friction


def test_a_reproducible_failure_is_data_until_its_inputs_change(tiny_archive, tmp_path):
    """A run that failed by itself (an ERROR line, spheres lost) is archived as failed.json: the build skips
    it while its provenance matches, the summary lists it, --retry-failed reruns it, and a changed deck makes
    it say nothing (missing again)."""
    archive = tmp_path / "archive"
    shutil.copytree(tiny_archive[0], archive)
    case = plans.plan("tiny")[0]
    seed = case.seeds[0]
    shutil.rmtree(dem_archive.run_dir(archive, case, seed))
    dem_archive.record_failure(archive, case, seed, "2 spheres left the box during the foot run", 12.0)
    assert dem_archive.archived_status(dem_archive.run_dir(archive, case, seed), case, seed) == "failed"
    with pytest.raises(ValueError, match="finished run"):             # never over a finished run
        dem_archive.record_failure(archive, case, case.seeds[1], "x", 1.0)
    import io
    log = io.StringIO()
    summary = reference.build("tiny", archive, jobs=1, log=log, progress=False)
    assert "0 run(s) to do" in log.getvalue() and "--retry-failed" in log.getvalue()
    assert [(f["case"], f["seed"]) for f in summary["failed_runs"]] == [(case.name, seed)]
    log = io.StringIO()
    reference.build("tiny", archive, jobs=1, log=log, progress=False, max_runs=0, retry_failed=True)
    assert "FAILED before" not in log.getvalue()                      # queued again (max_runs 0: not run)
    root = tmp_path / "checkout"
    for part in ("validation", "rft_model", "fmu", "reports", "liggghts_inputs"):
        shutil.copytree(REPO / part, root / part, ignore=shutil.ignore_patterns("reference-data", "__pycache__"))
    with open(root / "liggghts_inputs" / "in.foot", "a") as f:
        f.write("# a changed deck\n")
    assert dem_archive.archived_status(dem_archive.run_dir(archive, case, seed), case, seed, root) == "missing"


def test_a_time_limit_is_not_archived_as_a_failure(tmp_path):
    """A run stopped by its time limit (the machine, not the run) leaves nothing in the archive."""
    from validation.run.liggghts import LiggghtsError
    case = plans.plan("tiny")[0]
    seed = case.seeds[0]
    with pytest.raises(LiggghtsError) as err:
        reference.build_one(case, seed, tmp_path / "archive", tmp_path / "work", timeout_s=2.0, progress=False)
    assert not err.value.reproducible and "time limit" in err.value.error_line
    assert dem_archive.archived_status(dem_archive.run_dir(tmp_path / "archive", case, seed), case, seed) == "missing"
