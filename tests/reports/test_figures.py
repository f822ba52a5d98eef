"""Figures never hide data: every figure of the quick report (matplotlib, Agg), drawn again from the quick run's
folder, has no legend and no annotation whose box overlaps, in display coordinates, a plotted line (its
segments), point (markers, scatter), fill_between polygon, bar or axhspan / axvspan band of any of its axes; and
every axis that shows tick labels is labelled with its unit."""
from __future__ import annotations

import json
import re
import shutil

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")
from matplotlib.collections import PathCollection, QuadMesh  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.path import Path as MPath  # noqa: E402
from matplotlib.transforms import Bbox  # noqa: E402

from reports import figures  # noqa: E402
from reports.sections import dem_reference_folder, dem_reference_section  # noqa: E402

#: Segments are sampled every this many display pixels (finer than a line's width).
STEP_PX = 1.0
#: An axis label names its unit: "quantity, unit", "(unit)", a ratio "a / b" or "%".
UNIT = re.compile(r",\s*[^,]+$|\([^)]*\)|/|%")


def _densify(xy: np.ndarray, closed: bool = False) -> np.ndarray:
    """The points along a polyline (or a polygon's edges), every STEP_PX."""
    xy = xy[np.all(np.isfinite(xy), axis=1)]
    if closed and len(xy) > 1:
        xy = np.vstack([xy, xy[:1]])
    if len(xy) < 2:
        return xy
    out = [xy[:1]]
    for a, b in zip(xy[:-1], xy[1:]):
        n = max(1, int(np.ceil(np.hypot(*(b - a)) / STEP_PX)))
        t = np.linspace(0.0, 1.0, n + 1)[1:, None]
        out.append(a + t * (b - a))
    return np.vstack(out)


def _data(ax) -> list[tuple[str, np.ndarray, MPath | None]]:
    """(what, sampled display points, the filled area as a display path or None) of each plotted artist."""
    out = []
    for ln in ax.lines:
        if not ln.get_visible():
            continue
        xy = ln.get_transform().transform(ln.get_xydata())
        drawn = ln.get_linestyle() not in ("None", "", " ", "none")
        out.append((f"line {ln.get_label()!r}", _densify(xy) if drawn else xy, None))
    for c in ax.collections:
        if not c.get_visible():
            continue
        if isinstance(c, PathCollection):           # scatter: the points
            out.append((f"points {c.get_label()!r}", c.get_offset_transform().transform(c.get_offsets()), None))
        elif isinstance(c, QuadMesh):                 # a colour map fills its whole extent
            xy = c.get_transform().transform(c.get_coordinates().reshape(-1, 2))
            box = Bbox.from_extents(*xy.min(axis=0), *xy.max(axis=0))
            path = MPath(box.corners()[[0, 1, 3, 2]], closed=False)
            out.append(("colour mesh", _densify(path.vertices, True), path))
        else:                                        # fill_between, error bars, line collections
            for p in c.get_paths():
                xy = c.get_transform().transform(p.vertices)
                filled = c.get_facecolor().size and np.any(np.asarray(c.get_facecolor())[:, 3] > 0)
                out.append((f"{type(c).__name__} {c.get_label()!r}", _densify(xy, bool(filled)),
                            MPath(xy) if filled else None))
    for p in ax.patches:                              # bars, axhspan / axvspan bands
        if not p.get_visible():
            continue
        xy = p.get_verts()
        out.append((f"{type(p).__name__} {p.get_label()!r}", _densify(xy, True), MPath(xy)))
    return out


def _boxes(fig, renderer) -> list[tuple[str, Bbox]]:
    """(what, display box) of every legend and every annotation or text block on the axes."""
    out = [(f"figure legend {i}", leg.get_window_extent(renderer)) for i, leg in enumerate(fig.legends)]
    for ax in fig.axes:
        if ax.get_legend() is not None:
            out.append((f"legend of {ax.get_title()!r}", ax.get_legend().get_window_extent(renderer)))
        for t in ax.texts:
            if t.get_visible() and t.get_text().strip():
                box = t.get_window_extent(renderer)
                patch = t.get_bbox_patch()
                if patch is not None:
                    box = Bbox.union([box, patch.get_window_extent(renderer)])
                out.append((f"text {t.get_text()[:40]!r} on {ax.get_title()!r}", box))
    return out


