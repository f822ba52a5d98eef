"""Top views of the DEM foot in its grains, beside theta(x) in the DEM reference section: for
every archived run that kept its views (validation.records.foot_views), the foot closed (at theta_min) and fully
open, drawn from the run's geometry and its plate angles at that frame, with the grains within one diameter of
the foot's mid-height; "no top view archived" for the runs without.
"""
from __future__ import annotations

import html

import matplotlib
import numpy as np

from validation.analysis.foot_views import FRAMES, foot_outline_mm

from .layout import GAP

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Circle, Patch, Polygon  # noqa: E402

#: Room shown around the foot, mm (choice of this project: a few grains beyond its open tips).
MARGIN_MM = 12.0
_TITLES = {"closed": "closed (theta_min)", "open": "fully open"}
_PART_COLOURS = {"intruder": "0.15", "plate": "C1", "fold_wall": "C3"}


def _panel(ax, views: dict, which: str):
    fr = views["frames"][which]
    g = {k: np.asarray(v, dtype=float) for k, v in fr["grains_mm"].items()}
    dz = g["z"] - views["z_mid_mm"]
    r = 0.5 * g["d"]
    cut = np.abs(dz) < r                                  # the grains the mid-height plane cuts: their section
    section = np.sqrt(np.clip(r ** 2 - dz ** 2, 0.0, None))
    ax.add_collection(PatchCollection([Circle((x, y), s) for x, y, s in zip(g["x"][cut], g["y"][cut], section[cut])],
                                      facecolor="C0", edgecolor="none", alpha=0.75))
    ax.add_collection(PatchCollection([Circle((x, y), rr) for x, y, rr in zip(g["x"][~cut], g["y"][~cut], r[~cut])],
                                      facecolor="none", edgecolor="0.6", lw=0.5))
    parts = foot_outline_mm(views["geometry"], fr["hinge_x_mm"], fr["theta_left_deg"], fr["theta_right_deg"])
    for name, poly in parts.items():
        kind = "plate" if name.startswith("plate") else "fold_wall" if name.startswith("fold") else "intruder"
        ax.add_patch(Polygon(poly, closed=True, facecolor=_PART_COLOURS[kind], edgecolor="k", lw=0.6, zorder=3))
    geo = views["geometry"]
    reach = 0.5 * geo["w_c_mm"] + geo["gap_mm"] + geo["l_mm"] + geo["t_mm"] + MARGIN_MM
    xh = fr["hinge_x_mm"]
    ax.set_xlim(xh - geo["l_mm"] - MARGIN_MM, xh + MARGIN_MM)
    ax.set_ylim(-reach, reach)
    ax.set_aspect("equal")
    ax.set_xlabel("x (travel), mm"); ax.set_ylabel("y (lateral), mm")
    ax.set_title(f"{_TITLES[which]}: theta {fr['theta_left_deg']:.1f} / {fr['theta_right_deg']:.1f} deg at "
                 f"{fr['displacement_mm']:.1f} mm (leg {fr['leg']})", fontsize=8)


def _legend(ax, geo: dict):
    """The legend to the right of the panel, of proxies (the collections carry no label of their own)."""
    handles = [Line2D([], [], ls="none", marker="o", color="C0", alpha=0.75,
                      label="grain cut by the mid-height plane (its section)"),
               Line2D([], [], ls="none", marker="o", mfc="none", mec="0.6", label="grain within one diameter of it, not cut"),
               Patch(color=_PART_COLOURS["intruder"], label="intruder"),
               Patch(color=_PART_COLOURS["plate"], label="plates (the table's angles)")]
    if geo.get("fold_walls_mm"):
        handles.append(Patch(color=_PART_COLOURS["fold_wall"], label="fold walls (closed fold)"))
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1 + GAP, 1.0), borderaxespad=0.0, fontsize=7)


def figure(views: dict, title: str):
    """The two panels (closed, fully open) of one run's views, as a matplotlib figure."""
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.6))
    for ax, which in zip(axes, FRAMES):
        _panel(ax, views, which)
    _legend(axes[1], views["geometry"])
    fig.suptitle(f"{title}: top view at mid-height z = {views['z_mid_mm']:.1f} mm (grains with |z - z_mid| <= d)",
                 fontsize=9)
    fig.tight_layout()
    return fig


def section(views: list[dict], png) -> str:
    """The HTML of the top views: a figure per run that kept them (``png`` turns a figure into an img src),
    and the runs without listed once, by case."""
    out = ["<h3>Top views of the foot in its grains</h3><p>For a run that kept its dumps: the foot closed (the "
           "frame in theta_min's window nearest theta_min) and fully open (the frame nearest the table's largest "
           "angle), the intruder and both plates drawn from the run's geometry at the table's angles, and the grains "
           "within one grain diameter of the foot's mid-height (validation/records/foot_views.py).</p>"]
    without: dict[str, list[str]] = {}
    for v in views:
        if v.get("views") is None:
            without.setdefault(v["case"], []).append(str(v["seed"]))
            continue
        name = f"{v['case']} seed {v['seed']}"
        src = png(figure(v["views"], name))
        out.append(f"<p><img src='{src}' alt='{html.escape('top view of ' + name)}' style='max-width:100%'></p>")
    if without:
        out.append("<p>No top view archived: " + "; ".join(
            f"{html.escape(c)} ({', '.join(seeds)})" for c, seeds in without.items()) + ".</p>")
    return "\n".join(out)
