"""The validation report: one self-contained index.html read from summary.json and the scene folders.

Verdicts first (each scene's status and its gates), then provenance and each key figure's trend, then
every scene: theta(x) and F(x) of every fidelity beside every reference (the paper's published points with
their tolerances, a lab's data sets), the loading reversal zoomed with E = S - D shaded, and tables with
units; last the published points with their sentences.  Figures are PNGs embedded as data URIs, so the
page is whole when moved alone and needs no network.  It plots and lays out what validation computed; it
computes nothing of its own.
"""
from __future__ import annotations

import base64
import hashlib
import html
import io
import json
import math
import os
from pathlib import Path

import matplotlib
import numpy as np

from rft_model import prediction
from validation.records import hybrid_archive
from validation.spec import plans
from validation.studies import dem_check as check

from . import cost_report, dem_reference, hybrid_study
from . import rft_report as R

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

STYLE = {"rft": dict(color="C0", ls="--", label="RFT"), "dem": dict(color="C3", ls="-", label="DEM (LIGGGHTS)"),
         "fmu": dict(color="C2", ls=":", lw=2.5, label="FMU (fmpy co-simulation)")}
FIDELITY_NAMES = {"rft": "RFT (rft_model)", "dem": "DEM (LIGGGHTS)", "fmu": "FMU (fmpy co-simulation)"}
RFT_TABLES = ("workmap_grid", "workmap_optimum", "stage_forces", "translation_ratios", "mobilisation_calibration",
              "trajectory_45FJ_100mm", "designs")
KIND_LABEL = {"experiment": "experiment", "paper-DEM": "the paper's DEM", "paper-RFT": "the paper's RFT"}
STATUS_TEXT = {"pass": "pass", "fail": "FAIL", "known-fail": "known failure", "error": "ERROR",
               "unexpected-pass": "UNEXPECTED PASS"}
EXIT_TEXT = {0: "every gate passed or is a known failure", 1: "a gate failed or a figure regressed",
             2: "bad input", 3: "a simulation failed"}


# --- numbers and cells ------------------------------------------------------------------------------------
def num(v, digits: int = 4, unit: str = "") -> str:
    """A number with sensible digits (never a 16-digit float), or '' for a missing one."""
    if v is None or isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        return ""
    if v == 0:
        s = "0"
    elif abs(v) >= 1e5 or abs(v) < 1e-3:
        s = f"{v:.{max(digits - 1, 1)}e}"
    else:
        s = f"{v:.{digits}g}"
    return f"{s} {unit}".strip() if unit else s


def cell(v, digits: int = 4, unit: str = "", why: str = "not computed") -> str:
    """A table cell: the number, or an empty cell saying why it is empty."""
    s = num(v, digits, unit)
    if s:
        return f"<td class=\"n\">{html.escape(s)}</td>"
    return f"<td class=\"empty\" title=\"{html.escape(why)}\">&mdash; <small>{html.escape(why)}</small></td>"


def text_cell(s) -> str:
    return f"<td>{html.escape(str(s))}</td>"


def _img(path: Path, alt: str) -> str:
    if not path.exists():
        return f"<p class=\"empty\">(figure {html.escape(path.name)} was not drawn)</p>"
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    return f"<figure><img alt=\"{html.escape(alt)}\" src=\"data:image/png;base64,{data}\"><figcaption>{html.escape(alt)}</figcaption></figure>"


def _ref_label(p: dict) -> str:
    tol = f" ± {num(p['u_D'])}" if p.get("u_D") is not None else ""
    return f"{num(p['D'])}{tol} {p['unit']} ({KIND_LABEL.get(p['kind'], p['kind'])}, Sec. {p['section']})"


# --- figures ----------------------------------------------------------------------------------------------
def _lab_frames(folder: Path, m: dict) -> dict:
    out = {}
    for name, block in (m.get("lab_references") or {}).items():
        f = folder / f"reference_{name}.csv"
        if f.exists():
            out[name] = (block, pd.read_csv(f))
    return out


