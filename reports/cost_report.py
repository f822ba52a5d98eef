"""A cost ladder's part of the report: error against wall time, log-log, one marker per fidelity, each point
numbered by its row of the table, the front drawn, and the points' table (cost, error, fresh or archived).
Each panel's errors and front are the scene's metrics (validation.analysis.pareto.panels)."""
from __future__ import annotations

import html
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .layout import legend_outside  # noqa: E402

MARKERS = {"rft": ("o", "tab:blue"), "fmu": ("s", "tab:green"), "dem": ("^", "tab:red"), "hybrid": ("D", "tab:purple")}


def _num(v, digits=3, unit=""):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return ""
    return f"{v:.{digits}g}" + (f" {unit}" if unit else "")


def figure(folder: Path, metrics: dict) -> Path:
    """folder/pareto.png: each panel's points by fidelity and its Pareto front."""
    panels = metrics["panels"]
    fig, axes = plt.subplots(1, len(panels), figsize=(6.2 * len(panels), 4.4), squeeze=False)
    pts = metrics["pareto"]
    for ax, panel in zip(axes[0], panels):
        errors, bars = panel["error"], panel["error_bar"]
        seen, placed = set(), []
        floor = min((e for e in errors if e), default=1e-3) / 10
        for number, (p, e, bar) in enumerate(zip(pts, errors, bars), 1):
            if e is None or not p.get("wall_s"):
                continue
            m, col = MARKERS.get(p["fidelity"], ("x", "k"))
            shown = max(e, floor)            # an exact zero cannot sit on a log axis
            ax.errorbar([p["wall_s"]], [shown], yerr=[[0], [bar or 0]] if bar else None, fmt=m, color=col,
                        mfc="none" if not p["fresh"] else col, ms=7, capsize=3,
                        label=p["fidelity"] if p["fidelity"] not in seen else None)
            seen.add(p["fidelity"])
            # each point carries its row number of the table below the figure; numbers of points within a
            # tenth of a decade of an earlier one's are set beside it, not over it
            at = (math.log10(p["wall_s"]), math.log10(shown))
            stack = sum(abs(at[0] - q[0]) < 0.15 and abs(at[1] - q[1]) < 0.06 for q in placed)
            placed.append(at)
            ax.annotate(str(number), (p["wall_s"], shown), fontsize=7, xytext=(5 + 9 * stack, 2),
                        textcoords="offset points")
        front = [next(i for i, p in enumerate(pts) if p["setting"] == s) for s in panel["front"]]
        if front:
            ax.step([pts[i]["wall_s"] for i in front], [max(errors[i], floor) for i in front], where="post",
                    color="0.3", lw=1, ls="--", label="Pareto front")
        ax.set_xscale("log"); ax.set_yscale("log")
        ax.set_xlabel("wall time of the run, s (hollow: archived run, its own time)"); ax.set_ylabel(panel["label"])
        ax.grid(alpha=0.3, which="both"); legend_outside(ax)
    fig.suptitle(f"Cost ladder {metrics['ladder']}: error against wall time")
    fig.tight_layout()
    out = folder / "pareto.png"
    fig.savefig(out, dpi=90)
    plt.close(fig)
    return out


def section(folder: Path, metrics: dict, img) -> str:
    """The ladder's HTML: its figure and its table."""
    panels = metrics["panels"]
    head = ["#", "fidelity", "setting", "wall s", "CPU s", "peak MB", "fresh"] + [p["label"] for p in panels] + ["note"]
    rows = []
    for number, p in enumerate(metrics["pareto"], 1):
        errs = "".join(f"<td class='n'>{_num(pn['error'][number - 1])}"
                       f"{(' ± ' + _num(pn['error_bar'][number - 1], 2)) if pn['error_bar'][number - 1] else ''}</td>"
                       for pn in panels)
        fresh = "fresh" if p["fresh"] else ("archived, STALE" if p.get("stale") else "archived")
        rows.append(f"<tr><td class='n'>{number}</td><td>{html.escape(p['fidelity'])}</td><td>{html.escape(p['setting'])}</td>"
                    f"<td class='n'>{_num(p['wall_s'], 4)}</td><td class='n'>{_num(p['cpu_s'], 4)}</td>"
                    f"<td class='n'>{_num(p['peak_rss_mb'], 4)}</td><td>{fresh}</td>{errs}"
                    f"<td>{html.escape(p.get('note', ''))}</td></tr>")
    out = [img(folder / "pareto.png", f"cost ladder {metrics['ladder']}: error against wall time (each point's "
               "number is its row in the table)"),
           "<table><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in head) + "</tr>" + "".join(rows) + "</table>"]
    fronts = [(pn["label"], pn["front"]) for pn in panels]
    out.append("<p>" + "; ".join(f"front of {html.escape(label)}: {html.escape(' → '.join(f))}" for label, f in fronts)
               + "</p>")
    if metrics.get("not_on_the_ladder_yet"):
        out.append("<p>Not on the ladder yet: " + html.escape("; ".join(metrics["not_on_the_ladder_yet"])) + ".</p>")
    st = metrics.get("library_hinge_stability") or {}
    if st.get("rows"):
        out.append("<h4>Library-loop hinge: coupling interval against the deck hinge at the same grain</h4>"
                   f"<p>Stable when the angle's RMS difference from the deck hinge's run ({html.escape(st['deck_case'])})"
                   f" is at most {_num(st['tolerance_theta_rms_deg'])} deg (twice the finest DEM's seed scatter). "
                   f"Default interval {st['default_steps_per_call']} step(s); largest stable "
                   f"{st.get('largest_stable_steps')}; smallest unstable {st.get('smallest_unstable_steps')}; "
                   f"margin {_num(st.get('default_margin'))}.</p><table><tr><th>steps per hinge update</th>"
                   "<th>status</th><th>angle RMS diff, deg</th><th>resistance RMS diff, N</th><th>wall / deck</th>"
                   "<th>stable</th></tr>"
                   + "".join(f"<tr><td>{r['steps_per_call']}</td><td>{html.escape(r['status'])}</td>"
                             f"<td class='n'>{_num(r.get('theta_rms_deg'))}</td><td class='n'>{_num(r.get('force_rms_N'))}</td>"
                             f"<td class='n'>{_num(r.get('wall_over_deck'))}</td><td>{r.get('stable', '')}</td></tr>"
                             for r in st["rows"]) + "</table>")
    elif st.get("note"):
        out.append(f"<p>Library-loop hinge stability: {html.escape(st['note'])}.</p>")
    if metrics["ladder"] == "reversal":
        out.append(f"<p>Errors against the finest DEM ({html.escape(metrics['finest_dem'])}, mean over "
                   f"{metrics['finest_dem_pours']} pours): the reversal window is {_num(metrics['window_mm'])} mm after "
                   f"the reversal at {_num(metrics['reversal_mm'])} mm of path, the steady branches the rest; the error "
                   "bar is the seed scatter (sd over the finest case's pours of each pour's error). Each cost-cutting "
                   "effect on the closing drag, against the full bed, is in the DEM reference set's section.</p>")
    return "".join(out)
