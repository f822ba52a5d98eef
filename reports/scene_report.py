"""The validation report's page: one self-contained index.html from summary.json and the scene folders:
verdicts and gates first, then provenance, each key figure's trend, every scene's section and the published
points with their sentences.  Figures are embedded as data URIs, so the page needs nothing outside itself;
it lays out what the job wrote and computes nothing."""
from __future__ import annotations

import html
from pathlib import Path

from . import matrix as matrix_report
from .cells import EXIT_TEXT, KIND_LABEL, STATUS_TEXT, cell, count, num, plural, table
from .sections import (
    claims_section,
    dem_check_section,
    dem_reference_folder,
    dem_reference_section,
    hybrid_archive_section,
    scene_section,
)
from .tables import gate_rows, trend_svg

CSS = """body{font-family:system-ui,sans-serif;max-width:1250px;margin:auto;padding:0 1em;color:#222}
table{border-collapse:collapse;font-size:13px;margin:.4em 0 1em} td,th{border:1px solid #bbb;padding:3px 6px;vertical-align:top}
th{background:#eee} td.n{text-align:right;white-space:nowrap} td.empty{color:#777} img{max-width:100%}
figure{margin:.5em 0} figcaption{font-size:12px;color:#555}
.pass{background:#e3f6e3} .fail,.error,.unexpected-pass{background:#fbdada} .known-fail{background:#fff4c8}
.badge{font-size:13px;padding:2px 8px;border-radius:8px;vertical-align:middle} .warning{background:#fff0d0;padding:4px 8px}
.meta{color:#555;font-size:13px} .cached{color:#a50} section.scene{border-top:2px solid #ccc;margin-top:1.5em}
q{font-style:italic} code{font-size:12px;word-break:break-all}
table.gates{table-layout:fixed;width:100%} table.gates td{overflow-wrap:anywhere} table.gates th:nth-child(1){width:11%} table.gates th:nth-child(2){width:21%}
table.gates th:nth-child(3){width:7%} table.gates th:nth-child(4){width:7%} table.gates th:nth-child(5){width:7%}
table.gates th:nth-child(6){width:17%} .status{border:1px solid #bbb;padding:6px 10px}
details summary{cursor:pointer}"""
CSS = CSS + "\n" + matrix_report.CSS