def _fig_drag(folder: Path, dfs: dict, m: dict):
    labs = _lab_frames(folder, m)
    force_labs = {n: (b, d) for n, (b, d) in labs.items() if b["quantity"] == "force_over_Fc"}
    rev = (m.get("comparison") or {}).get("reversal")
    x_rev = m.get("stroke_mm")
    reversal = "reversal" in m.get("scene", "") or rev is not None or any(df.leg.max() > 0 for df in dfs.values())
    n = 2 + bool(force_labs) + bool(reversal)
    if n == 4:
        fig, grid = plt.subplots(2, 2, figsize=(12, 8.4))
        axs = list(grid.ravel())
    else:
        fig, axs = plt.subplots(1, n, figsize=(5.2 * n, 4.2))
        axs = list(axs)
    a, b = axs[0], axs[1]
    for fid, df in dfs.items():
        a.plot(df.displacement_mm, df.theta_deg, **STYLE[fid])
        b.plot(df.displacement_mm, df.resistance_N, **STYLE[fid])
    for name, (block, d) in labs.items():
        if block["quantity"] == "theta_deg":
            a.plot(d.displacement_mm, d.theta_deg, color="k", lw=0.9, label=f"lab: {name}" + (" (synthetic)" if block["synthetic"] else ""))
            a.fill_between(d.displacement_mm, d.theta_deg - block["u_D"], d.theta_deg + block["u_D"], color="k", alpha=0.12, lw=0)
    pp = m.get("published_points") or {}
    stroke = m.get("stroke_mm") or 0.0
    for rid, p in pp.items():
        if not any(v is not None for v in p["S"].values()) and "not comparable" in p.get("note", ""):
            continue
        if p["unit"] == "mm" and rid.startswith("open"):
            a.errorbar([p["D"]], [max(df.theta_deg.max() for df in dfs.values())],          # fully open
                       xerr=[p["u_D"]], fmt="o" if p["kind"] == "experiment" else "s", color="k" if p["kind"] == "experiment" else "0.45",
                       capsize=3, label=f"published: open after {_ref_label(p)}")
        if p["unit"] == "deg" and rid.startswith("theta_min"):
            lo = stroke if m.get("comparison", {}).get("reversal") is not None or reversal else 0.0
            xs = [lo, max(df.displacement_mm.max() for df in dfs.values())]
            a.fill_between(xs, p["D"] - p["u_D"], p["D"] + p["u_D"], color="0.6", alpha=0.25, lw=0,
                           label=f"published closed angle {_ref_label(p)}")
    if x_rev and reversal:
        for ax in (a, b):
            ax.axvline(x_rev, color="k", lw=0.8)
    a.set_ylabel("foot angle theta, deg"); b.set_ylabel("resistance of the pair + intruder, N")
    a.set_title("theta(x)"); b.set_title("F(x)")
    col = 2
    if force_labs:
        c = axs[col]; col += 1
        for name, (block, d) in force_labs.items():
            c.plot(d.displacement_mm, d.force_over_Fc, color="k", lw=0.8, label=f"lab: {name}" + (" (synthetic)" if block["synthetic"] else ""))
            for fid in dfs:
                ef = folder / f"E_{name}_{fid}.csv"
                if ef.exists():
                    e = pd.read_csv(ef)
                    c.plot(e.x, e.S, **STYLE[fid])
        c.set_ylabel("force of the feet / F_c (intruder removed, Sec. 3.1)"); c.set_title("F(x) / F_c against the lab data")
    if reversal and x_rev:
        z = axs[col]
        _zoom(z, folder, dfs, m, x_rev, force_labs)
    for ax in axs:
        ax.set_xlabel("path travelled, mm"); ax.grid(alpha=0.3); ax.legend(fontsize=7, loc="best")
    fig.suptitle(m.get("scene", "")); fig.tight_layout(); fig.savefig(folder / "figure.png", dpi=90); plt.close(fig)


def _zoom(z, folder: Path, dfs: dict, m: dict, x_rev: float, force_labs: dict):
    """The loading reversal: S and D of the resistance over the window after it, E shaded, numbers written."""
    rev = (m.get("comparison") or {}).get("reversal")
    window = (rev or {}).get("window") or 20.0
    lo, hi = x_rev - 0.25 * window, x_rev + 1.75 * window
    notes = []
    if rev is not None and {"rft", "dem"} <= set(dfs):
        r, d = dfs["rft"], dfs["dem"]
        r1 = r[(r.displacement_mm >= lo) & (r.displacement_mm <= hi)]
        d1 = d[(d.displacement_mm >= lo) & (d.displacement_mm <= hi)]
        z.plot(r1.displacement_mm, r1.resistance_N, **STYLE["rft"])
        z.plot(d1.displacement_mm, d1.resistance_N, **STYLE["dem"])
        after_r = r1[r1.displacement_mm >= x_rev]
        dem_on_r = np.interp(after_r.displacement_mm, d1.displacement_mm, d1.resistance_N)
        z.fill_between(after_r.displacement_mm, dem_on_r, after_r.resistance_N, color="C1", alpha=0.3,
                       label="E = S - D (RFT - DEM)")
        ml = rev.get("mobilisation_length_mm") or {}
        notes.append(f"E at the reversal: {num(rev.get('E_at_reversal'), 3, 'N')}")
        notes.append(f"mean |E| over {num(window, 3)} mm: {num(rev.get('mean_abs_E_in_window'), 3, 'N')}")
        for fid in ("rft", "dem"):
            v = (ml.get(fid) or {}).get("95pct")
            notes.append(f"{fid.upper()} 95 % mobilised after {num(v, 3, 'mm') or 'never'}")
        conv = ((m.get("published_points") or {}).get("reversal_convergence_mm") or {}).get("S", {}).get("rft")
        notes.append(f"RFT within 10 % of DEM from {num(conv, 3, 'mm') or 'never'} after the reversal")
        z.set_ylabel("resistance, N")
    elif force_labs:
        for name, (block, d) in force_labs.items():
            d1 = d[(d.displacement_mm >= lo) & (d.displacement_mm <= hi)]
            z.plot(d1.displacement_mm, d1.force_over_Fc, color="k", lw=0.8, label=f"lab: {name}")
            for fid in dfs:
                ef = folder / f"E_{name}_{fid}.csv"
                if not ef.exists():
                    continue
                e = pd.read_csv(ef)
                e = e[(e.x >= lo) & (e.x <= hi)]
                z.plot(e.x, e.S, **STYLE[fid])
                after = e[e.x >= x_rev]
                z.fill_between(after.x, after.D, after.S, color="C1", alpha=0.3, label=f"E ({fid} - lab)")
                pf = block["per_fidelity"].get(fid, {})
                notes.append(f"{fid.upper()}: E at the reversal {num(pf.get('E_at_reversal'), 3)}, mean |E| over "
                             f"{num(window, 3)} mm {num(pf.get('mean_abs_E_in_window'), 3)}, converged after "
                             f"{num(pf.get('convergence_mm'), 3, 'mm') or 'never'}")
        z.set_ylabel("force / F_c")
    z.axvspan(x_rev, x_rev + window, color="0.9", zorder=0, label=f"{num(window, 3)} mm after the reversal")
    conv_ref = (m.get("published_points") or {}).get("reversal_convergence_mm")
    if conv_ref:
        z.axvline(x_rev + conv_ref["D"], color="k", ls=":", lw=1,
                  label=f"published convergence {_ref_label(conv_ref)}")
    z.set_xlim(lo, hi)
    z.set_title("the loading reversal")
    z.text(0.02, 0.02, "\n".join(notes), transform=z.transAxes, fontsize=7, va="bottom",
           bbox=dict(facecolor="white", alpha=0.85, lw=0))


