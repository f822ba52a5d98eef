"""The report's tables of one scene (published points, E per leg, the loading reversal, lab data sets, the
coupled burrower) and of the run (gates, each figure's trend), as HTML from the metrics in summary.json."""
from __future__ import annotations

import html
import re

from . import hybrid_study
from .cells import KIND_LABEL, STATUS_TEXT, cell, num, ref_label, table, text_cell


def hybrid_tables(m: dict) -> str:
    bes = m.get("beside") or {}
    rows = [f"<tr><td>{html.escape(k)}</td>{cell(v, 4)}</tr>" for k, v in (
        ("coupled (DEM front, RFT rear)", m.get("translation_ratio")),
        ("RFT only, same FMU (dynamic mode, same step)", bes.get("rft_dynamic_translation_ratio")),
        ("RFT only, quasi-static (rft_model)", bes.get("rft_quasi_static_translation_ratio")),
        ("paper (experiment, Sec. 4.3)", bes.get("paper_translation_ratio")))]
    out = "<h4>R_T of the last complete cycle</h4>" + table(["model", "R_T"], rows)
    per = m.get("translation_ratio_per_cycle") or []
    if per:
        out += "<p>R_T per cycle: " + html.escape(", ".join(num(x, 3) for x in per)) + "</p>"
    slips = m.get("slip_at_reversals") or []
    if slips:
        out += "<h4>Slip of the anchoring pair in each half-stroke</h4>" + table(
            ["half-stroke", "anchoring pair", "slip, mm"],
            [f"<tr><td>{s['half_stroke']}</td><td>{html.escape(s['anchoring_pair'])}</td>{cell(s['slip_mm'], 3)}</tr>"
             for s in slips])
    study = hybrid_study.load()
    if study is not None:
        out += hybrid_study.html_tables(study)
    c = m.get("cost") or {}
    out += (f"<p>Cost: {html.escape(num(c.get('wall_s'), 3, 's'))} wall, {c.get('exchanges', '')} communication "
            f"steps of {html.escape(num(m.get('comm_step_s'), 3, 's'))} ({html.escape(num(m.get('comm_step_over_stable'), 2))} "
            f"of the FMU's stable step), {c.get('dem_steps', '')} DEM steps of {c.get('n_spheres', '')} spheres, "
            f"{html.escape(num(c.get('liggghts_run_s'), 3, 's'))} inside LIGGGHTS.</p>")
    return out


def published_table(pp: dict, fidelities: list[str]) -> str:
    rows = []
    for rid, p in pp.items():
        cells = [text_cell(p["quantity"]), f"<td>{html.escape(ref_label(p))}<br><small>{html.escape(p['tolerance_source'])} "
                 f"tolerance: {html.escape(p['tolerance_reason'])}</small></td>"]
        for f in fidelities:
            s, e, ok = p["S"].get(f), p["E"].get(f), p["within_u_D"].get(f)
            why = ("this fidelity is not compared on it" if f not in p["S"] else
                   "not comparable (see the note)" if "not comparable" in p.get("note", "") else "not reached in this run")
            cells.append(cell(s, 4, p["unit"], why))
            cells.append(cell(e, 3, p["unit"], why) if e is None else
                         f"<td class=\"n {'pass' if ok else 'fail'}\">{html.escape(num(e, 3, p['unit']))}"
                         f"<br><small>{'within' if ok else 'outside'} u_D</small></td>")
        cells.append(f"<td><q>{html.escape(p['sentence'])}</q> (Sec. {html.escape(p['section'])})"
                     + (f"<br><small>{html.escape(p['note'])}</small>" if p.get("note") else "") + "</td>")
        rows.append("<tr>" + "".join(cells) + "</tr>")
    head = ["quantity", "D ± u_D (reference)"] + [h for f in fidelities for h in (f"S: {f}", f"E = S - D: {f}")] + ["the paper's sentence"]
    return table(head, rows)


