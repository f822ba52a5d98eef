"""The DEM reference set's section of the report: the reference facts beside the experiment, the gap-to-grain
and grain-size studies, the cost of each trick, theta(x) of every pour, as the dem_reference scene summarised
the archive (validation.job.kinds.dem_reference); and README.md's generated DEM tables.

  python -m reports.dem_reference [--scene DIR] [--out build/dem-reference-report/index.html]
"""
from __future__ import annotations

import argparse
import base64
import html
import io
import json
import sys
from pathlib import Path

import matplotlib

from rft_model.references import published
from validation.paths import BUILD, DEM_ARCHIVE
from validation.records.atomic import write_text
from validation.records.dem_tables import (
    CAUSES_HEAD,
    DOMAIN_HEAD,
    FOLD_HEAD,
    JOINT_HEAD,
    SENS_HEAD,
    causes_rows,
    domain_means_text,
    domain_rows,
    fold_rows,
    fold_summary_text,
    joint_intro,
    joint_rows,
    sensitivity_rows,
    sensitivity_slopes_text,
    sentence,
)
from validation.records.dem_tables import fmt_mean_sd as _mean_sd
from validation.records.dem_tables import fmt_num as _num

from . import foot_views
from .layout import legend_outside

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ARCHIVE = DEM_ARCHIVE
#: The dem_reference scene's folder of `python -m validation run` into its default output folder.
SCENE_FOLDER = BUILD / "validate" / "scenes" / "dem_reference"


def _html_table(head: list[str], rows: list[list[str]]) -> str:
    """An HTML table of text cells (the head and rows the README's tables are built from)."""
    return ("<table><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in head) + "</tr>"
            + "".join("<tr>" + "".join(f"<td>{html.escape(x)}</td>" for x in row) + "</tr>" for row in rows)
            + "</table>")


def _png(fig) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    plt.close(fig)
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()


def _fig_gap(rows: list[dict], summary: dict) -> str | None:
    rows = [r for r in rows if r.get("theta_min_deg") is not None]
    if not rows:
        return None
    fig, (a, b) = plt.subplots(1, 2, figsize=(15, 4.0))
    x = [r["gap_to_grain"] for r in rows]
    a.plot(x, [r["theta_min_deg"] for r in rows], "o-", color="C3", label="DEM, surface, one pour each")
    fj, nofj = published("theta_min_FJ_deg"), published("theta_min_45noFJ_deg")
    a.axhspan(fj.value - fj.tolerance, fj.value + fj.tolerance, color="C0", alpha=0.2,
              label=f"experiment with FJ ({fj.value:g} ± {fj.tolerance:g} deg)")
    a.axhspan(nofj.value - nofj.tolerance, nofj.value + nofj.tolerance, color="C1", alpha=0.2,
              label=f"experiment without FJ, 45 ({nofj.value:g} ± {nofj.tolerance:g} deg)")
    buried = sorted((c["gap_to_grain"], c["facts"]["theta_min_deg"]["mean"], c["facts"]["theta_min_deg"].get("sd"),
                     c["grain_d_mm"]) for c in summary["cases"]
                    if c["design"] == "45-FJ" and c["drag"] == "reversal" and c["study"] in ("grain", "reference")
                    and (c["facts"].get("theta_min_deg") or {}).get("mean") is not None)
    if buried:
        a.errorbar([r[0] for r in buried], [r[1] for r in buried], yerr=[r[2] or 0.0 for r in buried], fmt="^--",
                   color="C2", capsize=3, label="DEM, buried, real 5 mm gap, grains "
                   + "/".join(f"{r[3]:g}" for r in buried) + " mm")
    a.axvline(1.0, color="k", lw=0.8, ls=":")
    a.set_xlabel("joint gap / grain diameter, 1"); a.set_ylabel("closed angle theta_min, deg"); legend_outside(a)
    cd = [r.get("closing_distance_mm") for r in rows]
    b.plot([xi for xi, c in zip(x, cd) if c is not None], [c for c in cd if c is not None], "s-", color="C3",
           label="DEM")
    dem = published("open_close_distance_dem_mm")
    b.axhspan(dem.value - dem.tolerance, dem.value + dem.tolerance, color="0.6", alpha=0.3,
              label=f"paper's DEM, about {dem.value:g} mm")
    b.set_xlabel("joint gap / grain diameter, 1"); b.set_ylabel("closing distance, mm"); legend_outside(b)
    for ax in (a, b):
        ax.grid(alpha=0.3)
    fig.suptitle("Gap-to-grain: 45-FJ closing from 45 deg at the surface (4 mm grains), and the buried grain-size study")
    fig.tight_layout()
    return _png(fig)