def _fig_burrow(folder: Path, dfs: dict, m: dict):
    fig, (a, b) = plt.subplots(2, 1, figsize=(10, 5.5), sharex=True)
    for fid, df in dfs.items():
        a.plot(df.time_s, df.x_body_mm, **STYLE[fid])
        b.plot(df.time_s, df.theta_front_deg, **STYLE[fid])
    t_end = max(df.time_s.max() for df in dfs.values())
    for rid, p in (m.get("published_points") or {}).items():
        if "D_body_travel_mm" in p:
            a.errorbar([t_end], [p["D_body_travel_mm"]], yerr=[p["u_D_body_travel_mm"]], fmt="k*", ms=11, capsize=4,
                       label=f"published R_T {_ref_label(p)} as body travel")
    a.set_ylabel("body position, mm"); b.set_ylabel("front foot angle, deg"); b.set_xlabel("time, s")
    for ax in (a, b):
        ax.grid(alpha=0.3); ax.legend(fontsize=8)
    fig.suptitle(m.get("scene", "")); fig.tight_layout(); fig.savefig(folder / "figure.png", dpi=90); plt.close(fig)


def _fig_hybrid(folder: Path, df: pd.DataFrame, m: dict):
    """The coupled burrower: the pairs' positions and the forces on them through the cycles."""
    fig, (a, b) = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    a.plot(df.time_s, df.x_front_m * 1e3, color="C3", label="front pair (DEM foot)")
    a.plot(df.time_s, df.x_rear_m * 1e3, color="C0", ls="--", label="rear pair (RFT)")
    a.plot(df.time_s, 0.5 * (df.x_front_m + df.x_rear_m) * 1e3, color="k", lw=1.5, label="body")
    a.set_ylabel("position, mm")
    b.plot(df.time_s, df.force_dem_mean_N, color="C3", lw=0.8, label="grains on the front pair (step mean)")
    b.plot(df.time_s, df.force_rear_N, color="C0", ls="--", lw=0.8, label="RFT on the rear pair")
    b.plot(df.time_s, df.actuator_force_N, color="0.4", lw=0.8, label="actuator (on the front pair)")
    b.set_ylabel("force along +x, N"); b.set_xlabel("time, s")
    for ax in (a, b):
        ax.grid(alpha=0.3); ax.legend(fontsize=8)
    fig.suptitle(f"{m.get('scene', '')}: R_T = {num(m.get('translation_ratio'), 3)}")
    fig.tight_layout(); fig.savefig(folder / "figure.png", dpi=90); plt.close(fig)