def write_index(root: Path, summary: dict):
    """index.html, one self-contained page (figures embedded), read from summary.json and the folders."""
    hist = summary.get("history") or {}
    prov = hist.get("provenance") or {}
    refs = {r["id"]: r for r in summary.get("published_references", [])}
    scenes = summary["scenes"]
    counts = {}
    for e in scenes.values():
        counts[e["status"]] = counts.get(e["status"], 0) + 1
    verdict_rows = []
    for name, e in scenes.items():
        g = e.get("gates", [])
        tally = ", ".join(count(sum(1 for x in g if x['verdict'] == v), v) for v in
                          ("pass", "known-fail", "fail", "unexpected-pass", "error") if any(x["verdict"] == v for x in g)) or "no gates"
        cached = " (cached)" if e.get("cached") else ""
        verdict_rows.append(f"<tr class=\"{e['status']}\"><td><a href=\"#scene-{html.escape(name)}\">{html.escape(name)}</a></td>"
                            f"<td><b>{STATUS_TEXT.get(e['status'], e['status'])}</b></td><td>{html.escape(tally)}</td>"
                            f"<td>{html.escape(', '.join(e['fidelities']))}</td>" + cell(e.get("wall_s"), 3, "s")
                            + f"<td>{html.escape(cached.strip() or 'fresh')}</td><td>{html.escape(e.get('error', ''))}</td></tr>")
    gate_table = [r for name, e in scenes.items() for r in gate_rows(
        name, [g for g in e.get("gates", []) if g.get("kind", "validation") != "sanity"], refs)]
    sanity_table = [r for name, e in scenes.items() for r in gate_rows(
        name, [g for g in e.get("gates", []) if g.get("kind") == "sanity"], refs)]
    versions = prov.get("versions") or {}
    tokens = prov.get("fmu_tokens") or {}
    prov_rows = [f"<tr><td>commit</td><td>{html.escape(str(prov.get('commit') or 'unknown'))}"
                 f"{' (dirty: uncommitted changes)' if prov.get('dirty') else ' (clean)' if prov.get('dirty') is False else ''}</td></tr>",
                 f"<tr><td>started (UTC)</td><td>{html.escape(str(summary.get('started_utc', '')))}</td></tr>",
                 f"<tr><td>machine</td><td>{html.escape(str(prov.get('machine') or 'unknown'))}</td></tr>"]
    for k in ("liggghts", "fmpy", "numpy", "scipy", "pandas", "python", "dask", "distributed"):
        if versions.get(k):
            prov_rows.append(f"<tr><td>{k}</td><td>{html.escape(str(versions[k]))}</td></tr>")
    for k, v in tokens.items():
        prov_rows.append(f"<tr><td>FMU instantiation token ({k})</td><td><code>{html.escape(str(v or 'no FMU built'))}</code></td></tr>")
    prov_rows.append(f"<tr><td>history</td><td>run {html.escape(str(hist.get('run_id')))} in <code>{html.escape(str(hist.get('db')))}</code></td></tr>")
    trend_rows = []
    drift = hist.get("drift") or {}
    for sname, figs in (hist.get("trend") or {}).items():
        by_fig = {r["figure"]: r for r in drift.get(sname, [])}
        for fig, pts in figs.items():
            d = by_fig.get(fig)
            now = pts[-1]["value"] if pts else None
            state = ("<b>REGRESSED</b>" if d and d.get("regressed") else
                     f"within {html.escape(num(d['tolerance'], 2))} of the median of {d['runs']} runs" if d else "no earlier run")
            trend_rows.append(f"<tr class=\"{'fail' if d and d.get('regressed') else ''}\"><td>{html.escape(sname)}</td>"
                              f"<td><code>{html.escape(fig)}</code></td>" + cell(now, 4) + f"<td>{trend_svg(pts)}</td><td>{state}</td></tr>")
    cost_rows = []
    for name, e in scenes.items():
        for fid, r in ((e.get("metrics") or {}).get("per_fidelity") or {}).items():
            if isinstance(r, dict) and r.get("wall_s") is not None:
                cost_rows.append(f"<tr><td>{html.escape(name)}</td><td>{fid}</td>" + cell(r.get("wall_s"), 3, "s")
                                 + f"<td>{'cached' if r.get('cached') else 'fresh'}</td></tr>")
    ref_rows = [f"<tr><td><code>{html.escape(r['id'])}</code></td><td>{html.escape(r['quantity'])}</td>"
                + (cell(r["value"], 4, r["unit"]) if r["value"] is not None else f"<td>{html.escape(r['form'])}</td>")
                + (("<td class=\"n\">exact</td>" if r["tolerance"] == 0 else cell(r["tolerance"], 3, r["unit"]))
                   if r["tolerance"] is not None else "<td class=\"empty\">&mdash; <small>a check, not a value</small></td>")
                + f"<td>{html.escape(r['tolerance_source'])}</td><td>{html.escape(KIND_LABEL[r['kind']])}</td>"
                f"<td>{html.escape(r['section'])}</td><td><q>{html.escape(r['sentence'])}</q></td></tr>"
                for r in refs.values()]
    exit_status = summary.get("exit_status")
    # the run's status, not the model's: plain, under the matrix, never a green banner
    head = (f"<p class=\"status\"><b>Exit status {exit_status}: "
            f"{html.escape(EXIT_TEXT.get(exit_status, ''))}.</b> "
            + ", ".join(count(n, s) for s, n in sorted(counts.items())) + " of "
            f"{plural(len(scenes), 'scene')}; {html.escape(num(summary.get('wall_s'), 3, 's'))}. This is the run's "
            "status against its gates (a known failure counts as expected), not a validation of the model: the "
            "matrix above says what is validated.</p>")
    archive = dem_reference_folder(root, summary)          # the DEM archive's sections, as its scene wrote them
    sections = ("".join(scene_section(root, n, e) for n, e in scenes.items())
                + (dem_reference_section(archive) + dem_check_section(archive) + claims_section(archive)
                   if archive else "")
                + hybrid_archive_section())
    page = f"""<!doctype html><html lang="en"><head><meta charset="utf-8">
<title>Burrower validation report: {html.escape(str(summary.get('suite', '')))}</title><style>{CSS}</style></head><body>
<h1>Burrower validation report: suite {html.escape(str(summary.get('suite', '')))}</h1>
<p>The reciprocating burrower with passive origami feet of Kim, Treers, Huh, Stuart, Front. Robot. AI 10:1214160
(2023), at each fidelity, held against the paper's published points (E = S - D, ASME V&amp;V 20; the vocabulary is
under the matrix).</p>
{matrix_report.section(summary.get("validation_matrix"))}
<p class="meta">The three fidelities (RFT, its FMU, LIGGGHTS DEM) and the coupled burrower are held against each other and
against the paper's published points and a lab's data sets. E = S - D is the comparison error of ASME V&amp;V 20 (S the simulation,
D the reference); u_D is the reference's uncertainty (a published point's tolerance: the paper's, or a stated
reading tolerance); u_num is estimated only where a figure is computed per seed (the DEM-calibrated R_T: the seeds'
standard error, in u_val = sqrt(u_num^2 + u_input^2 + u_D^2)); u_input is not estimated (taken as 0).</p>
<h2 id="verdicts">Verdicts: the run's scenes against their gates</h2>
{head}
{table(["scene", "status", "gates", "fidelities", "wall time", "run", "error"], verdict_rows)}
<h2>Gates</h2>
{table(["scene", "metric", "gate", "observed", "verdict", "reference", "why"], gate_table, "gates") if gate_table else "<p>No gates.</p>"}
<h2 id="sanity">Sanity checks</h2>
<p>Bounds a working run can hardly miss (that the run is not broken), not validations: judged the same way, listed
apart so that no one reads them as agreement with a reference.</p>
{table(["scene", "metric", "check", "observed", "verdict", "reference", "why"], sanity_table, "gates") if sanity_table else "<p>No sanity checks.</p>"}
<h2>Provenance</h2>
{table(["what", "this run"], prov_rows)}
<h2>History: each key figure's trend (last runs of the same scene content)</h2>
{table(["scene", "figure", "now", "trend", "drift"], trend_rows) if trend_rows else "<p>No history recorded for these scenes.</p>"}
<h2>Cost: wall time per fidelity</h2>
<p>Each fidelity's wall time in this run (a cached run costs its cache read). Error against cost, point by
point with its Pareto front, is the <code>cost</code> suite's (<code>python -m validation run cost</code>).</p>
{table(["scene", "fidelity", "wall time", "run"], cost_rows)}
<h2>Scenes</h2>
{sections}
<h2 id="references">The paper's published points (rft_model/references.py)</h2>
<p>Every reference the comparisons use, with its tolerance, whose it is, and the sentence it comes from.</p>
{table(["id", "quantity", "value", "tolerance", "tolerance from", "kind", "Sec.", "sentence"], ref_rows)}
</body></html>"""
    tmp = root / ".index.html.tmp"
    tmp.write_text(page)
    tmp.replace(root / "index.html")
