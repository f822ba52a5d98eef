"""The report's backslip section: the anchoring pair's slip back per half-stroke that R_T
measures, each fidelity's against the experiment's and the DEM burrower's, and the folding foot against the
locked controls (validation.analysis.backslip)."""
from __future__ import annotations

import html
import json

from rft_model import prediction
from validation.analysis.backslip import backslip_comparison
from validation.paths import DEM_BURROWER_ARCHIVE
from validation.records import hybrid_archive

from .cells import cell, num, table, text_cell


def _burrower_summary() -> dict | None:
    try:
        return json.loads((DEM_BURROWER_ARCHIVE / "summary.json").read_text())
    except (OSError, ValueError):
        return None


def _e_cell(e: dict, why: str) -> str:
    if e.get("mm") is None:
        return cell(None, why=why)
    return text_cell(f"{e['mm']:+.2f} mm ({e['points']:+.1f} pts)")


def section(m: dict) -> str:
    """The section from the run's prediction table block, the DEM burrower's archive and the coupled archive."""
    block = m.get("prediction_table")
    if not block:
        return ""
    burrower = _burrower_summary()
    comp = backslip_comparison(prediction.from_metrics(block), burrower, hybrid_archive.load())
    parts = ["<h4>Backslip per half-stroke: what R_T measures, each fidelity against the experiment and the DEM "
             "burrower</h4><p>R_T = 1 - (s_ext + s_con) / D_s (Eq. 1): in the periodic state each half-stroke's "
             "anchoring pair slips back s = D_s (1 - R_T) / 2, so a millimetre of backslip is 200 / D_s points of "
             "R_T (6.7 at 30 mm, 2 at 100 mm). The experiment's backslip is its published R_T so read (Sec. 4.3, "
             "Fig. 12); the laws' are their periodic R_T (± the standard uncertainty over the calibration's "
             "seeds); the coupled runs' their last complete cycle; the DEM burrower's the mean over its "
             "half-strokes and pours (validation/reference-data/dem-burrower). E = S - D in mm and in points "
             "(a positive E in mm is a larger backslip, fewer points).</p>"]
    for row in comp["rows"]:
        s_mm = row["stroke_mm"]
        dem = row["dem_burrower"].get("folding") or {}
        no_dem = "no DEM burrower run" if dem.get("mean_mm") is None else ""
        rows = [f"<tr><td>experiment (Sec. 4.3)</td>" + cell(row["experiment_backslip_mm"], 3, "mm")
                + cell(None if row["experiment_translation_ratio"] is None else 100 * row["experiment_translation_ratio"],
                       3, "%") + "<td></td><td></td><td></td></tr>"]
        if dem.get("mean_mm") is not None:
            se = f" ± {dem['se_mm']:.2f} (se)" if dem.get("se_mm") is not None else ""
            rows.append(f"<tr><td>DEM burrower, folding ({dem['n']} of {dem['n_planned']} pours)</td>"
                        + text_cell(f"{dem['mean_mm']:.2f}{se} mm")
                        + cell(None if dem["translation_ratio"] is None else 100 * dem["translation_ratio"], 3, "%")
                        + "<td></td><td></td><td></td></tr>")
        for f in row["fidelities"]:
            u = f" ± {f['u_mm']:.2f}" if f.get("u_mm") is not None else ""
            s = "" if f["backslip_mm"] is None else f"{f['backslip_mm']:.2f}{u} mm"
            rows.append(f"<tr><td>{html.escape(f['fidelity'])}</td>"
                        + (text_cell(s) if s else cell(None, why=f.get("note") or "not computed"))
                        + cell(None if f["translation_ratio"] is None else 100 * f["translation_ratio"], 3, "%")
                        + _e_cell(f["E_experiment"], "no R_T") + _e_cell(f["E_dem_burrower"], no_dem or "no R_T")
                        + text_cell(f.get("note", "")) + "</tr>")
        parts.append(f"<h5>45-FJ, {num(s_mm, 3, 'mm')} stroke</h5>" + table(
            ["fidelity", "backslip per half-stroke", "R_T", "E against the experiment", "E against the DEM burrower",
             "note"], rows))
        if no_dem:
            parts.append("<p class=\"empty\">The DEM burrower has no archived run at this stroke yet (python -m "
                         "validation dem burrower --plan paper, in sittings; docs/burrower.md gives its cost).</p>")
        ctrl = []
        for c in row["folding_against_locked"]:
            if c["folding_minus_locked_mm"] is None:
                ctrl.append(f"{c['foot']}: not archived")
            else:
                se = "" if c["se_mm"] is None else f" ± {c['se_mm']:.2f} mm (se), {c['z']:+.1f} se"
                ctrl.append(f"{c['foot']}: folding minus locked {c['folding_minus_locked_mm']:+.2f} mm{se}")
        parts.append("<p>The folding foot against the DEM burrower's locked controls (both pairs locked at "
                     "theta_max, and at theta_min; a folding foot that burrows better slips back less: a negative "
                     "difference, beyond 2 se to count): " + html.escape("; ".join(ctrl)) + ".</p>")
    return "".join(parts)