def _hybrid_tables(m: dict) -> str:
    bes = m.get("beside") or {}
    rows = [f"<tr><td>{html.escape(k)}</td>{cell(v, 4)}</tr>" for k, v in (
        ("coupled (DEM front, RFT rear)", m.get("translation_ratio")),
        ("RFT only, same FMU (dynamic mode, same step)", bes.get("rft_dynamic_translation_ratio")),
        ("RFT only, quasi-static (rft_model)", bes.get("rft_quasi_static_translation_ratio")),
        ("paper (experiment, Sec. 4.3)", bes.get("paper_translation_ratio")))]
    out = "<h4>R_T of the last complete cycle</h4>" + _table(["model", "R_T"], rows)
    per = m.get("translation_ratio_per_cycle") or []
    if per:
        out += "<p>R_T per cycle: " + html.escape(", ".join(num(x, 3) for x in per)) + "</p>"
    slips = m.get("slip_at_reversals") or []
    if slips:
        out += "<h4>Slip of the anchoring pair in each half-stroke</h4>" + _table(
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


def write_figures(root: Path, summary: dict):
    """The figures of every scene that ran (from its CSVs), as PNGs in scenes/<name>/."""
    for name, e in summary["scenes"].items():
        folder = root / "scenes" / name
        if e["status"] == "error":
            continue
        m = e["metrics"]
        if e["kind"] == "dem-reference":
            continue                      # its figures are the archived reference set's section
        if e["kind"] == "cost":
            cost_report.figure(folder, m)
            continue
        if e["kind"] == "rft-predictions":
            t = {k: pd.read_csv(folder / f"{k}.csv") for k in RFT_TABLES}
            R._fig_workmap(folder, t["workmap_grid"], t["workmap_optimum"], m["work_map"])
            R._fig_stage(folder, t["stage_forces"])
            R._fig_rt(folder, t["translation_ratios"])
            R._fig_traj(folder, t["trajectory_45FJ_100mm"])
            continue
        if e["kind"] == "hybrid-burrow":
            _fig_hybrid(folder, pd.read_csv(folder / "hybrid.csv"), m)
            continue
        dfs = {f: pd.read_csv(folder / f"{f}.csv") for f in e["fidelities"]}
        (_fig_drag if e["kind"] == "foot-drag" else _fig_burrow)(folder, dfs, m)


# --- tables -----------------------------------------------------------------------------------------------
def _table(head: list[str], rows: list[str], cls: str = "") -> str:
    h = "".join(f"<th>{html.escape(c)}</th>" for c in head)
    return f"<table class=\"{cls}\"><tr>{h}</tr>{''.join(rows)}</table>"


def _published_table(pp: dict, fidelities: list[str]) -> str:
    rows = []
    for rid, p in pp.items():
        cells = [text_cell(p["quantity"]), f"<td>{html.escape(_ref_label(p))}<br><small>{html.escape(p['tolerance_source'])} "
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
    return _table(head, rows)


def _per_leg_table(c: dict) -> str:
    rows = []
    for leg in c.get("per_leg", []):
        for q, unit in (("theta_deg", "deg"), ("resistance_N", "N")):
            e = leg[q]
            rows.append(f"<tr><td>{leg['leg']}</td><td>{'theta' if q == 'theta_deg' else 'resistance'}</td>"
                        + cell(e.get("rms_E"), 3, unit) + cell(e.get("max_abs_E"), 3, unit) + cell(e.get("mean_E"), 3, unit)
                        + cell(e.get("rms_E_over_range"), 2, "", "the reference has no range") + "</tr>")
    return _table(["leg", "quantity", "RMS E", "max |E|", "mean E", "RMS E / range of D"], rows)


def _reversal_table(rev: dict, x_rev: float) -> str:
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
    return _table(["at the loading reversal", "value"], rows)


def _lab_table(labs: dict) -> str:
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
    return _table(["data set", "fidelity", "quantity", "u_D", "RMS E", "max |E|", "E at the reversal", "converged after"], rows)


def _gate_rows(name: str, gates: list, refs: dict) -> list[str]:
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
        why = html.escape(g.get("why", ""))
        if g.get("known_failure"):
            why += f"<br><i>known discrepancy: {html.escape(g['known_failure'])}</i>"
        rows.append(f"<tr class=\"{g['verdict']}\"><td>{html.escape(name)}</td><td><code>{html.escape(g['metric'])}</code></td>"
                    f"<td class=\"n\">{html.escape(g['op'])} {html.escape(val_s)}</td><td class=\"n\">{html.escape(obs)}</td>"
                    f"<td><b>{STATUS_TEXT.get(g['verdict'], g['verdict'])}</b></td><td>{refcell}</td><td>{why}</td></tr>")
    return rows


def _trend_svg(points: list[dict], w: int = 120, h: int = 22) -> str:
    vals = [p["value"] for p in points if isinstance(p.get("value"), (int, float))]
    if len(vals) < 2:
        return f"<small>{len(vals)} run</small>"
    lo, hi = min(vals), max(vals)
    span = (hi - lo) or 1.0
    pts = " ".join(f"{2 + i * (w - 4) / (len(vals) - 1):.1f},{h - 2 - (v - lo) / span * (h - 4):.1f}" for i, v in enumerate(vals))
    return (f"<svg width=\"{w}\" height=\"{h}\" role=\"img\"><polyline fill=\"none\" stroke=\"#258\" stroke-width=\"1.5\" "
            f"points=\"{pts}\"/></svg> <small>{len(vals)} runs, {html.escape(num(lo))} .. {html.escape(num(hi))}</small>")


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
    rt_table = _table(["design", "stroke"] + [("d_m = 0 (off)" if dm == 0 else f"d_m = {dm:g} mm") for dm in dms] + ["robot (Sec. 4.3)"], rows)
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
            + _img(folder / "workmap.png", "Net work of one foot per cycle (cf. the paper's Fig. 11)")
            + _img(folder / "stage_forces.png", "Kinematics and stage forces of 45-FJ (cf. Fig. 10)")
            + "<h4>Designs: kinematics and stage forces</h4>" + _table(
                ["design", "theta_min", "theta_max", "opening distance", "closing distance", "distances", "RF_2 open pair",
                 "RF_4 closed pair", "F_c one foot"], kin_rows)
            + _img(folder / "translation_ratio.png", "Translation ratio R_T of the quasi-static burrower (cf. Fig. 12)")
            + "<h4>R_T of the quasi-static burrower</h4>" + rt_table
            + "<h4>The mobilisation length that reproduces each published R_T</h4>"
            + _table(["stroke", "robot's R_T", "d_m reproducing it"], cal_rows)
            + _effects_table(folder)
            + _prediction_section(m)
            + _img(folder / "trajectory.png", "The paper's 8-cycle run in the RFT burrower (cf. Fig. 13 A)"))


def _prediction_section(m: dict) -> str:
    """The prediction table of issue 10, item 5, as the scene's metrics hold it (rft_model.prediction made
    it; the README shows the same cells)."""
    block = m.get("prediction_table")
    if not block:
        return ""
    table = prediction.from_metrics(block)
    head, rows = prediction.grid(table)
    ohead, orows = prediction.ordering_grid(table)
    tr = lambda r: "<tr>" + "".join(text_cell(c) for c in r) + "</tr>"
    return ("<h4>The prediction table (issue 10, item 5): R_T from every force law beside the paper</h4>"
            f"<p>{html.escape(prediction.intro(table))}</p>" + _table(head, [tr(r) for r in rows])
            + f"<p>{html.escape(prediction.ORDERING_INTRO)}</p>" + _table(ohead, [tr(r) for r in orows]))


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
    return ("<h4>R_T of 45-FJ with the optional effects (issue 10): series compliance (a stated band, the paper "
            "gives no stiffness), the paper's cycle window from rest, the DEM-calibrated law</h4>"
            + _table(["law", "stroke", "compliance per pair", "R_T periodic", "R_T cycles 1-8 from rest",
                      "u (seeds)", "robot (Sec. 4.3)"], rows))


def _scene_section(root: Path, name: str, e: dict) -> str:
    folder = root / "scenes" / name
    status = e["status"]
    cached = (" &middot; <span class=\"cached\">cached: " + html.escape(", ".join(e.get("cached_fidelities", [])))
              + " (this run's wall time is the cache read; the original run's: "
              + html.escape(", ".join(f"{f} {num(v, 3, 's')}" for f, v in (e.get("cached_run_wall_s") or {}).items()))
              + ")</span>") if e.get("cached") else ""
    out = [f"<section id=\"scene-{html.escape(name)}\" class=\"scene\"><h3>{html.escape(name)} "
           f"<span class=\"badge {status}\">{STATUS_TEXT.get(status, status)}</span></h3>",
           f"<p>{html.escape(e.get('description', ''))}</p>",
           f"<p class=\"meta\">fidelities: {html.escape(', '.join(FIDELITY_NAMES.get(f, f) for f in e['fidelities']))} &middot; "
           f"wall time {html.escape(num(e.get('wall_s'), 3, 's'))}{cached} &middot; effects simulated: "
           f"{html.escape(', '.join(e.get('effects_simulated', [])) or 'none')}</p>"]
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
        out.append(cost_report.section(folder, m, _img))
    else:
        out.append(_img(folder / "figure.png", f"{name}: every fidelity and every reference"))
    if e["kind"] == "hybrid-burrow":
        out.append(_hybrid_tables(m))
    c = m.get("comparison") or {}
    if e["kind"] == "foot-drag" and c.get("per_leg"):
        out.append("<h4>E = S - D per leg (S RFT, D DEM)</h4>" + _per_leg_table(c))
    if c.get("reversal"):
        out.append("<h4>The loading reversal</h4>" + _reversal_table(c["reversal"], m.get("stroke_mm")))
    if e["kind"] == "burrow" and "worst" in c:
        rows = [f"<tr><td><code>{html.escape(k)}</code></td>" + cell(v, 2) + "</tr>"
                for k, v in sorted((c.get("max_rel_error") or {}).items())]
        out.append(f"<h4>FMU against rft_model (its reference): worst relative error {html.escape(num(c['worst'], 2))}</h4>"
                   + _table(["output", "max |FMU - rft_model| / max |rft_model|"], rows))
    pp = m.get("published_points") or {}
    if pp:
        out.append("<h4>Against the paper's published points (E = S - D, u_D the point's tolerance)</h4>"
                   + _published_table(pp, [f for f in e["fidelities"]]))
    checks = m.get("published_checks") or {}
    if checks:
        rows = [f"<tr class=\"{'pass' if c['holds'] else 'fail' if c['holds'] is False else ''}\"><td>{html.escape(c['quantity'])}</td>"
                f"<td>{html.escape(c['form'])}, {html.escape(KIND_LABEL.get(c['kind'], c['kind']))}</td>"
                f"<td><b>{'holds' if c['holds'] else 'does not hold' if c['holds'] is False else 'not evaluated'}</b></td>"
                f"<td>{html.escape(c['observed'])}</td><td><q>{html.escape(c['sentence'])}</q> (Sec. {html.escape(c['section'])})</td></tr>"
                for c in checks.values()]
        out.append("<h4>Orderings and shapes the paper states, as checks</h4>"
                   + _table(["check", "form", "here", "observed", "the paper's sentence"], rows))
    labs = m.get("lab_references") or {}
    if labs:
        out.append("<h4>Against the lab data sets the scene names</h4>" + _lab_table(labs))
    return "".join(out) + "</section>"


def _hybrid_archive_section() -> str:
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
            + _table(["scene", "archive", "R_T coupled", "R_T RFT-only (same FMU)", "R_T rft_model quasi-static",
                      "R_T paper", "wall time", "slip of the anchoring pair, each half-stroke", "commit"], rows) + "</section>")


