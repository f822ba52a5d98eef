"""The whole burrower in DEM, real LIGGGHTS on the tiny burrower (spec.burrower
TINY_BURROWER_BED: some 3,100 spheres of 5 mm; one 2 mm cycle, about 4,600 DEM steps), one LIGGGHTS process
at a time:

* in.burrower's two pairs are in.foot's foot, vertex by vertex (the dumped meshes), each at its own hinge x;
* the campaign (python -m validation dem burrower, studies.dem_burrower.build) runs the tiny folding case in
  one sitting through its scheduled checkpoint (the end of the extension: its LIGGGHTS child restarts
  there), archives it and writes summary.json in the burrower archive's contract;
* the pairs move as the master says: front minus rear displacement is the prescribed extension, to roundoff;
* the quasi-static balance: while both pairs slide, the resistances the master balances agree on average;
* the locked control's plates do not move;
* the campaign on a dask LocalCluster (one sitting) archives on the client the same table as the local build,
  which ran the locked-open case in two sittings (a budget of 0 s: it stops at the scheduled checkpoint);
* a run stopped by a budget (stop_after one exchange) stops at its scheduled checkpoint, never in between;
  the checkpoint carried to a fresh folder (another machine: only it travels) and resumed there gives the
  same table, byte for byte, and the same R_T as the run with no stop;
* bad plan input: one line naming what is wrong, exit 2.
"""
from __future__ import annotations

import gzip
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from validation.paths import DECK_DIR, REPO
from validation.records import burrower_archive
from validation.run.burrower import MIN_PROBE_SHARE, STATE, STOPPED, TABLE_GZ, job_for, run_burrower, run_sitting
from validation.run.liggghts import _fmt, ensure_bed
from validation.run.meshes import write_closed_intruder, write_foot_meshes
from validation.spec.burrower import TINY_BURROWER, TINY_BURROWER_BED
from validation.spec.burrower_plans import load_plan, plan_path
from validation.spec.dem import FootScene
from validation.studies import dem_burrower

pytestmark = pytest.mark.skipif(shutil.which("liggghts") is None, reason="LIGGGHTS is not installed")


def _folding_case():
    _, cases = load_plan(plan_path("tiny"))
    return next(c for c in cases if c.scene.foot == "folding")


def _schedule(case, result: dict) -> list:
    """The run's scheduled checkpoints at the time step it ran with."""
    return case.scene.checkpoint_schedule(result["dt_s"])


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    """The tiny folding case built by the campaign in one sitting (no budget) into a temporary archive."""
    base = tmp_path_factory.mktemp("burrower")
    plan = _one_case_plan(base, "folding")
    s = dem_burrower.build(str(plan), archive=base / "archive", in_progress_root=base / "in-progress")
    assert s["errors"] == [] and s["done"] == 1 and s["stopped"] == 0
    calls = 1
    case = _folding_case()
    folder = burrower_archive.run_dir(base / "archive", case, case.seeds[0])
    table = gzip.decompress((folder / "table.csv.gz").read_bytes()).decode()
    return {"base": base, "summary": json.loads((base / "archive" / "summary.json").read_text()),
            "record": json.loads((folder / "run.json").read_text()), "table": table, "calls": calls,
            "case": case}


def _rows(text: str) -> list[dict]:
    lines = text.splitlines()
    head = lines[0].split(",")
    return [dict(zip(head, map(float, ln.split(",")))) for ln in lines[1:]]