def overlaps(fig) -> list[str]:
    """Every (box, data artist) pair that overlaps inside an axes (data is clipped to its axes)."""
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    found = []
    for what, box in _boxes(fig, r):
        for ax in fig.axes:
            clip = Bbox.intersection(box, ax.bbox)
            if clip is None or clip.width <= 0 or clip.height <= 0:
                continue
            for name, pts, area in _data(ax):
                hit = bool(len(pts)) and bool(np.any((pts[:, 0] > clip.x0) & (pts[:, 0] < clip.x1)
                                                     & (pts[:, 1] > clip.y0) & (pts[:, 1] < clip.y1)))
                if not hit and area is not None:
                    probe = np.vstack([clip.corners(), [[clip.x0 + clip.width / 2, clip.y0 + clip.height / 2]]])
                    hit = bool(np.any(area.contains_points(probe)))
                if hit:
                    found.append(f"{what} overlaps {name} in axes {ax.get_title() or ax.get_ylabel()!r}")
    return found


def unlabelled(fig) -> list[str]:
    fig.canvas.draw()
    bad = []
    for ax in fig.axes:
        for axis, label in (("x", ax.get_xlabel()), ("y", ax.get_ylabel())):
            ticks = ax.get_xticklabels() if axis == "x" else ax.get_yticklabels()
            if not any(t.get_visible() and t.get_text() for t in ticks):
                continue                              # a shared axis without tick labels: its label is below
            if not label.strip() or not UNIT.search(label):
                bad.append(f"{axis} axis of {ax.get_title() or ax.get_ylabel()!r}: label {label!r} names no unit")
    return bad


@pytest.mark.dem
@pytest.mark.fmu
def test_no_figure_of_the_quick_report_hides_data_and_every_axis_has_its_unit(quick_run, tmp_path, monkeypatch):
    base, p, _ = quick_run
    assert p.returncode == 0, p.stdout + p.stderr
    out = tmp_path / "out"
    shutil.copytree(base / "out", out)
    summary = json.loads((out / "summary.json").read_text())
    seen, problems = [], []
    save = Figure.savefig

    def checked(fig, fname, *a, **k):                 # every figure is checked as it is written
        seen.append(str(fname))
        problems.extend(f"{getattr(fname, 'name', 'in-memory PNG')}: {x}" for x in overlaps(fig) + unlabelled(fig))
        return save(fig, fname, *a, **k)

    monkeypatch.setattr(Figure, "savefig", checked)
    figures.write_figures(out, summary)
    folder = dem_reference_folder(out, summary)
    assert folder is not None
    dem_reference_section(folder)                     # the reference set's figures, drawn in its section
    # every scene's figures: the RFT predictions' four, each fidelity scene's, the DEM check's and the archive's
    assert len(seen) >= 4 + sum(e["kind"] in ("foot-drag", "burrow") for e in summary["scenes"].values()) + 2
    assert not problems, "\n".join(problems)


def test_the_check_finds_a_legend_over_a_line_and_a_band():
    """The check is not vacuous: a legend placed over a line and an axhspan band, and an unlabelled axis, fail."""
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots()
    ax.plot([0, 10], [0, 10], label="a line")
    ax.axhspan(4, 6, color="0.8", label="a band")
    ax.legend(loc="center")
    ax.text(5, 5, "a note on the line", fontsize=8)
    hits = overlaps(fig)
    assert any("legend" in h and "overlaps line 'a line'" in h for h in hits) and any("'a band'" in h for h in hits)
    assert any(h.startswith("text 'a note on the line'") for h in hits)
    assert unlabelled(fig)
    plt.close(fig)
    fig, ax = plt.subplots()
    ax.plot([0, 10], [0, 10], label="a line")
    ax.set_xlabel("x, mm"); ax.set_ylabel("y, N")
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1))
    assert overlaps(fig) == [] and unlabelled(fig) == []
    plt.close(fig)