def _fig_dem_check(path: Path, hist: dict):
    """The DEM check's histories along the travelled path: every seed's DEM foot pair against both laws on
    the same legs; a dotted line at each reversal, the leg's mode above it."""
    fig, (a, b) = plt.subplots(2, 1, figsize=(9, 6.2), sharex=True)
    for j, (seed, rows) in enumerate(hist["dem"].items()):
        for k, r in enumerate(rows):
            lab = "DEM, each seed" if (j == 0 and k == 0) else None
            a.plot(r["path_m"] * 1e3, r["r_N"], color="C3", lw=0.7, alpha=0.6, label=lab)
            b.plot(r["path_m"] * 1e3, np.degrees(r["theta_rad"]), color="C3", lw=0.7, alpha=0.6, label=lab)
    for law, style in (("dem-calibrated", dict(color="C0", lw=1.8)), ("paper", dict(color="k", lw=1.2, ls="--"))):
        for k, r in enumerate(hist["laws"][law]):
            lab = f"law {law}" if k == 0 else None
            a.plot(r["path_m"] * 1e3, r["r_N"], label=lab, **style)
            b.plot(r["path_m"] * 1e3, np.degrees(r["theta_rad"]), label=lab, **style)
    modes = [r["mode"] for r in hist["laws"]["dem-calibrated"]]
    for x0, mode in zip(hist["travel_m"], modes):
        for ax in (a, b):
            ax.axvline(x0 * 1e3, color="0.5", ls=":", lw=0.8)
        a.annotate(mode, (x0 * 1e3, 1.0), xycoords=("data", "axes fraction"), xytext=(3, -11),
                   textcoords="offset points", fontsize=8, color="0.3")
    a.set_ylabel("resistance against the motion, N"); b.set_ylabel("foot angle theta, deg")
    b.set_xlabel("path travelled by the pair since rest, mm (dotted: a reversal)")
    for ax in (a, b):
        ax.grid(alpha=0.3); ax.legend(fontsize=8, loc="best")
    fig.suptitle(f"DEM check: {hist['case']}, {len(hist['dem'])} seeds")
    fig.tight_layout(); fig.savefig(path, dpi=90); plt.close(fig)


