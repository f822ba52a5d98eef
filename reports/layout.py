"""Where the report's figures put what is not data, so that it never hides data: every legend and every block of
notes outside the axes (to the right of each panel; the figure's layout makes room), never over a plotted line,
point or band.  tests/reports/test_figures.py measures it on every figure of the quick report."""
from __future__ import annotations

import textwrap

#: Space between an axes' right edge and its legend or notes, in axes fraction.
GAP = 0.02
#: A legend label below a panel is wrapped to this many characters.
WRAP = 60


def legend_outside(ax, fontsize: float = 7, **kw):
    """The axes' legend to the right of it, top-aligned (nothing when nothing is labelled)."""
    handles, labels = ax.get_legend_handles_labels()
    if not handles:
        return None
    return ax.legend(handles, labels, loc="upper left", bbox_to_anchor=(1 + GAP, 1.0), borderaxespad=0.0,
                     fontsize=fontsize, **kw)


def notes_outside(ax, lines: list[str], fontsize: float = 7):
    """Lines of text (figures the panel judges) to the right of the axes, bottom-aligned, under its legend."""
    if not lines:
        return None
    return ax.text(1 + GAP, 0.0, "\n".join(lines), transform=ax.transAxes, fontsize=fontsize, va="bottom",
                   ha="left", bbox=dict(facecolor="white", alpha=0.9, lw=0.5, edgecolor="0.7"))


def legend_below(ax, fontsize: float = 7, drop: float = 0.16, notes: list[str] | None = None, **kw):
    """The axes' legend under it, below its x label, labels wrapped to the panel; notes (figures the panel
    judges) as the legend's title, in the same box."""
    handles, labels = ax.get_legend_handles_labels()
    if not handles and not notes:
        return None
    labels = [textwrap.fill(lab, WRAP) for lab in labels]
    leg = ax.legend(handles, labels, loc="upper left", bbox_to_anchor=(0.0, -drop), borderaxespad=0.0,
                    fontsize=fontsize, title="\n".join(textwrap.fill(n, WRAP) for n in notes) if notes else None, title_fontsize=fontsize, **kw)
    if notes:
        leg.get_title().set_ha("left")
        leg._legend_box.align = "left"
    return leg
