"""The archived heavy coupled runs (validation.hybrid_archive): provenance, freshness, and R_T beside the
paper in every record (the report reads them without rerunning)."""
import gzip
import json

import pandas as pd
import pytest

from validation import hybrid_archive


def test_every_archived_heavy_run_is_fresh_and_carries_its_provenance():
    runs = hybrid_archive.load()
    if not runs:
        pytest.skip("no heavy coupled run archived yet (make hybrid-heavy)")
    for r in runs:
        assert r["freshness"] == "fresh", f"{r['scene']} is stale: rerun make hybrid-heavy"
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