def _dem_check_parts() -> tuple[str, bytes | None]:
    """The DEM check's section without its closing tag, and its figure's PNG (None until it has run)."""

    res = check.analyse()
    head = "<section id=\"dem-check\" class=\"scene\"><h3>DEM check of the calibrated law</h3>"
    about = (f"<p>One DEM foot pair driven through the legs the DEM-calibrated model predicts for the "
             f"{plans.CHECK_PAIR} pair of {plans.CHECK_DESIGN} at a {plans.CHECK_STROKE_MM:g} mm stroke over "
             f"{plans.CHECK_CYCLES} cycles; E = S - D of the resistance and the angle, S the law (calibrated or "
             f"the paper's) on the same legs from rest, D the DEM, in each window of "
             f"{check.REVERSAL_WINDOW_MM:g} mm after a reversal (clipped to the leg; the leg length is the "
             f"DEM's, first seed). Both laws move the foot by the paper's kinematics theta(x), so their angle E is "
             f"the same.</p>")
    if res["status"] != "done":
        return head + about + f"<p><b>Not run yet</b>: {html.escape(res['note'])}.</p>", None
    rows = []
    for r in check.as_frame(res).itertuples():
        rows.append("<tr>" + text_cell(r.law) + text_cell(f"{r.leg} ({r.kind}, {r.mode})")
                    + f"<td class=\"n\">{r.leg_mm:.1f} mm</td><td class=\"n\">{r.window_mm:.1f} mm</td>"
                    + cell(r.force_N_E_at_reversal_mean, 3, "N")
                    + cell(r.force_N_mean_E_in_window_mean, 3, "N") + cell(r.force_N_mean_E_in_window_sd, 2, "N", "one seed")
                    + cell(r.theta_deg_mean_E_in_window_mean, 3, "deg")
                    + cell(r.theta_deg_mean_E_in_window_sd, 2, "deg", "one seed") + "</tr>")
    legs = ", ".join(f"{x * 1e3:.1f}" for x in res["motion"]["legs_m"])
    png = io.BytesIO()
    _fig_dem_check(png, check.histories())
    closer = ("<p>Mean |E| of the force over the reversal windows (legs 1 on): "
              + "; ".join(f"{html.escape(law)} {html.escape(num(v, 3, 'N'))}" for law, v in check.mean_abs_force_E(res).items())
              + ".</p>")
    sens = check.kinematics_sensitivity()
    sens_rows = ["<tr>" + text_cell(r["kinematics"]) + cell(r["theta_min_deg"], 3, "deg")
                 + cell(r["opening_distance_mm"], 3, "mm") + cell(r["closing_distance_mm"], 3, "mm")
                 + cell(r["stroke_mm"], 3, "mm") + cell(100 * r["translation_ratio"], 3, "%")
                 + cell(None if r["translation_ratio_u"] is None else 100 * r["translation_ratio_u"], 2, "%", "one seed")
                 + "</tr>" for r in sens]
    closer += ("<p>R_T of 45-FJ with the calibrated law on the experiment's kinematics (the prediction table's) and "
               "on the DEM reference's own (the foot the calibration's forces were measured on):</p>"
               + _table(["kinematics", "theta_min", "opening distance", "closing distance", "stroke", "R_T (periodic)",
                         "u over seeds"], sens_rows))
    return (head + about + f"<p>Case {html.escape(res['case'])}: legs {html.escape(legs)} mm from "
            f"{html.escape(num(res['motion']['theta_start_deg'], 3, 'deg'))}; seeds "
            f"{len(res['seeds'])} of {res['seeds_planned']}; calibration {html.escape(str(res['calibration_archive_digest']))}.</p>"
            + _table(["law", "leg", "leg length", "window", "E force at the reversal", "mean E force in window",
                      "sd over seeds", "mean E angle in window", "sd over seeds"], rows) + closer), png.getvalue()