def per_leg_table(c: dict) -> str:
    rows = []
    for leg in c.get("per_leg", []):
        for q, unit in (("theta_deg", "deg"), ("resistance_N", "N")):
            e = leg[q]
            rows.append(f"<tr><td>{leg['leg']}</td><td>{'theta' if q == 'theta_deg' else 'resistance'}</td>"
                        + cell(e.get("rms_E"), 3, unit) + cell(e.get("max_abs_E"), 3, unit) + cell(e.get("mean_E"), 3, unit)
                        + cell(e.get("rms_E_over_range"), 2, "", "the reference has no range") + "</tr>")
    return table(["leg", "quantity", "RMS E", "max |E|", "mean E", "RMS E / range of D"], rows)


def reversal_table(rev: dict, x_rev: float) -> str:
    ml = rev.get("mobilisation_length_mm") or {}
    fit = rev.get("dem_mobilisation_fit") or {}
    rows = [
        "<tr><td>E at the reversal (RFT - DEM)</td>" + cell(rev.get("E_at_reversal"), 3, "N") + "</tr>",
        f"<tr><td>mean |E| over the {num(rev.get('window'), 3)} mm after it</td>" + cell(rev.get("mean_abs_E_in_window"), 3, "N") + "</tr>",
        "<tr><td>mean |E| after that window</td>" + cell(rev.get("mean_abs_E_after_window"), 3, "N", "the leg ends inside the window") + "</tr>",
        "<tr><td>DEM resistance before / after the reversal (steady)</td><td class=\"n\">"
        f"{html.escape(num(rev.get('dem_resistance_before_reversal_N'), 3, 'N'))} / "
        f"{html.escape(num(rev.get('dem_resistance_after_reversal_N'), 3, 'N'))}"
        f" ({'the x-force changes sign' if rev.get('dem_force_sign_change') else 'no sign change'})</td></tr>"]
    for fid, v in ml.items():
        rows.append(f"<tr><td>{fid.upper()}: mobilised to 50 / 80 / 95 % after</td><td class=\"n\">"
                    + " / ".join(html.escape(num(v.get(k), 3) or "never") for k in ("50pct", "80pct", "95pct")) + " mm</td></tr>")
    rows.append("<tr><td>DEM fit of rft_model's mobilisation law, F = F_ss min(1, s/d_m)</td><td class=\"n\">"
                f"d_m {html.escape(num(fit.get('d_m_mm'), 3, 'mm') or 'not found')}, F_ss {html.escape(num(fit.get('F_ss_N'), 3, 'N'))}, "
                f"RMS residual {html.escape(num(fit.get('rms_residual_N'), 2, 'N'))}</td></tr>")
    rt = rev.get("translation_ratio_with_dem_mobilisation") or {}
    for k, v in rt.items():
        rows.append(f"<tr><td>R_T at {html.escape(k)} with the DEM's d_m (RFT burrower)</td><td class=\"n\">"
                    f"{html.escape(num(100 * v['rft_with_dem_mobilisation'], 3, '%'))} (robot: {html.escape(num(100 * v['paper_45FJ'], 3, '%'))})</td></tr>")
    return table(["at the loading reversal", "value"], rows)


def lab_table(labs: dict) -> str:
    rows = []
    for name, b in labs.items():
        unit = "deg" if b["quantity"] == "theta_deg" else ""
        for fid, m in b["per_fidelity"].items():
            if "error" in m:
                rows.append(f"<tr><td>{html.escape(name)}</td><td>{fid}</td><td colspan=\"6\" class=\"empty\">{html.escape(m['error'])}</td></tr>")
                continue
            rows.append(f"<tr><td>{html.escape(name)}{' <b>(synthetic)</b>' if b['synthetic'] else ''}</td><td>{fid}</td>"
                        f"<td>{'theta' if unit else 'F / F_c'}</td>" + cell(b["u_D"], 3, unit)
                        + cell(m.get("rms_E"), 3, unit) + cell(m.get("max_abs_E"), 3, unit)
                        + cell(m.get("E_at_reversal"), 3, unit, "not a reversal") + cell(m.get("convergence_mm"), 3, "mm", "does not converge within the leg")
                        + "</tr>")
    return table(["data set", "fidelity", "quantity", "u_D", "RMS E", "max |E|", "E at the reversal", "converged after"], rows)


