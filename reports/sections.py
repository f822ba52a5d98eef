"""The report's sections: one per scene (its figure, tables and checks), the RFT predictions, and the archive
sections (the DEM reference set, the DEM check of the calibrated law, the archived coupled runs)."""
from __future__ import annotations

import html
import json
from pathlib import Path

import pandas as pd

from rft_model import prediction
from validation.analysis.compare import REVERSAL_WINDOW_MM
from validation.records import hybrid_archive
from validation.spec import plans

from . import backslip, cost_report, dem_reference
from .cells import (
    FIDELITY_NAMES,
    KIND_LABEL,
    STATUS_TEXT,
    cell,
    duration,
    img,
    num,
    plural,
    table,
    text_cell,
)
from .tables import (
    hybrid_tables,
    lab_table,
    per_leg_table,
    published_table,
    reversal_table,
)


def _rft_section(folder: Path, m: dict) -> str:
    wm = m["work_map"]
    t = {k: pd.read_csv(folder / f"{k}.csv") for k in ("translation_ratios", "mobilisation_calibration", "designs")}
    rt = t["translation_ratios"]
    rows = []
    for (dname, stroke), g in rt.groupby(["design", "stroke_mm"], sort=False):
        cells = [text_cell(dname), cell(stroke, 3, "mm")]
        for dm in sorted(rt.mobilisation_mm.unique()):
            v = g[g.mobilisation_mm == dm].translation_ratio
            cells.append(cell(100 * float(v.iloc[0]) if len(v) else None, 3, "%", "not run"))
        paper = g.paper_translation_ratio.dropna()
        cells.append(cell(100 * float(paper.iloc[0]) if len(paper) else None, 3, "%", "the paper reports 45-FJ only"))
        rows.append("<tr>" + "".join(cells) + "</tr>")
    dms = sorted(rt.mobilisation_mm.unique())
    rt_table = table(["design", "stroke"] + [("d_m = 0 (off)" if dm == 0 else f"d_m = {dm:g} mm") for dm in dms] + ["robot (Sec. 4.3)"], rows)
    cal_rows = ["<tr>" + cell(r.stroke_mm, 3, "mm") + cell(100 * r.paper_translation_ratio, 3, "%")
                + cell(r.mobilisation_mm_reproducing_it, 3, "mm", "no d_m in 5-50 mm reproduces it") + "</tr>"
                for r in t["mobilisation_calibration"].itertuples()]
    kin_rows = ["<tr>" + text_cell(r.design) + cell(r.theta_min_deg, 3, "deg") + cell(r.theta_max_deg, 3, "deg")
                + cell(r.opening_distance_mm, 3, "mm") + cell(r.closing_distance_mm, 3, "mm")
                + text_cell("published" if r.distances_published else "scaled (assumption)")
                + cell(r.RF2_open_pair_N, 3, "N") + cell(r.RF4_closed_pair_N, 3, "N") + cell(r.F_c_foot_N, 3, "N") + "</tr>"
                for r in t["designs"].itertuples()]
    return (f"<p>Optimum theta_max at a 60 mm stroke: <b>{html.escape(num(wm['optimal_theta_max_at_60mm_deg'], 3, 'deg'))}</b> "
            f"(the paper's RFT: about {html.escape(num(wm['paper_optimal_theta_max_at_60mm_deg'], 3, 'deg'))}); theta_max 60 beats 45 "
            f"above <b>{html.escape(num(wm['stroke_where_60_beats_45_mm'], 3, 'mm'))}</b> (the paper: about "
            f"{html.escape(num(wm['paper_stroke_where_60_beats_45_mm'], 3, 'mm'))}).</p>"
            f"<p><b>Assumption:</b> {html.escape(m['kinematics']['assumption'])}</p>"
            + img(folder / "workmap.png", "Net work of one foot per cycle (cf. the paper's Fig. 11)")
            + img(folder / "stage_forces.png", "Kinematics and stage forces of 45-FJ (cf. Fig. 10)")
            + "<h4>Designs: kinematics and stage forces</h4>" + table(
                ["design", "theta_min", "theta_max", "opening distance", "closing distance", "distances", "RF_2 open pair",
                 "RF_4 closed pair", "F_c one foot"], kin_rows)
            + img(folder / "translation_ratio.png", "Translation ratio R_T of the quasi-static burrower (cf. Fig. 12)")
            + "<h4>R_T of the quasi-static burrower</h4>" + rt_table
            + "<h4>The mobilisation length that reproduces each published R_T</h4>"
            + table(["stroke", "robot's R_T", "d_m reproducing it"], cal_rows)
            + _effects_table(folder)
            + _prediction_section(m)
            + _seed_section(m)
            + backslip.section(m)
            + _fit_section(m)
            + img(folder / "trajectory.png", "The paper's 8-cycle run in the RFT burrower (cf. Fig. 13 A)"))


