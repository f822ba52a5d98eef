"""Resumable DEM runs (validation.run.resumable), real LIGGGHTS on the tiny bed: a run stopped
after its first sitting, its checkpoint moved to a fresh folder (another machine: only the checkpoint
travels), and resumed there gives the same table, byte for byte, as the run whose sittings followed one
another at once; the checkpoint holds only compressed files and a state; in.resume specifies the scene as
in.foot does."""
from __future__ import annotations

import gzip
import json
import re
import shutil
from pathlib import Path

import pytest

from validation.paths import DECK_DIR
from validation.run.resumable import (
    RESTART_GZ,
    STATE,
    STOPPED,
    TABLE_GZ,
    discard_checkpoint,
    run_resumable,
    write_job,
)
from validation.spec.dem import TINY_BED, FootScene

pytestmark = pytest.mark.skipif(shutil.which("liggghts") is None, reason="LIGGGHTS is not installed")

#: a 4 mm opening drag of the tiny reversal scene's foot (25 deg start, 40 mm/s, the library's overdamped
#: hinge): about 1,900 drive steps, three sittings of at most 700
SCENE = FootScene(design_name="45-FJ", drive="opening", stroke_m=0.004, speed_m_s=0.04, theta_start_deg=25,
                  hinge="library-overdamped")
EVERY = 700


def _commands(path: Path) -> dict:
    """{fix ID | 'pair_style' | 'variable NAME': the whole command} of a deck, continuation lines joined."""
    text = re.sub(r"&\n\s*", " ", path.read_text())
    out = {}
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        w = line.split()
        if len(w) >= 2 and w[0] == "fix":
            out.setdefault(f"fix {w[1]}", " ".join(w))      # the first (in.foot redefines integrate for the active zone)
        elif w[:1] == ["pair_style"]:
            out["pair_style"] = " ".join(w)
        elif len(w) >= 3 and w[0] == "variable" and w[2] == "equal":
            out.setdefault(f"variable {w[1]}", " ".join(w))
    return out


def test_resume_deck_specifies_the_scene_as_in_foot():
    foot, resume = _commands(DECK_DIR / "in.foot"), _commands(DECK_DIR / "in.resume")
    own = {"variable step_drive", "variable n_start_now", "variable n_start", "variable omega_z_left",
           "variable omega_z_right"}      # set from the checkpoint, or by the library loop (external_hinge = 1)
    shared = sorted(k for k in resume if k in foot and k not in own)
    assert len(shared) > 60
    for k in shared:
        assert resume[k] == foot[k], k
    missing = sorted(k for k in foot if k.startswith("fix ") and k not in resume and k not in
                     ("fix freeze", "fix integrate"))       # the active zone's (refused) and nve/sphere (all)
    assert missing == []


def test_resumed_run_equals_unbroken(tmp_path):
    job = write_job(SCENE, TINY_BED, tmp_path / "unbroken", tmp_path / "ck_unbroken", EVERY)
    assert run_resumable(job) == 0
    unbroken = (tmp_path / "unbroken" / "foot_table.txt").read_text()
    state = json.loads((tmp_path / "unbroken" / "resumable.json").read_text())
    assert state["sittings"] == 3 and state["done"] == state["n_drive"]

    first = write_job(SCENE, TINY_BED, tmp_path / "machine_a", tmp_path / "ck_a", EVERY)
    assert run_resumable(first, max_sittings=1) == STOPPED
    ck = tmp_path / "ck_a"
    assert sorted(p.name for p in ck.iterdir()) == sorted([RESTART_GZ, TABLE_GZ, STATE])
    so_far = gzip.decompress((ck / TABLE_GZ).read_bytes()).decode()
    assert so_far and unbroken.split("\n", 1)[1].startswith(so_far)     # the rows so far, compressed
    # another machine: a fresh folder, only the checkpoint carried over
    shutil.copytree(ck, tmp_path / "ck_b")
    discard_checkpoint(ck)
    assert not ck.exists()
    second = write_job(SCENE, TINY_BED, tmp_path / "machine_b", tmp_path / "ck_b", EVERY)
    assert run_resumable(second) == 0
    resumed = (tmp_path / "machine_b" / "foot_table.txt").read_text()
    assert resumed == unbroken
    assert "FOOT DONE" in (tmp_path / "machine_b" / "foot_status.txt").read_text()


def test_refuses_the_active_zone(tmp_path):
    from dataclasses import replace
    with pytest.raises(ValueError, match="active_margin_m") as e:
        write_job(replace(SCENE, active_margin_m=0.01), TINY_BED, tmp_path / "x", tmp_path / "ck", EVERY)
    assert "\n" not in str(e.value)