def _fig_grain(study: dict) -> str | None:
    sizes = study.get("sizes_mm") or []
    if len(sizes) < 2:
        return None
    keys = [("opening_distance_mm", "opening distance, mm"), ("closing_distance_mm", "closing distance, mm"),
            ("theta_min_deg", "theta_min, deg"), ("force_before_reversal_N", "anchoring force at the reversal, N"),
            ("force_x_total_end_N", "x-force at the end (penetrating), N")]
    fig, axes = plt.subplots(1, len(keys), figsize=(17, 3.3))
    for ax, (key, label) in zip(axes, keys):
        e = study["facts"].get(key)
        if e is None:
            continue
        pts = [(s, v, sd) for s, v, sd in zip(sizes, e["values"], e["sd"]) if v is not None]
        if pts:
            ax.errorbar([p[0] for p in pts], [p[1] for p in pts], yerr=[p[2] or 0.0 for p in pts], fmt="o-",
                        color="C3", capsize=3)
        ax.set_xlabel("grain diameter, mm"); ax.set_ylabel(label); ax.grid(alpha=0.3)
    fig.suptitle("Grain-size study: 45-FJ reference drag, buried (error bars: seed sd where n > 1)")
    fig.tight_layout()
    return _png(fig)


def _fig_theta(theta: list[dict]) -> str | None:
    """theta(x) of every pour of the reference cases, each leg from its start (theta: what
    validation.studies.dem_reference.theta_histories wrote)."""
    if not theta:
        return None
    fig, axes = plt.subplots(1, 2, figsize=(13, 3.8))
    for ax, leg, title in ((axes[0], "0", "opening leg (dragged in -x)"), (axes[1], "1", "closing leg (back, +x)")):
        for i, c in enumerate(theta):
            for run in c["runs"]:
                part = run["legs"].get(leg)
                if part is None:
                    continue
                ax.plot(part["x_mm"], part["theta_deg"], color=f"C{i}", lw=0.9, alpha=0.7,
                        label=c["design"] if run is c["runs"][0] else None)
        ax.set_title(title, fontsize=9); ax.set_xlabel("displacement in the leg, mm"); ax.set_ylabel("theta, deg")
        ax.grid(alpha=0.3); legend_outside(ax, fontsize=8)
    fig.suptitle("Reference set: mean plate angle of every pour (buried at the experiments' depth)")
    fig.tight_layout()
    return _png(fig)


