"""Figures and the HTML section of the cross-fidelity scenes; plots what validation.pipeline computed."""
from __future__ import annotations

import html
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

STYLE = {"rft": dict(color="C0", ls="--", label="RFT"), "dem": dict(color="C3", ls="-", label="DEM (LIGGGHTS)"),
         "fmu": dict(color="C2", ls=":", lw=2.5, label="FMU (fmpy co-simulation)")}


def _fig_drag(folder: Path, dfs: dict, summary: dict):
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4))
    for fid, df in dfs.items():
        a.plot(df.displacement_mm, df.theta_deg, **STYLE[fid])
        b.plot(df.displacement_mm, df.resistance_N, **STYLE[fid])
    rev = summary.get("comparison", {}).get("reversal")
    if rev is not None:
        for ax in (a, b):
            ax.axvline(summary["stroke_mm"], color="k", lw=0.8)
        b.axvspan(summary["stroke_mm"], summary["stroke_mm"] + rev["window"], color="0.9", label="reversal window")
    a.set_ylabel("foot angle theta, deg"); b.set_ylabel("resistance of the pair + intruder, N")
    for ax in (a, b):
        ax.set_xlabel("displacement travelled, mm"); ax.grid(alpha=0.3); ax.legend(fontsize=8)
    fig.suptitle(summary["scene"]); fig.tight_layout(); fig.savefig(folder / "figure.png", dpi=100); plt.close(fig)


def _fig_burrow(folder: Path, dfs: dict, summary: dict):
    fig, (a, b) = plt.subplots(2, 1, figsize=(10, 5.5), sharex=True)
    for fid, df in dfs.items():
        a.plot(df.time_s, df.x_body_mm, **STYLE[fid])
        b.plot(df.time_s, df.theta_front_deg, **STYLE[fid])
    a.set_ylabel("body position, mm"); b.set_ylabel("front foot angle, deg"); b.set_xlabel("time, s")
    for ax in (a, b):
        ax.grid(alpha=0.3); ax.legend(fontsize=8)
    fig.suptitle(summary["scene"]); fig.tight_layout(); fig.savefig(folder / "figure.png", dpi=100); plt.close(fig)


RFT_TABLES = ("workmap_grid", "workmap_optimum", "stage_forces", "translation_ratios", "mobilisation_calibration",
              "trajectory_45FJ_100mm", "designs")


def write_figures(root: Path, summary: dict):
    """The figures of every scene that ran (from its CSVs): scenes/<name>/figure.png, and the RFT
    predictions' own page scenes/<name>/index.html."""
    from .rft_report import write_report
    for name, e in summary["scenes"].items():
        folder = root / "scenes" / name
        if e["status"] == "error":
            continue
        m = e["metrics"]
        if e["kind"] == "rft-predictions":
            results = {t: pd.read_csv(folder / f"{t}.csv") for t in RFT_TABLES}
            write_report(folder, results, m)
            continue
        dfs = {f: pd.read_csv(folder / f"{f}.csv") for f in e["fidelities"]}
        (_fig_drag if e["kind"] == "foot-drag" else _fig_burrow)(folder, dfs, m)


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, list):
        return "[" + ", ".join(_fmt(x) for x in v) + "]"
    return html.escape(str(v))


def _trend_cell(points: list[dict]) -> str:
    vals = [p["value"] for p in points]
    if len(vals) < 2:
        return f"{len(vals)} run"
    lo, hi = min(vals), max(vals)
    blocks = "\u2581\u2582\u2583\u2584\u2585\u2586\u2587\u2588"
    bars = "".join(blocks[min(7, int(7 * (v - lo) / (hi - lo)))] if hi > lo else blocks[0] for v in vals)
    return f"{bars} ({len(vals)} runs, {lo:.4g}..{hi:.4g})"