REPO = Path(__file__).resolve().parents[1]
#: A cache, not data: each archive section of the report as computed from its inputs and code (keyed by the
#: sha256 of their bytes), so that every report after the first costs a file read, not seconds of re-analysis
#: and figures; safe to delete.
REPORT_CACHE = REPO / "build" / "report-cache"
#: The code every cached section depends on, besides its own inputs (globs under the repository).
SECTION_CODE = ("rft_model/*.py", "validation/compare.py", "validation/dem/*.py", "reports/*.py", "liggghts_inputs/*")


def _cached_section(name: str, inputs: list[Path], compute) -> tuple[str, bytes | None]:
    """compute() -> (html, png or None), once per state of inputs and SECTION_CODE (REPORT_CACHE/name.json)."""
    h = hashlib.sha256()
    code = sorted(p for g in SECTION_CODE for p in REPO.glob(g) if p.is_file())
    for p in code + list(inputs):
        h.update(str(Path(p).resolve()).encode())
        h.update(p.read_bytes() if p.exists() else b"absent")
    key = h.hexdigest()
    path = REPORT_CACHE / f"{name}.json"
    try:
        cached = json.loads(path.read_text())
    except (OSError, ValueError):
        cached = {}
    if cached.get("key") == key:
        return cached["html"], (base64.b64decode(cached["png"]) if cached.get("png") else None)
    text, png = compute()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
        tmp.write_text(json.dumps({"key": key, "html": text,
                                   "png": base64.b64encode(png).decode("ascii") if png else None}))
        os.replace(tmp, path)
    except OSError:
        pass                                         # a read-only tree: the section is still right, only slower
    return text, png


def _dem_check_section(root: Path | None = None) -> str:
    """Issue 10, item 4: the DEM check of the calibrated law (validation.studies.dem_check), from the archive; it
    says "not run yet" until its runs are archived.  With root, its figure is written there.  Computed once
    per state of its inputs and code (_cached_section)."""
    text, png = _cached_section("dem-check", check.inputs(), _dem_check_parts)
    fig = ""
    if root is not None and png:
        (Path(root) / "dem_check.png").write_bytes(png)
        fig = _img(Path(root) / "dem_check.png", "DEM check: force and angle histories of every seed against "
                   "the calibrated and the paper law on the same legs")
    return text + fig + "</section>"