#: Words a full stop follows without ending a sentence ("Fig. 12", "Eq. 2", "Sec. 4.3").
ABBREVIATIONS = ("Fig", "Figs", "Eq", "Eqs", "Sec", "cf", "e.g", "i.e", "al", "vs")


def first_sentence(text: str) -> tuple[str, str]:
    """(the first sentence, the rest) of a reason: the line a reader takes in, and what is behind it."""
    t = " ".join(text.split())
    for m in re.finditer(r"\. (?=[A-Z(])", t):
        word = re.search(r"[\w.]*$", t[: m.start()]).group(0)
        if word not in ABBREVIATIONS:
            return t[: m.start() + 1], t[m.end():]
    return t, ""


def reason_cell(g: dict) -> str:
    """A gate's reason as one line, its rest (the rest of the reason, the seeds, the known discrepancy) behind a
    <details>; a known failure's line is its discrepancy's first sentence."""
    why, known = g.get("why", ""), g.get("known_failure", "")
    line, rest = first_sentence(known or why)
    more = []
    if rest:
        more.append(html.escape(rest))
    if known:
        more.append(f"<b>the gate:</b> {html.escape(why)}")
    if g.get("seeds"):
        more.append(f"<b>the seeds:</b> {html.escape(g['seeds'])}")
    head = ("<i>known discrepancy:</i> " if known else "") + html.escape(line)
    return head + (f"<details><summary>more</summary>{'<br>'.join(more)}</details>" if more else "")


def gate_rows(name: str, gates: list, refs: dict) -> list[str]:
    rows = []
    for g in gates:
        ref = refs.get(g.get("reference", ""), None)
        refcell = ""
        if ref:
            value = "" if ref["value"] is None else (
                f": {num(ref['value'])}" + (f" ± {num(ref['tolerance'])}" if ref.get("tolerance") is not None else "")
                + f" {ref['unit']}")
            refcell = html.escape(f"{ref['quantity']}{value} ({KIND_LABEL[ref['kind']]}, Sec. {ref['section']})")
        val = g["value"]
        val_s = f"[{num(val[0])}, {num(val[1])}]" if isinstance(val, list) else num(val)
        obs = num(g.get("observed"), 4) or "no value"
        why = reason_cell(g)
        rows.append(f"<tr class=\"{g['verdict']}\"><td>{html.escape(name)}</td><td><code>{html.escape(g['metric'])}</code></td>"
                    f"<td class=\"n\">{html.escape(g['op'])} {html.escape(val_s)}</td><td class=\"n\">{html.escape(obs)}</td>"
                    f"<td><b>{STATUS_TEXT.get(g['verdict'], g['verdict'])}</b></td><td>{refcell}</td><td>{why}</td></tr>")
    return rows


def trend_svg(points: list[dict], w: int = 120, h: int = 22) -> str:
    vals = [p["value"] for p in points if isinstance(p.get("value"), (int, float))]
    if len(vals) < 2:
        return f"<small>{len(vals)} run</small>"
    lo, hi = min(vals), max(vals)
    span = (hi - lo) or 1.0
    pts = " ".join(f"{2 + i * (w - 4) / (len(vals) - 1):.1f},{h - 2 - (v - lo) / span * (h - 4):.1f}" for i, v in enumerate(vals))
    return (f"<svg width=\"{w}\" height=\"{h}\" role=\"img\"><polyline fill=\"none\" stroke=\"#258\" stroke-width=\"1.5\" "
            f"points=\"{pts}\"/></svg> <small>{len(vals)} runs, {html.escape(num(lo))} .. {html.escape(num(hi))}</small>")