def section(summary: dict, theta: list[dict], views: list[dict] | None = None) -> str:
    """The HTML section (figures embedded) of the reference set's summary, its pours' theta(x) and beside it the
    archived runs' top views of the foot (``views``: validation.studies.dem_reference.foot_views)."""
    out = ["<section id='dem-reference'><h2>DEM reference set (LIGGGHTS)</h2>",
           "<p>Archived runs of <code>make dem-reference</code> (validation/reference-data/dem). u_num is the DEM's "
           "numerical uncertainty: the seed scatter of its mean (its standard error), combined with the grain-size "
           "study's GCI / 1.25 where that study's trend is monotone; u_D the published point's stated tolerance; "
           "E = S − D (ASME V&amp;V 20).</p>"]
    stale = sum(c["stale_runs"] for c in summary["cases"])
    if stale:
        out.append(f"<p class='warn'><b>{stale} archived run(s) are STALE</b>: the decks or the run parameters "
                   "changed since they ran (<code>python -m validation dem reference --rerun-stale</code>).</p>")
    failed = summary.get("failed_runs") or []
    if failed:
        out.append("<p class='warn'><b>Failed with today's decks</b> (archived as data, not rerun by the build; "
                   "<code>--retry-failed</code> reruns them): "
                   + "; ".join(f"{html.escape(f['case'])} seed {f['seed']}: {html.escape(f['error'])}" for f in failed)
                   + ".</p>")
    out.append("<h3>Reference configuration against the experiment</h3><table><tr><th>check</th><th>DEM S</th>"
               "<th>seed sd</th><th>n</th><th>u_num (seed ⊕ grid)</th><th>published D ± u_D</th><th>E = S − D</th>"
               "<th>verdict</th></tr>")
    for r in summary.get("experiment_comparison", []):
        d = "" if r.get("D") is None else f"{_num(r['D'])}" + (f" ± {_num(r['u_D'])}" if r.get("u_D") else "")
        verdict = r["verdict"] + (f" (by {_num(r['missed_by'], 2)} {r['unit']})" if r.get("missed_by") else "")
        out.append(f"<tr><td>{html.escape(r['check'])}</td><td>{_num(r.get('S'))} {html.escape(r['unit'])}</td>"
                   f"<td>{_num(r.get('sd'), 2)}</td><td>{r.get('n') or ''}</td>"
                   f"<td>{_num(r.get('u_num'), 2)}{' (grid ' + _num(r['u_num_grid'], 2) + ')' if r.get('u_num_grid') else ''}</td><td>{d}</td>"
                   f"<td>{_num(r.get('E'))}</td><td>{html.escape(verdict)}</td></tr>")
    out.append("</table>")
    joint = summary.get("joint_change") or {}
    if joint.get("designs"):
        out.append("<h3>What the closed joint changes</h3><p>" + html.escape(joint_intro(joint)) + "</p>"
                   + _html_table(JOINT_HEAD, joint_rows(joint)))
    out.append("<h3>Every case</h3><table><tr><th>case</th><th>seeds</th><th>grain, mm</th><th>gap / grain</th>"
               "<th>opening distance, mm</th><th>closing distance, mm</th><th>theta_min, deg</th><th>O1</th>"
               "<th>packing</th><th>spheres (active)</th><th>wall s per run</th></tr>")
    for c in (c for c in summary["cases"] if c["study"] != "calibration"):
        f = c["facts"]
        out.append(
            f"<tr><td>{html.escape(c['name'])}{' (reference)' if c['reference'] else ''}</td>"
            f"<td>{c['n_seeds']}/{c['n_seeds_planned']}{' stale ' + str(c['stale_runs']) if c['stale_runs'] else ''}</td>"
            f"<td>{_num(c['grain_d_mm'])}</td><td>{_num(c['gap_to_grain'], 2)}</td>"
            f"<td>{_mean_sd(f.get('opening_distance_mm'))}</td><td>{_mean_sd(f.get('closing_distance_mm'))}</td>"
            f"<td>{_mean_sd(f.get('theta_min_deg'))}</td><td>{_mean_sd(f.get('opening_O1_deg_per_mm2'), 2)}</td>"
            f"<td>{_mean_sd(f.get('packing_fraction'))}</td><td>{c['n_spheres']} ({c['n_active']})</td>"
            f"<td>{_mean_sd(c['wall_s'])}</td></tr>")
    out.append("</table>")
    fig = _fig_theta(theta)
    if fig:
        out.append(f"<p><img src='{fig}' alt='theta(x) of every pour of the reference cases' style='max-width:100%'></p>")
    if views is not None:
        out.append(foot_views.section(views, _png))
    for fig, alt in ((_fig_gap(summary.get("gap_study", []), summary),
                      "closed angle and closing distance against the ratio of joint gap to grain size"),
                     (_fig_grain(summary.get("grain_study", {})), "opening, closing, closed angle and the "
                      "steady forces against grain size")):
        if fig:
            out.append(f"<p><img src='{fig}' alt='{html.escape(alt)}' style='max-width:100%'></p>")
    g = summary.get("grain_study", {}).get("facts", {})
    conv = [(k, e["convergence"]) for k, e in g.items() if e.get("convergence")]
    if conv:
        out.append("<h3>Grid convergence (grain size as the grid)</h3><table><tr><th>fact</th><th>trend</th>"
                   "<th>observed order</th><th>extrapolated</th><th>GCI fine</th></tr>")
        for k, cv in conv:
            out.append(f"<tr><td>{k}</td><td>{cv['trend']}</td><td>{_num(cv['observed_order'])}</td>"
                       f"<td>{_num(cv['extrapolated'])}</td><td>{_num(cv['gci_fine_abs'])}</td></tr>")
        out.append("</table>")
    cost = summary.get("cost_study", [])
    if cost:
        out.append("<h3>Cost of each trick against the full bed (one seed, one build)</h3><table><tr><th>run</th>"
                   "<th>spheres (active)</th><th>ranks</th><th>wall s</th><th>wall / full</th><th>CPU s</th><th>CPU / full</th>"
                   "<th>theta_min error vs full, deg</th><th>seed sd</th><th>closing distance error vs full, mm</th>"
                   "<th>seed sd</th><th>end force error vs full, N</th><th>seed sd</th></tr>")
        for r in cost:
            out.append(f"<tr><td>{html.escape(r['note'])}</td><td>{r['n_spheres']} ({r['n_active']})</td>"
                       f"<td>{r['ranks']}</td><td>{_num(r['wall_s'])}</td><td>{_num(r['wall_ratio_to_full'], 2)}</td>"
                       f"<td>{_num(r.get('cpu_s'))}</td><td>{_num(r.get('cpu_ratio_to_full'), 2)}</td><td>{_num(r['theta_min_deg_error_vs_full'], 2)}</td>"
                       f"<td>{_num(r['theta_min_deg_seed_sd'], 2)}</td>"
                       f"<td>{_num(r['closing_distance_mm_error_vs_full'], 2)}</td>"
                       f"<td>{_num(r['closing_distance_mm_seed_sd'], 2)}</td>"
                       f"<td>{_num(r.get('force_x_total_end_N_error_vs_full'), 2)}</td>"
                       f"<td>{_num(r.get('force_x_total_end_N_seed_sd'), 2)}</td></tr>")
        out.append("</table>")
    fold = summary.get("fold_study") or {}
    if fold.get("rows"):
        out.append("<h3>The fold study: theta_min against g/d with the fold closed</h3><p>45-FJ closing from 45 deg "
                   "over 80 mm at the surface; the flexible joint's margin g = 5 mm (Sec. 2.1) closed at its fold "
                   "end by a fixed wall, beside its open-slot control on the same graded bed and pour; the zone's "
                   "grains around the foot's path give g/d. Wall time on one core with the machine's 1-minute load "
                   "at the run's start and end.</p>"
                   + _html_table(FOLD_HEAD, fold_rows(fold)))
        out.append(f"<p>{html.escape(fold_summary_text(fold))}</p>")
    sens = summary.get("sensitivity_study") or {}
    if sens.get("rows"):
        b = sens.get("baseline_facts") or {}
        out.append("<h3>The sensitivity study: the closed fold against the hinge law and the grain-foot friction</h3>"
                   f"<p>Each row changes one setting of {html.escape(sens['baseline'])} (theta_min "
                   f"{_num(b.get('theta_min_deg'))} deg, closing distance {_num(b.get('closing_distance_mm'))} mm), "
                   "on the same graded bed and pour; the ranges were fixed in the plan before the runs. "
                   + html.escape(sentence(sens["scatter"])) + ".</p>"
                   + _html_table(SENS_HEAD, sensitivity_rows(sens)))
        slopes = sensitivity_slopes_text(sens)
        if slopes:
            out.append(f"<p>Per setting: {html.escape(slopes)}.</p>")
    dom = summary.get("domain_study") or {}
    if dom.get("rows"):
        out.append("<h3>The domain study: the closed fold against the bed's floor, sides and ends</h3>"
                   f"<p>Each row moves one boundary of {html.escape(dom['baseline'])}'s bed (the floor under the "
                   "foot as the plan estimates it, the box's width, or its length), on the same seed; the ranges "
                   "were fixed in the plan before the runs (it says which rows were added after the first three, and "
                   "why). A new box is a new pour, so each change is from the "
                   "baseline's mean over its pours. A fact is bounded by the bed when it moves by more "
                   "than one baseline pour sd. " + html.escape(sentence(dom["scatter"])) + ".</p>"
                   + _html_table(DOMAIN_HEAD, domain_rows(dom)))
        means = domain_means_text(dom)
        if means:
            out.append(f"<p>{html.escape(means)}.</p>")
    causes = summary.get("closed_angle_causes") or {}
    if causes.get("rows"):
        out.append("<h3>The closed angle's candidate causes</h3><p>Each cause the closed fold's miss of the "
                   f"experiment's closed angle (its band from {_num(causes['band_lo_deg'])} deg) could come from, "
                   "beside the study that varies it and whether any of its runs reaches the band; the causes no "
                   "run varies say what is known of them.</p>"
                   + _html_table(CAUSES_HEAD, causes_rows(causes)))
    cal = [c for c in summary["cases"] if c["study"] == "calibration"]
    if cal:
        out.append("<h3>Calibration runs (reversal physics)</h3><p>Locked feet: the steady resistance "
                   "in fresh grains in each direction. The reversal matrix's tables feed rft_model's calibrated "
                   "law.</p><table><tr><th>case</th><th>seeds</th><th>theta, deg</th><th>anchoring, N</th>"
                   "<th>penetrating, N</th><th>wall s per run</th></tr>")
        for c in cal:
            f = c["facts"]
            out.append(f"<tr><td>{html.escape(c['name'])}</td><td>{c['n_seeds']}/{c['n_seeds_planned']}</td>"
                       f"<td>{_mean_sd(f.get('theta_locked_deg'))}</td>"
                       f"<td>{_mean_sd(f.get('force_anchoring_steady_N'))}</td>"
                       f"<td>{_mean_sd(f.get('force_penetrating_steady_N'))}</td><td>{_mean_sd(c['wall_s'])}</td></tr>")
        out.append("</table>")
    out.append("</section>")
    return "\n".join(out)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m reports.dem_reference", description=__doc__.splitlines()[0])
    p.add_argument("--scene", default=str(SCENE_FOLDER),
                   help="a validation run's dem_reference scene folder (python -m validation run dem_reference)")
    p.add_argument("--out", default=str(BUILD / "dem-reference-report" / "index.html"))
    args = p.parse_args(argv)
    path = Path(args.scene) / "dem_reference_summary.json"
    try:
        summary = json.loads(path.read_text())
        theta = json.loads((Path(args.scene) / "dem_reference_theta.json").read_text())
        views_path = Path(args.scene) / "dem_reference_views.json"
        views = json.loads(views_path.read_text()) if views_path.exists() else None
    except (OSError, ValueError) as exc:
        print(f"error: {path}: no readable DEM reference summary ({exc}); run make dem-reference, then "
              "python -m validation run dem_reference", file=sys.stderr)
        return 2
    page = ("<!doctype html><html><head><meta charset='utf-8'><title>DEM reference set</title><style>"
            "body{font-family:sans-serif;margin:2em;max-width:1200px} table{border-collapse:collapse;font-size:13px}"
            "td,th{border:1px solid #ccc;padding:3px 6px} .warn{color:#a00}</style></head><body>"
            + section(summary, theta, views) + "</body></html>")
    out = write_text(Path(args.out), page)
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