def test_campaign_archives_in_the_contract(campaign):
    s, rec = campaign["summary"], campaign["record"]
    r = rec["result"]
    assert r["sittings"] == campaign["calls"] == 1
    # one sitting, yet the run restarted its child at its scheduled checkpoint (the end of the extension)
    assert r["checkpoint_schedule"] == {"per_half_stroke": 1, "exchanges": [r["exchanges_per_half"]]}
    assert _schedule(campaign["case"], r) == [r["exchanges_per_half"]] and r["children"] == 2
    assert len(r["checkpoint_overhead_s"]) == 1 and r["restart_bytes"]["gzip"] > 0
    assert s["schema_version"] == 1
    (c,) = s["cases"]
    for key in ("name", "design", "stroke_mm", "foot", "n_seeds", "seeds", "cycles", "backslip_mm",
                "translation_ratio", "wall_s", "cpu_s", "fresh"):
        assert key in c, key
    assert c["fresh"] is True and c["n_seeds"] == 1 and c["foot"] == "folding" and c["stroke_mm"] == 2.0
    assert set(c["backslip_mm"]) >= {"mean", "sd", "per_seed"} and len(c["backslip_mm"]["per_seed"]) == 1
    assert set(c["translation_ratio"]) >= {"mean", "sd", "per_seed", "paper_window"}
    assert len(c["per_cycle"][0]["translation_ratio"]) == 1
    assert 0.0 <= c["backslip_mm"]["mean"] <= 2.0
    assert rec["provenance"]["run_code_hash"] == burrower_archive.run_code_hash(campaign["case"], c["seeds"][0])
    assert not (campaign["base"] / "in-progress" / burrower_archive.run_key(campaign["case"], c["seeds"][0])).exists()


def test_pairs_move_as_the_master_says(campaign):
    rows = _rows(campaign["table"])
    assert len(rows) == campaign["record"]["result"]["exchanges"] > 100
    err = max(abs(r["x_front_m"] - r["x_rear_m"] - r["extension_m"]) for r in rows)
    assert err < 1e-9          # m: the two pairs' displacements differ by the prescribed extension
    assert max(r["extension_m"] for r in rows) == pytest.approx(0.002, abs=1e-15)
    assert rows[-1]["extension_m"] == pytest.approx(0.0, abs=1e-15)


def test_quasi_static_balance(campaign):
    """The body is massless: while both pairs slide (each took at least MIN_PROBE_SHARE of an increment within
    the last 10 exchanges), the resistances the master balances, R_front and R_rear (each pair's mean force
    over its last moving exchange), agree on average: |mean(R_front - R_rear)| below a quarter of their mean
    (measured on the tiny run: 4 and 17 %; docs/burrower.md).  A split that ignored the forces would leave
    one pair at its own resistance, the other at zero: a ratio near 1."""
    rows = _rows(campaign["table"])
    for ext in (1.0, 0.0):
        part = [r for r in rows if r["extension"] == ext]
        both = [r for i, r in enumerate(part) if i >= 10
                and any(q["phi"] >= MIN_PROBE_SHARE for q in part[i - 9:i + 1])
                and any(1.0 - q["phi"] >= MIN_PROBE_SHARE for q in part[i - 9:i + 1])]
        assert len(both) > 20, ext
        diff = sum(r["resist_front_N"] - r["resist_rear_N"] for r in both) / len(both)
        mean = sum(r["resist_front_N"] + r["resist_rear_N"] for r in both) / (2 * len(both))
        assert mean > 0.02
        assert abs(diff) < 0.25 * mean, (ext, diff, mean)


def test_folding_plates_move(campaign):
    rows = _rows(campaign["table"])
    start = TINY_BURROWER.foot_design.theta_min_deg
    moved = max(abs(r[k] - start) for r in rows for k in ("theta_left_front_deg", "theta_right_front_deg",
                                                           "theta_left_rear_deg", "theta_right_rear_deg"))
    assert moved > 0.1


def _one_case_plan(folder: Path, foot: str) -> Path:
    """The tiny plan with its one case of that foot."""
    d = json.loads(plan_path("tiny").read_text())
    d["cases"] = [c for c in d["cases"] if c["foot"] == foot]
    path = folder / f"plan-{foot}.json"
    path.write_text(json.dumps(d))
    return path