def _prediction_section(m: dict) -> str:
    """The prediction table, as the scene's metrics hold it (rft_model.prediction made
    it; the README shows the same cells)."""
    block = m.get("prediction_table")
    if not block:
        return ""
    pred = prediction.from_metrics(block)
    head, rows = prediction.grid(pred)
    ohead, orows = prediction.ordering_grid(pred)
    tr = lambda r: "<tr>" + "".join(text_cell(c) for c in r) + "</tr>"
    return ("<h4>The prediction table: R_T from every force law beside the paper</h4>"
            f"<p>{html.escape(prediction.intro(pred))}</p>" + table(head, [tr(r) for r in rows])
            + f"<p>{html.escape(prediction.ORDERING_INTRO)}</p>" + table(ohead, [tr(r) for r in orows]))


def _seed_section(m: dict) -> str:
    """The calibrated law's R_T per seed at the paper's strokes: each seed, mean, sd, u_num, u_val (the gate's)."""
    dists = (m.get("prediction_table") or {}).get("seed_distributions") or {}
    rows = []
    for law, by_row in dists.items():
        for row, d in by_row.items():
            if not d.get("reference"):
                continue
            rows.append("<tr>" + text_cell(law) + text_cell(row)
                        + text_cell(", ".join(f"{s}: {v:.1f}" for s, v in zip(d["seeds"], d["per_seed_pct"])))
                        + cell(d["mean_pct"], 3) + cell(d["sd_pct"], 3) + cell(d["u_num_pct"], 2)
                        + cell(d["u_val_pct"], 2) + cell(d["D_pct"], 3) + cell(d["E_mean_pct"], 3)
                        + text_cell("SEED SPLIT" if d["seed_split"] else f"{d['seeds_within_u_val']} of {d['n']} within u_val")
                        + "</tr>")
    if not rows:
        return ""
    return ("<h4>The calibrated law's R_T per seed (points of R_T)</h4><p>Each seed's own calibration run through the "
            "burrower; mean, sd, u_num = sd / sqrt(n), u_val = sqrt(u_num^2 + u_input^2 + u_D^2) (ASME V&amp;V 20, "
            "u_input 0); a seed split is two clusters of seeds both farther than u_val from the robot's R_T.</p>"
            + table(["law", "row", "R_T per seed", "mean", "sd", "u_num", "u_val", "robot", "E of the mean", "seeds"], rows))