def write_index(root: Path, summary: dict):
    """index.html: the verdict of every scene and gate, drift and trend against history, then each
    scene's figure and numbers (everything read from summary.json and the scene folders)."""
    hist = summary.get("history", {})
    rows = []
    for name, e in summary["scenes"].items():
        cached = (" (reused from the cache: " + ", ".join(f"{f}, whose run took {_fmt(w)} s" for f, w in
                                                        e.get("cached_run_wall_s", {}).items()) + ")"
                  if e.get("cached") else "")
        rows.append(f"<tr class=\"{e['status']}\"><td>{html.escape(name)}</td><td>{e['status']}</td>"
                    f"<td>{html.escape(', '.join(e['fidelities']))}</td><td>{_fmt(e.get('wall_s'))} s{cached}</td>"
                    f"<td>{html.escape(', '.join(e.get('effects_simulated', [])) or '-')}</td>"
                    f"<td>{html.escape(e.get('error', ''))}"
                    + (f" (<a href=\"{html.escape(e['log'])}\">log</a>)" if e.get("log") else "") + "</td></tr>")
    gates = []
    for name, e in summary["scenes"].items():
        for g in e["gates"]:
            gates.append(f"<tr class=\"{g['verdict']}\"><td>{html.escape(name)}</td><td>{html.escape(g['metric'])}</td>"
                         f"<td>{html.escape(g['op'])} {_fmt(g['value'])}</td><td>{_fmt(g['observed'])}</td>"
                         f"<td><b>{g['verdict']}</b></td><td>{html.escape(g.get('reference', ''))}</td>"
                         f"<td>{html.escape(g['why'])}" + (f"<br><i>known: {html.escape(g['known_failure'])}</i>"
                                                           if g.get("known_failure") else "") + "</td></tr>")
    drift = []
    for name, items in hist.get("drift", {}).items():
        for r in items:
            pts = hist.get("trend", {}).get(name, {}).get(r["figure"], [])
            drift.append(f"<tr class=\"{'fail' if r['regressed'] else 'pass'}\"><td>{html.escape(name)}</td>"
                         f"<td>{html.escape(r['figure'])}</td><td>{_fmt(r['now'])}</td><td>{_fmt(r['baseline'])} "
                         f"({r['runs']} runs)</td><td>{r['change']:+.3g}</td><td>{_fmt(r['tolerance'])}</td>"
                         f"<td>{'REGRESSED' if r['regressed'] else 'ok'}</td><td>{_trend_cell(pts)}</td></tr>")
    sections = []
    for name, e in summary["scenes"].items():
        folder = f"scenes/{html.escape(name)}"
        body = f"<h3>{html.escape(name)}</h3><p>{html.escape(e.get('description', ''))}</p>"
        if e["kind"] == "rft-predictions" and e["status"] != "error":
            body += f"<p><a href=\"{folder}/index.html\">The RFT predictions beside the published figures</a></p>"
        elif e["status"] != "error":
            body += (f"<img src=\"{folder}/figure.png\"><pre>"
                     f"{html.escape(json.dumps(e['metrics'].get('comparison', {}), indent=1))}</pre>")
        sections.append(body)
    page = f"""<!doctype html><html><head><meta charset="utf-8"><title>Burrower validation: {html.escape(summary['suite'])}</title>
<style>body{{font-family:sans-serif;max-width:1200px;margin:auto}} table{{border-collapse:collapse;font-size:13px}}
td,th{{border:1px solid #bbb;padding:2px 6px}} img{{max-width:100%}} .fail,.error,.unexpected-pass{{background:#fdd}}
.known-fail{{background:#ffd}} .pass{{background:#dfd}}</style></head><body>
<h1>Burrower validation: {html.escape(summary['suite'])}, exit status {summary['exit_status']}</h1>
<p>Kim, Treers, Huh, Stuart, Front. Robot. AI 10:1214160 (2023). Started {html.escape(summary['started_utc'])};
{_fmt(summary.get('wall_s'))} s; history run {hist.get('run_id')} in {html.escape(str(hist.get('db')))}
(commit {html.escape(str(hist.get('provenance', {}).get('commit')))}{' dirty' if hist.get('provenance', {}).get('dirty') else ''}).</p>
<h2>Scenes</h2><table><tr><th>scene</th><th>status</th><th>fidelities</th><th>wall time</th><th>effects</th><th>error</th></tr>
{''.join(rows)}</table>
<h2>Gates</h2><table><tr><th>scene</th><th>metric</th><th>gate</th><th>observed</th><th>verdict</th><th>reference</th><th>why</th></tr>
{''.join(gates)}</table>
<h2>History: drift against recent runs of the same scene, and the trend over the last 20</h2>
{'<table><tr><th>scene</th><th>figure</th><th>now</th><th>baseline (median)</th><th>change</th><th>tolerance</th><th></th><th>trend</th></tr>' + ''.join(drift) + '</table>' if drift else '<p>No earlier run of these scenes in history.</p>'}
<h2>Scenes across the fidelities</h2>
<p>E = S - D (ASME V&amp;V 20): S the lower fidelity, D the higher (DEM for foot drags, rft_model for the FMU).</p>
{''.join(sections)}
</body></html>"""
    (root / "index.html").write_text(page)