@pytest.fixture(scope="module")
def locked_open(tmp_path_factory):
    """The tiny locked-open case built locally in two sittings: a budget of 0 s ends the first at the run's
    scheduled checkpoint (not at its first exchange), the second finishes the run."""
    base = tmp_path_factory.mktemp("locked")
    plan = _one_case_plan(base, "locked-open")
    _, (case,) = load_plan(plan)
    ck = base / "in-progress" / burrower_archive.run_key(case, case.seeds[0])
    s = dem_burrower.build(str(plan), archive=base / "archive", sitting_s=0.0, in_progress_root=base / "in-progress")
    assert s["errors"] == [] and s["done"] == 0 and s["stopped"] == 1
    state = json.loads((ck / STATE).read_text())
    assert state["exchanges"] == state["checkpoints"][0] == case.scene.checkpoint_schedule(case.bed.dt_s)[0]
    s = dem_burrower.build(str(plan), archive=base / "archive", sitting_s=0.0, in_progress_root=base / "in-progress")
    assert s["errors"] == [] and s["done"] == 1 and not ck.exists()
    folder = burrower_archive.run_dir(base / "archive", case, case.seeds[0])
    return {"base": base, "plan": plan, "case": case, "folder": folder,
            "table": gzip.decompress((folder / "table.csv.gz").read_bytes()).decode()}


def test_locked_control_plates_do_not_move(locked_open):
    rows = _rows(locked_open["table"])
    theta = locked_open["case"].scene.foot_design.theta_max_deg
    for k in ("theta_left_front_deg", "theta_right_front_deg", "theta_left_rear_deg", "theta_right_rear_deg"):
        assert max(abs(r[k] - theta) for r in rows) < 1e-6, k
    assert max(abs(r["x_front_m"] - r["x_rear_m"] - r["extension_m"]) for r in rows) < 1e-9


def test_dask_campaign_archives_on_the_client(locked_open, tmp_path):
    """The same case as a task on a LocalCluster (one worker: one LIGGGHTS at a time; the run in one sitting),
    archived on the client: the same table, byte for byte, as the local build in two sittings."""
    from distributed import LocalCluster
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        s = dem_burrower.build(str(locked_open["plan"]), archive=tmp_path / "dask", dask=cluster.scheduler_address)
    assert s["errors"] == [] and s["done"] == 1
    case = locked_open["case"]
    folder = burrower_archive.run_dir(tmp_path / "dask", case, case.seeds[0])
    assert burrower_archive.status(tmp_path / "dask", case, case.seeds[0])[0] == "fresh"
    assert gzip.decompress((folder / "table.csv.gz").read_bytes()).decode() == locked_open["table"]
    assert json.loads((tmp_path / "dask" / "summary.json").read_text())["cases"][0]["fresh"] is True


def test_resumed_run_equals_unbroken(campaign, tmp_path):
    """Machine A runs a sitting with a budget of one exchange: it stops at the run's scheduled checkpoint, not
    before it.  Only its in-progress folder goes to machine B, which finishes the run: the table equals the
    campaign's (no stop) byte for byte, and so does R_T."""
    case = campaign["case"]
    bed = case.bed_for(case.seeds[0])
    ck_a = tmp_path / "ck_a"
    job = job_for(case.scene, bed, tmp_path / "machine_a", ck_a)
    assert run_sitting(job, ck_a, stop_after=1) == STOPPED
    assert sorted(p.name for p in ck_a.iterdir()) == ["burrower.restart.gz", "burrower_table.csv.gz", "job.json",
                                                      "state.json"]
    first = _schedule(case, campaign["record"]["result"])[0]
    assert first > 100          # the end of the extension, not the first exchange the budget was spent at
    state = json.loads((ck_a / STATE).read_text())
    assert state["exchanges"] == first and state["checkpoints"] == [first] and state["children"] == 1
    assert len(gzip.decompress((ck_a / TABLE_GZ).read_bytes()).decode().splitlines()) == first
    shutil.copytree(ck_a, tmp_path / "ck_b")
    shutil.rmtree(tmp_path / "machine_a")
    job_b = job_for(case.scene, bed, tmp_path / "machine_b", tmp_path / "ck_b")
    assert run_burrower(job_b, tmp_path / "ck_b") == 0
    assert (tmp_path / "machine_b" / "burrower_table.csv").read_text() == campaign["table"]
    res = json.loads((tmp_path / "machine_b" / "result.json").read_text())
    ref = campaign["record"]["result"]
    assert res["sittings"] == 2 and res["checkpoint_schedule"] == ref["checkpoint_schedule"]
    assert res["translation_ratio_window"] == ref["translation_ratio_window"]
    assert res["cycles"] == ref["cycles"] and res["half_strokes"] == ref["half_strokes"]


