"""Top views of the DEM foot in its grains, on one real LIGGGHTS run of the tiny reversal with
in.foot's dumps on: the slab holds the grains it should, the frames are the table's closed and fully open ones,
the foot drawn from the run's geometry and the table's angles lies where LIGGGHTS put its meshes, the figure hides
no data and names its units, and the archive keeps the views beside the table."""
from __future__ import annotations

import gzip
import io
import json
from dataclasses import replace

import matplotlib
import numpy as np
import pytest

from reports import foot_views as report_views
from tests.reports.test_figures import overlaps, unlabelled
from validation.analysis.compare import closed_angle_deg, mean_theta_deg
from validation.analysis.foot_views import foot_outline_mm
from validation.records import foot_views as fv
from validation.records.dem_archive import run_dir
from validation.run.liggghts import load_run, run_scene
from validation.spec import plans
from validation.studies import dem_reference as reference

matplotlib.use("Agg")

#: In.foot dumps every this much travel in these tests (the tiny reversal's legs are 35 mm).
EVERY_M = 0.002


@pytest.fixture(scope="module")
def dumped(tmp_path_factory, tiny_bed):
    """The shipped tiny reversal run once with in.foot's dumps every 2 mm: (folder, table, scene, views)."""
    scene, bed = plans.shipped_dem_scene("45FJ_reversal_tiny")
    scene = replace(scene, vtk_every_m=EVERY_M)
    folder = tmp_path_factory.mktemp("views") / "run"
    run_scene(scene, bed, folder, timeout_s=900, progress=False)
    df = load_run(folder)
    return folder, df, scene, fv.build_views(folder, df, scene)


def _frame_times(folder, df):
    status = fv.read_status(folder / "foot_status.txt")
    step0 = fv.drive_start_step(folder / "log.foot")
    return {step: (step - step0) * status["dt_s"] for step, _ in fv.dumped_frames(folder)}


@pytest.mark.dem
def test_the_slab_holds_the_grains_within_one_diameter_of_mid_height(dumped):
    folder, _, scene, views = dumped
    top = json.loads((folder / "scene.json").read_text())["foot_top_z_m"]
    z_mid_mm = (top - 0.5 * scene.foot.h_m) * 1e3
    assert views["z_mid_mm"] == pytest.approx(z_mid_mm, abs=1e-3)
    for which, fr in views["frames"].items():
        g = fv.read_vtk_points(folder / "vtk" / fr["file"])
        z_mm, d_mm = g["z"] * 1e3, 2e3 * g["radius"]
        inside = np.abs(z_mm - z_mid_mm) <= d_mm
        assert 0 < inside.sum() < len(z_mm), which            # some grains in the slab, some out of it
        want = sorted(zip(np.round(g["x"][inside] * 1e3, 3), np.round(g["y"][inside] * 1e3, 3),
                          np.round(z_mm[inside], 3)))
        kept = fr["grains_mm"]
        assert sorted(zip(kept["x"], kept["y"], kept["z"])) == want, which
        assert np.all(np.abs(np.asarray(kept["z"]) - z_mid_mm) <= np.asarray(kept["d"]) + 1e-3)
        assert fr["n_slab"] == len(want)
        assert fr["n_grains_dumped"] == len(z_mm) == fv.read_status(folder / "foot_status.txt")["n_start"]