def _fit_section(m: dict) -> str:
    """What the calibration's fit can say: parameters on a bound (no u quoted), how many levels set them."""
    fit = m.get("calibration_fit") or {}
    if not fit.get("parameters"):
        return f"<p>{html.escape(fit.get('note', ''))}</p>" if fit.get("note") else ""
    rows = ["<tr>" + text_cell(k) + cell(v["value"], 4) + (cell(v["u"], 2) if v["u_quoted"] else
                                                          text_cell("not quoted: on a bound"))
            + text_cell("" if v["bound"] is None else f"{v['bound']:g} ({'pooled' if v['on_bound'] else ''}"
                        f"{', ' if v['on_bound'] and v['seeds_on_bound'] else ''}"
                        f"{str(v['seeds_on_bound']) + ' seeds' if v['seeds_on_bound'] else ''})") + "</tr>"
            for k, v in fit["parameters"].items()]
    sides = ["<tr>" + text_cell(s) + cell(v["mobilisation_parameters"], 2) + cell(v["mobilisation_levels"], 2)
             + text_cell(v["mobilisation_determination"])
             + text_cell(", ".join(f"{seed}: {r['levels']} ({r['determination']})" for seed, r in v["per_seed"].items()))
             + "</tr>" for s, v in fit["sides"].items()]
    notes = "".join(f"<li>{html.escape(n)}</li>" for n in fit.get("notes", []))
    return ("<h4>The calibration's fit: bounds and determination</h4>"
            + (f"<ul>{notes}</ul>" if notes else "")
            + table(["parameter (SI)", "pooled value", "u (seeds)", "bound it sits on"], rows)
            + table(["side", "mobilisation parameters", "travel levels (pooled)", "pooled fit", "per seed"], sides))


def _effects_table(folder: Path) -> str:
    """R_T of 45-FJ with the optional effects (compliance band, the paper's window from rest) and the
    DEM-calibrated law, as validation.studies.rft_predictions.effects_table wrote it."""
    path = folder / "effects_45FJ.csv"
    if not path.exists():
        return ""
    rows = []
    for r in pd.read_csv(path, keep_default_na=True).itertuples():
        note = r.note if isinstance(r.note, str) else ""
        law = r.law + ("" if r.law != "paper" else (" rigid-plastic" if r.mobilisation_mm == 0 else f", d_m = {r.mobilisation_mm:g} mm"))
        rows.append("<tr>" + text_cell(law) + cell(r.stroke_mm, 3, "mm")
                    + cell(r.compliance_n_per_m, 5, "N/m", "rigid") + cell(100 * r.translation_ratio, 3, "%", note or "not computed")
                    + cell(100 * r.translation_ratio_paper_window, 3, "%", note or "not computed")
                    + cell(100 * r.translation_ratio_u, 2, "%", note or "no seeds")
                    + cell(100 * r.paper_translation_ratio, 3, "%") + "</tr>")
    return ("<h4>R_T of 45-FJ with the optional effects: series compliance (a stated band, the paper "
            "gives no stiffness), the paper's cycle window from rest, the DEM-calibrated law</h4>"
            + table(["law", "stroke", "compliance per pair", "R_T periodic", "R_T cycles 1-8 from rest",
                      "u (seeds)", "robot (Sec. 4.3)"], rows))


def reused_lines(e: dict) -> list[str]:
    """Where each reused result of the scene comes from: its date, commit and engine, as its record holds them
    (``run --fresh`` makes a cached DEM run again; an archive is rerun by its own command)."""
    out = []
    for fid, r in (e.get("reused") or {}).items():
        out.append(f"<p class=\"meta cached\">{html.escape(FIDELITY_NAMES.get(fid, fid))} reused, not run now: made "
                   f"{html.escape(r.get('date') or 'at a date not recorded')}, commit "
                   f"{html.escape(r.get('commit') or 'not recorded')}, engine "
                   f"{html.escape(r.get('engine') or 'not recorded')}"
                   + (f" ({html.escape(plural(r['runs'], 'archived run'))})" if r.get("runs") else "") + "</p>")
    return out


