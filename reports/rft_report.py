"""Figures and the HTML page of the RFT predictions; plots what validation computed, computes nothing."""
from __future__ import annotations

import html
from pathlib import Path

import matplotlib
import pandas as pd

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from rft_model.references import published  # noqa: E402

from .layout import legend_below, legend_outside  # noqa: E402


def _fig_workmap(out: Path, grid, opt, wm):
    th = np.sort(grid.theta_max_deg.unique())
    st = np.sort(grid.stroke_mm.unique())
    W = grid.pivot(index="theta_max_deg", columns="stroke_mm", values="net_work_mJ").loc[th, st].values
    fig, (a, b) = plt.subplots(1, 2, figsize=(14, 4.8))
    m = a.pcolormesh(st, th, W, shading="auto", cmap="viridis")
    fig.colorbar(m, ax=a, label="net work per cycle, mJ (one foot)")
    inside = opt.optimum_inside_grid.values
    a.plot(opt.stroke_mm[inside], opt.optimal_theta_max_deg[inside], "w--", label="optimum theta_max")
    a.plot([60], [wm["paper_optimal_theta_max_at_60mm_deg"]], "r*", ms=12, label=f"paper: ~{wm['paper_optimal_theta_max_at_60mm_deg']:g} deg at 60 mm (Fig. 11)")
    a.set_xlabel("stroke, mm"); a.set_ylabel("theta_max, deg"); legend_below(a, fontsize=8, facecolor="0.75")      # grey: the optimum's line is white
    a.set_title("RFT net work of one foot (cf. paper Fig. 11)")
    for s in (40, 60, 80, 100, 120):
        j = int(np.argmin(abs(st - s)))
        b.plot(th, W[:, j], label=f"{st[j]:.0f} mm")
    b.axvline(wm["paper_optimal_theta_max_at_60mm_deg"], color="r", lw=0.8, ls=":")
    b.set_xlabel("theta_max, deg"); b.set_ylabel("net work, mJ"); legend_outside(b, fontsize=8); b.grid(alpha=0.3)
    fig.tight_layout(); fig.savefig(out / "workmap.png", dpi=110); plt.close(fig)


def _fig_stage(out: Path, sf):
    fig, axs = plt.subplots(1, 3, figsize=(14, 5.2))
    for kind, style in (("opening", "-"), ("closing", "--"), ("reversal", ":")):
        d = sf[sf.drag == kind]
        axs[0].plot(d.displacement_mm, d.theta_deg, style, label=kind)
        axs[1].plot(d.displacement_mm, d.force_over_Fc, style, label=kind)
        axs[2].plot(d.displacement_mm, d.force_pair_N, style, label=kind)
    op, cl, th_c = (published(i) for i in ("open_distance_45FJ_mm", "close_distance_45FJ_mm", "theta_min_FJ_deg"))
    axs[0].errorbar([op.value], [45], xerr=[op.tolerance], fmt="ko", label=f"paper: open at {op.label()}")
    axs[0].errorbar([cl.value], [th_c.value], xerr=[cl.tolerance], yerr=[th_c.tolerance], fmt="ks",
                    label=f"paper: closed ~{th_c.value:g} deg at ~{cl.label()}")
    axs[0].set_ylabel("theta, deg"); axs[1].set_ylabel("force / F_c, 1 (one foot)"); axs[2].set_ylabel("pair + intruder force, N")
    for a in axs:
        a.set_xlabel("displacement, mm"); a.grid(alpha=0.3); legend_below(a, drop=0.14)
    axs[0].set_title("45-FJ kinematics (cf. Fig. 10 A)"); axs[1].set_title("one foot (cf. Fig. 10 B1/B2)")
    axs[2].set_title("foot pair (cf. Fig. 10 B3)")
    fig.tight_layout(); fig.savefig(out / "stage_forces.png", dpi=110); plt.close(fig)