@pytest.mark.dem
def test_the_frames_are_the_tables_full_opening_and_closed_angle(dumped):
    folder, df, scene, views = dumped
    times = _frame_times(folder, df)
    assert views["n_frames_dumped"] == len(times) >= 30
    spacing = EVERY_M / scene.speed_m_s
    theta = mean_theta_deg(df).to_numpy()
    t = df["time_s"].to_numpy()
    op, cl = views["frames"]["open"], views["frames"]["closed"]
    # fully open: the dumped frame nearest the row of the table's largest mean angle
    t_max = t[np.argmax(theta)]
    assert op["time_s"] == times[op["step"]]
    assert abs(op["time_s"] - t_max) <= 0.5 * spacing + 1e-9
    assert all(abs(op["time_s"] - t_max) <= abs(x - t_max) for x in times.values())
    assert 0.5 * (op["theta_left_deg"] + op["theta_right_deg"]) >= theta.max() - 2.0
    # closed: a frame of the closing leg's tail, the rows theta_min averages, at theta_min
    leg = df[df["leg"] == 1]
    n = max(1, int(len(leg) * 0.15))
    tail_t = leg["time_s"].to_numpy()[-n:]
    theta_min = closed_angle_deg(leg)
    assert tail_t[0] <= cl["time_s"] <= tail_t[-1] and cl["leg"] == 1
    assert abs(0.5 * (cl["theta_left_deg"] + cl["theta_right_deg"]) - theta_min) < 2.0
    assert views["targets"]["closed"]["theta_deg"] == pytest.approx(theta_min)


@pytest.mark.dem
def test_the_foot_is_drawn_where_liggghts_put_its_meshes(dumped):
    """The outline from the run's geometry at the table's angles and position meets the foot LIGGGHTS dumped at
    that frame (dump mesh/stl): every drawn corner is a vertex of the dumped meshes to 0.02 mm."""
    folder, _, _, views = dumped
    for which, fr in views["frames"].items():
        stl = folder / "vtk" / f"foot_{fr['step']}.stl"
        verts = np.array([[float(x) * 1e3 for x in ln.split()[1:3]] for ln in stl.read_text().splitlines()
                          if ln.split()[:1] == ["vertex"]])
        for part, poly in foot_outline_mm(views["geometry"], fr["hinge_x_mm"], fr["theta_left_deg"],
                                          fr["theta_right_deg"]).items():
            gap = np.min(np.hypot(*(verts[None, :, :] - poly[:, None, :]).transpose(2, 0, 1)), axis=1)
            assert gap.max() < 0.02, f"{which} {part}: a corner {gap.max():.3f} mm from the dumped mesh"


@pytest.mark.dem
def test_the_figure_hides_no_data_and_names_its_units(dumped):
    views = dumped[3]
    fig = report_views.figure(views, "tiny-45-FJ-reversal")
    assert overlaps(fig) == [] and unlabelled(fig) == []
    assert all(ax.get_xlabel().endswith(", mm") and ax.get_ylabel().endswith(", mm") for ax in fig.axes)
    matplotlib.pyplot.close(fig)


@pytest.mark.dem
def test_the_archive_keeps_the_views_beside_the_table_and_the_report_draws_them(dumped, tmp_path):
    folder, df, scene, views = dumped
    data = fv.views_bytes(views)
    assert len(data) < 40_000, len(data)              # small: the slab at two frames, compressed
    assert data == fv.views_bytes(fv.build_views(folder, df, scene))          # the same run, the same bytes
    (case,) = plans.plan("tiny")
    case = replace(case, scene=scene)
    buf = io.StringIO()
    df.to_csv(buf, index=False)
    result = {"record": {"case": case.name, "seed": case.seeds[0], "facts": {}, "provenance": {},
                         "case_spec": case.as_dict(), "views": {"file": fv.VIEWS_FILE, "bytes": len(data)}},
              "table_gz": gzip.compress(buf.getvalue().encode(), mtime=0), "views_gz": data}
    archive = tmp_path / "archive"
    reference.archive_one(result, case, case.seeds[0], archive)
    dest = run_dir(archive, case, case.seeds[0])
    assert sorted(p.name for p in dest.iterdir()) == ["run.json", "table.csv.gz", fv.VIEWS_FILE]
    assert fv.read_views(dest) == json.loads(json.dumps(views))
    summary = {"cases": [{"name": case.name, "study": case.study, "reference": False,
                          "runs": [{"seed": case.seeds[0]}, {"seed": case.seeds[1]}]}]}
    listed = reference.foot_views(summary, archive)
    assert [v["views"] is not None for v in listed] == [True, False]
    html = report_views.section(listed, lambda fig: "data:image/png;base64,")
    assert html.count("<img") == 1 and f"No top view archived: {case.name} ({case.seeds[1]})" in html