def scene_section(root: Path, name: str, e: dict) -> str:
    folder = root / "scenes" / name
    status = e["status"]
    cached = (" &middot; <span class=\"cached\">reused: " + html.escape(", ".join(e.get("cached_fidelities", [])))
              + " (this run's wall time is the read; the original run's: "
              + html.escape(", ".join(f"{f} {duration(v)}" for f, v in (e.get("cached_run_wall_s") or {}).items()))
              + ")</span>") if e.get("cached") else ""
    out = [f"<section id=\"scene-{html.escape(name)}\" class=\"scene\"><h3>{html.escape(name)} "
           f"<span class=\"badge {status}\">{STATUS_TEXT.get(status, status)}</span></h3>",
           f"<p>{html.escape(e.get('description', ''))}</p>",
           f"<p class=\"meta\">fidelities: {html.escape(', '.join(FIDELITY_NAMES.get(f, f) for f in e['fidelities']))} &middot; "
           f"wall time {html.escape(num(e.get('wall_s'), 3, 's'))}{cached} &middot; effects simulated: "
           f"{html.escape(', '.join(e.get('effects_simulated', [])) or 'none')}</p>"]
    out += reused_lines(e)
    if status == "error":
        out.append(f"<p class=\"fail\">The simulation failed: {html.escape(e.get('error', ''))}"
                   + (f" (log kept in the output folder: <code>{html.escape(e['log'])}</code>)" if e.get("log") else "") + "</p>")
        return "".join(out) + "</section>"
    m = e["metrics"]
    for w in m.get("warnings", []):
        out.append(f"<p class=\"warning\">&#9888; {html.escape(w)}</p>")
    if e["kind"] == "rft-predictions":
        out.append(_rft_section(folder, m))
    elif e["kind"] == "dem-reference":
        out.append("<p>The archived runs and their facts are in the DEM reference set's section below "
                   "(<a href=\"#dem-reference\">DEM reference set</a>).</p>")
    elif e["kind"] == "cost":
        out.append(cost_report.section(folder, m, img))
    else:
        out.append(img(folder / "figure.png", f"{name}: every fidelity and every reference"))
    if e["kind"] == "hybrid-burrow":
        out.append(hybrid_tables(m))
    c = m.get("comparison") or {}
    if e["kind"] == "foot-drag" and c.get("per_leg"):
        out.append("<h4>E = S - D per leg (S RFT, D DEM)</h4>" + per_leg_table(c))
    if c.get("reversal"):
        out.append("<h4>The loading reversal</h4>" + reversal_table(c["reversal"], m.get("stroke_mm")))
    if e["kind"] == "burrow" and "worst" in c:
        rows = [f"<tr><td><code>{html.escape(k)}</code></td>" + cell(v, 2) + "</tr>"
                for k, v in sorted((c.get("max_rel_error") or {}).items())]
        out.append(f"<h4>FMU against rft_model (its reference): worst relative error {html.escape(num(c['worst'], 2))}</h4>"
                   + table(["output", "max |FMU - rft_model| / max |rft_model|"], rows))
    pp = m.get("published_points") or {}
    if pp:
        out.append("<h4>Against the paper's published points (E = S - D, u_D the point's tolerance)</h4>"
                   + published_table(pp, [f for f in e["fidelities"]]))
    checks = m.get("published_checks") or {}
    if checks:
        rows = [f"<tr class=\"{'pass' if c['holds'] else 'fail' if c['holds'] is False else ''}\"><td>{html.escape(c['quantity'])}</td>"
                f"<td>{html.escape(c['form'])}, {html.escape(KIND_LABEL.get(c['kind'], c['kind']))}</td>"
                f"<td><b>{'holds' if c['holds'] else 'does not hold' if c['holds'] is False else 'not evaluated'}</b></td>"
                f"<td>{html.escape(c['observed'])}</td><td><q>{html.escape(c['sentence'])}</q> (Sec. {html.escape(c['section'])})</td></tr>"
                for c in checks.values()]
        out.append("<h4>Orderings and shapes the paper states, as checks</h4>"
                   + table(["check", "form", "here", "observed", "the paper's sentence"], rows))
    labs = m.get("lab_references") or {}
    if labs:
        out.append("<h4>Against the lab data sets the scene names</h4>" + lab_table(labs))
    return "".join(out) + "</section>"