_DUMP = r"""
import sys
from validation.run.hinge import Liggghts
deck, log, out, meshes = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
args = ["liggghts", "-log", log, "-screen", log + ".screen"]
rest = sys.stdin.read().split()
for k in range(0, len(rest), 2):
    args += ["-var", rest[k], rest[k + 1]]
lmp = Liggghts(args)
lmp.file(deck)
for i, group in enumerate(meshes):
    lmp.command(f"dump d{i} all mesh/stl 1 {out}.{i}.*.stl " + group.replace(",", " "))
lmp.command("run 0")
if "x_h0" in sys.argv[1:2] or deck.endswith("in.foot"):
    print("x_h0", lmp.equal("x_h0"))
lmp.close()
"""


def _dump(deck: Path, variables: dict, out: Path, groups: list) -> dict:
    stdin = " ".join(f"{k} {v}" for k, v in variables.items())
    p = subprocess.run([sys.executable, "-c", _DUMP, str(deck), str(out) + ".log", str(out), *groups], cwd=REPO,
                       input=stdin, capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr[-2000:]
    found = dict(ln.split() for ln in p.stdout.splitlines() if ln.split()[:1] == ["x_h0"])
    verts = []
    for i in range(len(groups)):
        (stl,) = Path(out).parent.glob(f"{Path(out).name}.{i}.*.stl")       # the dump of the one step, run 0
        verts.append([tuple(map(float, ln.split()[1:4])) for ln in stl.read_text().splitlines()
                      if ln.strip().startswith("vertex")])
    return {"vars": {k: float(v) for k, v in found.items()}, "verts": verts}


def test_pair_geometry_equals_in_foot(tmp_path):
    """The dumped meshes of in.burrower's front and rear pairs are in.foot's foot (closed fold, the joint's
    margin, the same start angle), each shifted by its hinge x, vertex by vertex."""
    scene, bed = TINY_BURROWER, TINY_BURROWER_BED
    cached = ensure_bed(bed, progress=False)
    f = scene.foot_design
    write_foot_meshes(tmp_path / "meshes", f.l_m, f.h_m, f.t_m, f.w_c_m)
    write_closed_intruder(tmp_path / "meshes", f.l_m, f.h_m, f.w_c_m, scene.fold_walls_m())
    top_z = cached.surface_z_m - scene.foot_top_depth_m()
    foot = FootScene(design_name=scene.design_name, drive="opening", stroke_m=0.002, gap_m=scene.gap,
                     theta_start_deg=scene.theta_start_deg, hinge="library-overdamped", fold="closed",
                     settle_time_s=0.0)
    paths = {"bed_restart": cached.restart, "mesh_dir": tmp_path / "meshes", "out_dir": tmp_path,
             "deck_dir": DECK_DIR}
    fv = {k: _fmt(v) for k, v in foot.deck_vars(bed, top_z).items()} | {k: str(v) for k, v in paths.items()}
    one = _dump(DECK_DIR / "in.foot", fv, tmp_path / "foot", ["intr,plL,plR"])
    bv = {k: _fmt(v) for k, v in scene.deck_vars(bed, top_z).items()}
    bv |= {"bed_restart": str(cached.restart), "mesh_dir": str(tmp_path / "meshes"),
           "status_file": str(tmp_path / "status.txt")}
    two = _dump(DECK_DIR / "in.burrower", bv, tmp_path / "burrower", ["intrF,plLF,plRF", "intrR,plLR,plRR"])
    x_h0 = one["vars"]["x_h0"]
    ref = one["verts"][0]
    assert len(ref) == 3 * 12 * 3 + 2 * 12 * 3        # three boxes and the two fold walls, 12 triangles each
    for verts, x in zip(two["verts"], scene.hinge_starts_m(bed)):
        assert len(verts) == len(ref)
        err = max(max(abs(a[0] - x - (b[0] - x_h0)), abs(a[1] - b[1]), abs(a[2] - b[2])) for a, b in zip(verts, ref))
        assert err < 1e-9


@pytest.mark.parametrize("plan, message", [
    ({"description": "x", "cases": [{"name": "a", "stroke_mm": 30, "cycles": 6, "foot": "floppy", "bed": "tiny"}]},
     "plan.json cases[0] (a).foot must be one of folding, locked-open, locked-closed, got 'floppy'"),
    ({"description": "x", "cases": [{"name": "a", "stroke_mm": 30, "cycles": 6, "foot": "folding", "bed": "tiny",
                                     "colour": 1}]},
     "plan.json cases[0] has unknown key 'colour'; allowed: "),
    ({"description": "x", "cases": [{"name": "a", "stroke_mm": 30, "cycles": 0, "foot": "folding", "bed": "tiny"}]},
     "plan.json cases[0] (a).cycles must be a whole number in [1, 20], got 0"),
    ({"description": "x", "cases": [{"name": "a", "stroke_mm": 30, "cycles": 6, "foot": "folding",
                                     "bed": "burrower"}]},
     "plan.json cases[0] (a) needs 'grain_d_mm' (bed 'burrower')"),
    ({"description": "x", "cases": [{"name": "a", "stroke_mm": 2, "cycles": 1, "foot": "folding", "bed": "tiny",
                                     "scene_overrides": {"checkpoints_per_half_stroke": 0}}]},
     "plan.json cases[0] (a).scene_overrides.checkpoints_per_half_stroke must be a whole number in [1, 1000], "
     "got 0"),
    ({"description": "x", "cases": [{"name": "a", "stroke_mm": 2, "cycles": 1, "foot": "folding", "bed": "tiny",
                                     "scene_overrides": {"checkpoints_per_half_stroke": 2.5}}]},
     "plan.json cases[0] (a).scene_overrides.checkpoints_per_half_stroke must be a whole number in [1, 1000], "
     "got 2.5"),
    ({"description": "x", "cases": [{"name": "a", "stroke_mm": 2, "cycles": 1, "foot": "folding", "bed": "tiny",
                                     "scene_overrides": {"checkpoints_per_half_stroke": 220}}]},
     "plan.json cases[0] (a) makes a run that cannot be built: checkpoints_per_half_stroke must be a whole number "
     "in [1, 219] (the exchanges of a half-stroke), got 220"),
])
def test_bad_plan_one_line_exit_2(tmp_path, plan, message):
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(plan))
    p = subprocess.run([sys.executable, "-m", "validation", "dem", "burrower", "--plan", str(path), "--archive",
                        str(tmp_path / "archive")], cwd=REPO, capture_output=True, text=True, timeout=120)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], p.stderr


def test_negative_sitting_budget_exit_2(tmp_path):
    p = subprocess.run([sys.executable, "-m", "validation", "dem", "burrower", "--plan", "tiny", "--sitting-s", "-1",
                        "--archive", str(tmp_path / "archive")], cwd=REPO, capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and p.stderr.strip().splitlines() == ["error: --sitting-s must be in [0, 1e6] s, got -1.0"]


def test_unknown_plan_name_exit_2(tmp_path):
    p = subprocess.run([sys.executable, "-m", "validation", "dem", "burrower", "--plan", "nope", "--status"],
                       cwd=REPO, capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and p.stderr.strip() == ("error: --plan must be one of paper, tiny or a .json plan "
                                                      "file, got 'nope'")
