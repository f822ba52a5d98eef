"""The archived heavy coupled runs (validation.records.hybrid_archive): provenance, freshness, and R_T beside the
paper in every record (the report reads them without rerunning)."""
import gzip
import json
import shutil

import pandas as pd
import pytest

from validation.paths import REPO
from validation.records import hybrid_archive


def test_every_archived_heavy_run_carries_its_provenance_and_freshness():
    """A stale archived run is flagged (the report's row, the cost_burrow_30mm gate on stale points), never a
    failure of the suite: a change of the FMU sources must not wait for 50 CPU-minutes of reruns to land."""
    runs = hybrid_archive.load()
    assert runs, "the repository ships the heavy coupled runs (make hybrid-heavy)"
    status = hybrid_archive.status()
    for r in runs:
        assert r["freshness"] in ("fresh", "stale") and r["freshness"] == status[r["scene"]]
        prov = r["provenance"]
        assert {"scene_hash", "code_hash", "commit", "liggghts", "wall_s"} <= set(prov) and prov["wall_s"] > 0
        m = r["metrics"]
        assert m["beside"]["paper_translation_ratio"] is not None
        # R_T is the body's travel over the actuator's: a burrower that neither flies nor is dragged back
        # further than it pushes stays within [-1, 1]
        assert not m["diverged"] and -1.0 <= m["translation_ratio"] <= 1.0
        with gzip.open(hybrid_archive.ARCHIVE / r["scene"] / "hybrid.csv.gz", "rt") as f:
            table = pd.read_csv(f)
        assert len(table) == m["cost"]["exchanges"]


def test_a_changed_scene_makes_its_archived_run_stale(tmp_path, monkeypatch):
    """The freshness test compares the scene's content hash: a record written for other content is stale."""
    name = next(iter(hybrid_archive.heavy_scenes()))
    (tmp_path / name).mkdir()
    (tmp_path / name / "run.json").write_text(json.dumps(
        {"scene": name, "metrics": {}, "provenance": {"scene_hash": "0" * 16, "code_hash": hybrid_archive.code_hash()}}))
    monkeypatch.setattr(hybrid_archive, "ARCHIVE", tmp_path)
    assert hybrid_archive.status()[name] == "stale"


def test_a_stale_heavy_run_is_flagged_in_the_report(tmp_path, monkeypatch):
    """Whatever the archive's state, the report's archived-runs table marks a stale record as failed."""
    from reports import sections
    name = next(iter(hybrid_archive.heavy_scenes()))
    src = hybrid_archive.ARCHIVE / name
    assert (src / "run.json").exists(), "the repository ships the heavy coupled runs (make hybrid-heavy)"
    rec = json.loads((src / "run.json").read_text())
    rec["provenance"]["code_hash"] = "0" * 16
    (tmp_path / name).mkdir()
    (tmp_path / name / "run.json").write_text(json.dumps(rec))
    monkeypatch.setattr(hybrid_archive, "ARCHIVE", tmp_path)
    html_text = sections.hybrid_archive_section()
    assert f'<tr class="fail"><td>{name}</td><td>stale</td>' in html_text


def test_the_archived_step_study_is_flagged_stale_when_its_code_changed(tmp_path, monkeypatch):
    """The stability and step-convergence study (study.json) carries the provenance hash of the coupled code
    and its own; the report says fresh for today's hash and STALE for any other (also a study with none)."""
    from reports import hybrid_study as report
    study = report.load()
    assert study is not None, "the repository ships the step study (make hybrid-study)"
    today = dict(study, provenance=dict(study["provenance"], code_hash=hybrid_archive.study_code_hash()))
    assert hybrid_archive.study_status(today) == "fresh" and "STALE" not in report.html_tables(today)
    for prov in (dict(study["provenance"], code_hash="0" * 16),
                 {k: v for k, v in study["provenance"].items() if k != "code_hash"}):
        old = dict(study, provenance=prov)
        assert hybrid_archive.study_status(old) == "stale" and "STALE" in report.html_tables(old)
    # the hash covers the FMU's C sources: a changed source in a copy of the checkout gives another hash
    copy = tmp_path / "repo"
    for part in ("validation", "rft_model", "fmu", "reports", "liggghts_inputs"):
        shutil.copytree(REPO / part, copy / part, ignore=shutil.ignore_patterns("reference-data", "__pycache__"))
    same = hybrid_archive.study_code_hash(copy)
    (copy / "fmu/src/model.c").write_text((copy / "fmu/src/model.c").read_text() + "\n/* changed */\n")
    assert same == hybrid_archive.study_code_hash() and hybrid_archive.study_code_hash(copy) != same


def test_a_record_carries_the_provenance_its_run_started_with(tmp_path, monkeypatch):
    """A harness output whose run started on other code (a SYNTHETIC summary: another code hash, commit and
    dirty flag than today's) is archived with those, so it is stale at once; an output without them is refused
    in one line and nothing is archived."""
    name = next(iter(hybrid_archive.heavy_scenes()))
    out = tmp_path / "out"
    (out / "scenes" / name).mkdir(parents=True)
    (out / "scenes" / name / "hybrid.csv").write_text("time_s\n0.0\n")
    summary = {"started_utc": "2026-01-01T00:00:00Z", "hybrid_code_hash_at_start": "0" * 16,
               "history": {"provenance": {"commit": "abc1234", "dirty": True}},
               "scenes": {name: {"status": "pass", "gates": [], "metrics": {}, "wall_s": 1.0}}}
    (out / "summary.json").write_text(json.dumps(summary))
    monkeypatch.setattr(hybrid_archive, "ARCHIVE", tmp_path / "archive")
    assert hybrid_archive.add(out) == [name]
    prov = json.loads((tmp_path / "archive" / name / "run.json").read_text())["provenance"]
    assert (prov["code_hash"], prov["commit"], prov["dirty"]) == ("0" * 16, "abc1234", True)
    assert hybrid_archive.status()[name] == "stale"
    del summary["hybrid_code_hash_at_start"]
    (out / "summary.json").write_text(json.dumps(summary))
    monkeypatch.setattr(hybrid_archive, "ARCHIVE", tmp_path / "archive2")
    with pytest.raises(hybrid_archive.ArchiveInputError, match="no provenance from the start of the run"):
        hybrid_archive.add(out)
    assert not (tmp_path / "archive2").exists()