def hybrid_archive_section() -> str:
    """The archived heavy coupled-burrower runs (validation/reference-data/hybrid/runs), read, not rerun."""
    runs = hybrid_archive.load()
    if not runs:
        return ""
    rows = []
    for r in runs:
        m, prov = r["metrics"], r["provenance"]
        b = m.get("beside") or {}
        slips = m.get("slip_at_reversals")
        rows.append(f"<tr class=\"{'fail' if r['freshness'] == 'stale' else ''}\"><td>{html.escape(r['scene'])}</td>"
                    f"<td>{html.escape(r['freshness'])}</td>" + cell(m.get("translation_ratio"), 3)
                    + cell(b.get("rft_dynamic_translation_ratio"), 3) + cell(b.get("rft_quasi_static_translation_ratio"), 3)
                    + cell(b.get("paper_translation_ratio"), 3) + cell(prov.get("wall_s"), 4, "s")
                    + f"<td>{html.escape(', '.join(num(x['slip_mm'], 3) for x in slips)) + ' mm' if slips else ''}</td>"
                    f"<td><code>{html.escape(str(prov.get('commit', ''))[:10])}</code></td></tr>")
    return ("<section id=\"hybrid-archive\" class=\"scene\"><h2>Coupled burrower: archived heavy runs</h2>"
            "<p>Run by <code>make hybrid-heavy</code>, archived in validation/reference-data/hybrid/runs (read, not "
            "rerun here; stale when the scene or the code that shapes it changed since).</p>"
            + table(["scene", "archive", "R_T coupled", "R_T RFT-only (same FMU)", "R_T rft_model quasi-static",
                      "R_T paper", "wall time", "slip of the anchoring pair, each half-stroke", "commit"], rows) + "</section>")


DEM_CHECK_ALT = ("DEM check: force and angle histories of every seed against the calibrated and the paper law on "
                 "the same legs")


def dem_reference_folder(root: Path, summary: dict) -> Path | None:
    """The folder of the run's dem-reference scene, which holds what the archive sections show, or None."""
    for name, e in summary["scenes"].items():
        if e["kind"] == "dem-reference" and e["status"] != "error":
            return Path(root) / "scenes" / name
    return None