def _dem_reference_section() -> str:
    """The archived DEM reference set (validation/reference-data/dem), when it holds cases: read, not rerun
    (computed once per state of the archive and the code, _cached_section)."""

    def compute():
        try:
            summary = json.loads((dem_reference.ARCHIVE / "summary.json").read_text())
        except (OSError, ValueError):
            return "", None
        if not summary.get("cases"):
            return "", None
        return "<section id=\"dem-reference\" class=\"scene\">" + dem_reference.section(summary, dem_reference.ARCHIVE) + "</section>", None
    return _cached_section("dem-reference", sorted(p for p in Path(dem_reference.ARCHIVE).rglob("*") if p.is_file()), compute)[0]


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
table.gates th:nth-child(6){width:17%}"""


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
        tally = ", ".join(f"{sum(1 for x in g if x['verdict'] == v)} {STATUS_TEXT[v]}" for v in
                          ("pass", "known-fail", "fail", "unexpected-pass") if any(x["verdict"] == v for x in g)) or "no gates"
        cached = " (cached)" if e.get("cached") else ""
        verdict_rows.append(f"<tr class=\"{e['status']}\"><td><a href=\"#scene-{html.escape(name)}\">{html.escape(name)}</a></td>"
                            f"<td><b>{STATUS_TEXT.get(e['status'], e['status'])}</b></td><td>{html.escape(tally)}</td>"
                            f"<td>{html.escape(', '.join(e['fidelities']))}</td>" + cell(e.get("wall_s"), 3, "s")
                            + f"<td>{html.escape(cached.strip() or 'fresh')}</td><td>{html.escape(e.get('error', ''))}</td></tr>")
    gate_rows = [r for name, e in scenes.items() for r in _gate_rows(name, e.get("gates", []), refs)]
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
                              f"<td><code>{html.escape(fig)}</code></td>" + cell(now, 4) + f"<td>{_trend_svg(pts)}</td><td>{state}</td></tr>")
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
    head = (f"<p class=\"{'pass' if exit_status == 0 else 'fail'}\" style=\"padding:6px 10px\"><b>Exit status {exit_status}: "
            f"{html.escape(EXIT_TEXT.get(exit_status, ''))}.</b> "
            + ", ".join(f"{n} {STATUS_TEXT.get(s, s)}" for s, n in sorted(counts.items())) + " of "
            f"{len(scenes)} scenes; {html.escape(num(summary.get('wall_s'), 3, 's'))}.</p>")
    sections = ("".join(_scene_section(root, n, e) for n, e in scenes.items()) + _dem_reference_section()
                + _dem_check_section(root) + _hybrid_archive_section())
    page = f"""<!doctype html><html lang="en"><head><meta charset="utf-8">
<title>Burrower validation report: {html.escape(str(summary.get('suite', '')))}</title><style>{CSS}</style></head><body>
<h1>Burrower validation report: suite {html.escape(str(summary.get('suite', '')))}</h1>
<p>The reciprocating burrower with passive origami feet of Kim, Treers, Huh, Stuart, Front. Robot. AI 10:1214160
(2023), at three fidelities (RFT, its FMU, LIGGGHTS DEM), each held against the others and against the paper's
published points and a lab's data sets. E = S - D is the comparison error of ASME V&amp;V 20 (S the simulation,
D the reference); u_D is the reference's uncertainty (a published point's tolerance: the paper's, or a stated
reading tolerance); u_num and u_input are not estimated here.</p>
{head}
<h2 id="verdicts">Verdicts</h2>
{_table(["scene", "status", "gates", "fidelities", "wall time", "run", "error"], verdict_rows)}
<h2>Gates</h2>
{_table(["scene", "metric", "gate", "observed", "verdict", "reference", "why"], gate_rows, "gates") if gate_rows else "<p>No gates.</p>"}
<h2>Provenance</h2>
{_table(["what", "this run"], prov_rows)}
<h2>History: each key figure's trend (last runs of the same scene content)</h2>
{_table(["scene", "figure", "now", "trend", "drift"], trend_rows) if trend_rows else "<p>No history recorded for these scenes.</p>"}
<h2>Cost: wall time per fidelity</h2>
<p>Each fidelity's wall time in this run (a cached run costs its cache read). Error against cost, point by
point with its Pareto front, is the <code>cost</code> suite's (<code>python -m validation run cost</code>).</p>
{_table(["scene", "fidelity", "wall time", "run"], cost_rows)}
<h2>Scenes</h2>
{sections}
<h2 id="references">The paper's published points (rft_model/references.py)</h2>
<p>Every reference the comparisons use, with its tolerance, whose it is, and the sentence it comes from.</p>
{_table(["id", "quantity", "value", "tolerance", "tolerance from", "kind", "Sec.", "sentence"], ref_rows)}
</body></html>"""
    tmp = root / ".index.html.tmp"
    tmp.write_text(page)
    tmp.replace(root / "index.html")