def _fig_rt(out: Path, rt):
    fig, axs = plt.subplots(1, 2, figsize=(12, 4), sharey=True)
    names = list(dict.fromkeys(rt.design))
    dms = sorted(rt.mobilisation_mm.unique())
    x = np.arange(len(names))
    wbar = 0.8 / len(dms)
    for ax, s in zip(axs, sorted(rt.stroke_mm.unique())):
        for i, dm in enumerate(dms):
            v = [rt[(rt.design == n) & (rt.stroke_mm == s) & (rt.mobilisation_mm == dm)].translation_ratio.iloc[0] * 100
                 for n in names]
            ax.bar(x + (i - (len(dms) - 1) / 2) * wbar, v, wbar, label=f"d_m = {dm:g} mm")
        paper = rt[(rt.stroke_mm == s) & rt.paper_translation_ratio.notna()]
        for _, row in paper.drop_duplicates("design").iterrows():
            xi, yv = names.index(row.design), row.paper_translation_ratio * 100
            ax.plot(xi, yv, "k*", ms=14, label=f"paper (experiment, Sec. 4.3): {yv:.1f} %")
        ax.set_xlabel("design (Fig. 12)")
        ax.set_xticks(x, names); ax.set_title(f"R_T, stroke {s:.0f} mm"); ax.grid(alpha=0.3, axis="y")
        ax.axhline(0, color="k", lw=0.6)
    axs[0].set_ylabel("translation ratio, %")
    seen = {}
    for ax in axs:                      # each stroke's paper point has its own label
        for h, lab in zip(*ax.get_legend_handles_labels()):
            seen.setdefault(lab, h)
    fig.legend(list(seen.values()), list(seen), loc="lower center", ncol=len(seen), fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.07, 1, 1)); fig.savefig(out / "translation_ratio.png", dpi=110); plt.close(fig)


def _fig_traj(out: Path, tr):
    fig, (a, b) = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    a.plot(tr.time_s, tr.x_front_mm, label="front pair"); a.plot(tr.time_s, tr.x_rear_mm, label="rear pair")
    a.plot(tr.time_s, tr.x_body_mm, "k--", lw=0.8, label="body"); a.set_ylabel("position, mm"); legend_outside(a, 9); a.grid(alpha=0.3)
    b.plot(tr.time_s, tr.theta_front_deg, label="front"); b.plot(tr.time_s, tr.theta_rear_deg, label="rear")
    b.set_ylabel("foot angle, deg"); b.set_xlabel("time, s"); legend_outside(b, 9); b.grid(alpha=0.3)
    n, T = published("cycles_45FJ_100mm").value, published("period_45FJ_100mm_s").value
    a.set_title(f"45-FJ, 100 mm stroke, {n:g} cycles of {T:g} s (cf. Fig. 13 A), mobilisation off")
    fig.tight_layout(); fig.savefig(out / "trajectory.png", dpi=110); plt.close(fig)


def _table(df, cols=None, fmt="{:.4g}") -> str:
    cols = cols or list(df.columns)
    head = "".join(f"<th>{html.escape(c)}</th>" for c in cols)
    body = []
    for _, r in df[cols].iterrows():
        cells = []
        for c in cols:
            v = r[c]
            cells.append(f"<td>{fmt.format(v) if isinstance(v, float) else html.escape(str(v))}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    return f"<table><tr>{head}</tr>{''.join(body)}</table>"


def write_report(out: Path, results: dict, summary: dict, extra_html: str = ""):
    _fig_workmap(out, results["workmap_grid"], results["workmap_optimum"], summary["work_map"])
    _fig_stage(out, results["stage_forces"])
    _fig_rt(out, results["translation_ratios"])
    _fig_traj(out, results["trajectory_45FJ_100mm"])
    wm = summary["work_map"]
    pub = pd.DataFrame(summary["published"])
    page = f"""<!doctype html><html><head><meta charset="utf-8"><title>Burrower validation: RFT predictions</title>
<style>body{{font-family:sans-serif;max-width:1100px;margin:auto}} table{{border-collapse:collapse;font-size:13px}}
td,th{{border:1px solid #bbb;padding:2px 6px}} img{{max-width:100%}}</style></head><body>
<h1>RFT fidelity: predictions beside the published figures</h1>
<p>Kim, Treers, Huh, Stuart, Front. Robot. AI 10:1214160 (2023). The authors' raw data are not published; the
reference values below are the paper's stated points, each with its sentence.</p>
<p><b>Assumption:</b> {html.escape(summary['kinematics']['assumption'])}</p>
<h2>Work map (Fig. 11)</h2>
<p>Optimum theta_max at 60 mm: {wm['optimal_theta_max_at_60mm_deg']:.1f} deg (paper: about {wm['paper_optimal_theta_max_at_60mm_deg']:.0f} deg).
theta_max 60 beats 45 above {wm['stroke_where_60_beats_45_mm']:.1f} mm (paper: about {wm['paper_stroke_where_60_beats_45_mm']:g} mm).</p>
<img src="workmap.png">
<h2>Stage forces and kinematics (Fig. 10)</h2><img src="stage_forces.png">
{_table(results['designs'])}
<h2>Free locomotion: translation ratio (Fig. 12, Sec. 4.3)</h2><img src="translation_ratio.png">
{_table(results['translation_ratios'])}
<h3>Which mobilisation length reproduces the published R_T</h3>{_table(results['mobilisation_calibration'])}
<h2>The 8-cycle run</h2><img src="trajectory.png">
{extra_html}
<h2>Published points used</h2>{_table(pub)}
</body></html>"""
    (out / "index.html").write_text(page)