def dem_check_section(folder: Path) -> str:
    """The DEM check of the calibrated law as the dem-reference scene wrote it (folder/dem_check.json, from
    validation.studies.dem_check.result) with its figure; "not run yet" until its runs are archived."""
    path = folder / "dem_check.json"
    if not path.exists():
        return ""
    data = json.loads(path.read_text())
    res = data["analysis"]
    head = "<section id=\"dem-check\" class=\"scene\"><h3>DEM check of the calibrated law</h3>"
    about = (f"<p>One DEM foot pair driven through the legs the DEM-calibrated model predicts for the "
             f"{plans.CHECK_PAIR} pair of {plans.CHECK_DESIGN} at a {plans.CHECK_STROKE_MM:g} mm stroke over "
             f"{plans.CHECK_CYCLES} cycles; E = S - D of the resistance and the angle, S the law (calibrated or "
             f"the paper's) on the same legs from rest, D the DEM, in each window of "
             f"{REVERSAL_WINDOW_MM:g} mm after a reversal (clipped to the leg; the leg length is the "
             f"DEM's, first seed). Both laws move the foot by the paper's kinematics theta(x), so their angle E is "
             f"the same.</p>")
    if res["status"] != "done":
        return head + about + f"<p><b>Not run yet</b>: {html.escape(res['note'])}.</p></section>"
    rows = []
    for law, legs_ in res["legs"].items():
        for r in legs_:
            f, th = r["force_N"], r["theta_deg"]
            rows.append("<tr>" + text_cell(law) + text_cell(f"{r['leg']} ({r['kind']}, {r['mode']})")
                        + f"<td class=\"n\">{r['leg_mm']:.1f} mm</td><td class=\"n\">{r['window_mm']:.1f} mm</td>"
                        + cell(f["E_at_reversal"]["mean"], 3, "N")
                        + cell(f["mean_E_in_window"]["mean"], 3, "N") + cell(f["mean_E_in_window"]["sd"], 2, "N", "one seed")
                        + cell(th["mean_E_in_window"]["mean"], 3, "deg")
                        + cell(th["mean_E_in_window"]["sd"], 2, "deg", "one seed") + "</tr>")
    legs = ", ".join(f"{x * 1e3:.1f}" for x in res["motion"]["legs_m"])
    closer = ("<p>Mean |E| of the force over the reversal windows (legs 1 on): "
              + "; ".join(f"{html.escape(law)} {html.escape(num(v, 3, 'N'))}" for law, v in data["mean_abs_force_E_N"].items())
              + ".</p>")
    sens_rows = ["<tr>" + text_cell(r["kinematics"]) + cell(r["theta_min_deg"], 3, "deg")
                 + cell(r["opening_distance_mm"], 3, "mm") + cell(r["closing_distance_mm"], 3, "mm")
                 + cell(r["stroke_mm"], 3, "mm") + cell(100 * r["translation_ratio"], 3, "%")
                 + cell(None if r["translation_ratio_u"] is None else 100 * r["translation_ratio_u"], 2, "%", "one seed")
                 + "</tr>" for r in data["kinematics_sensitivity"]]
    closer += ("<p>R_T of 45-FJ with the calibrated law on the experiment's kinematics (the prediction table's) and "
               "on the DEM reference's own (the foot the calibration's forces were measured on):</p>"
               + table(["kinematics", "theta_min", "opening distance", "closing distance", "stroke", "R_T (periodic)",
                        "u over seeds"], sens_rows))
    return (head + about + f"<p>Case {html.escape(res['case'])}: legs {html.escape(legs)} mm from "
            f"{html.escape(num(res['motion']['theta_start_deg'], 3, 'deg'))}; seeds "
            f"{len(res['seeds'])} of {res['seeds_planned']}; calibration {html.escape(str(res['calibration_archive_digest']))}.</p>"
            + table(["law", "leg", "leg length", "window", "E force at the reversal", "mean E force in window",
                     "sd over seeds", "mean E angle in window", "sd over seeds"], rows) + closer
            + img(folder / "dem_check.png", DEM_CHECK_ALT) + "</section>")


def claims_section(folder: Path) -> str:
    """The claims the archive does not support, each with its corrected sentence, as the dem-reference scene
    wrote them (folder/claims.json, validation.studies.claims; the README's block "claims" is the same)."""
    path = folder / "claims.json"
    if not path.exists():
        return ""
    rows = ["<tr><td><s>" + html.escape(claim) + "</s></td><td>" + html.escape(text) + "</td></tr>"
            for claim, text in json.loads(path.read_text())["sentences"]]
    return ("<section id=\"claims\" class=\"scene\"><h3>Claims held to the archive</h3><p>Claims this project made "
            "that its evidence does not support, each with its correction; every figure is generated "
            "from the archive when the run reads it.</p>" + table(["the claim as it stood", "what the archive says"], rows)
            + "</section>")


def dem_reference_section(folder: Path) -> str:
    """The archived DEM reference set as the dem-reference scene summarised it (folder/
    dem_reference_summary.json, every reference pour's theta(x) in dem_reference_theta.json, every run's top
    views in dem_reference_views.json), when it holds cases."""
    path = folder / "dem_reference_summary.json"
    if not path.exists():
        return ""
    summary = json.loads(path.read_text())
    if not summary.get("cases"):
        return ""
    theta = json.loads((folder / "dem_reference_theta.json").read_text())
    views_path = folder / "dem_reference_views.json"          # absent in a scene folder written before the views
    views = json.loads(views_path.read_text()) if views_path.exists() else None
    return ("<section id=\"dem-reference\" class=\"scene\">" + dem_reference.section(summary, theta, views)
            + "</section>")
