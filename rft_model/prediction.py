"""The prediction table: R_T of the quasi-static burrower beside the paper (Sec. 4.3, Table 1, Fig. 12),
from every force law, generated here and only here (``python -m validation readme`` writes it to README.md).

Rows: 45-FJ at 100 and 30 mm (the paper's runs), then the other five designs at 100 mm (Fig. 12).
Columns (LAWS), each periodic / over the paper's cycle window from rest (``translation_ratio_paper_window``):

* the paper law, rigid-plastic (Eq. 2-5, no mobilisation);
* the paper law with today's one DEM-fitted mobilisation length (headlines.DEM_REVERSAL_MOBILISATION_MM);
* the DEM-calibrated law (rft_model.dem_law), rigid and at both ends of the stated compliance band
  (locomotion.COMPLIANCE_BAND_N_PER_M), each with its standard uncertainty over the calibration's seeds
  (dem_law.predict).  The calibration runs are made with 45-FJ feet; the other designs use them under
  dem_law.DESIGN_TRANSFER_ASSUMPTION.

No column has a parameter fitted to a published R_T.  Beside them the paper's R_T (references.py) and the
Fig. 12 orderings (45-FJ first; FJ above no-FJ at each theta_max, at 100 mm) as pass/fail per law, on the
periodic values.  Until the calibration is fitted the calibrated columns say so in one cell, never a number.

    python -m rft_model.prediction                 # print the Markdown table
    python -m rft_model.prediction --json          # the table as JSON
    python -m rft_model.prediction --calibration FILE   # another calibration file
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from .dem_fit import MIN_SEEDS
from .dem_law import CALIBRATION_FILE, CalibrationMissing, load_calibration, predict
from .designs import DESIGNS, design
from .headlines import DEM_REVERSAL_MOBILISATION_MM
from .locomotion import COMPLIANCE_BAND_N_PER_M, burrow
from .references import BURROWER_RUNS, paper_period_s, published, value

#: (design, stroke mm): the paper's two 45-FJ runs, then the other designs at 100 mm
ROWS = [("45-FJ", 100.0), ("45-FJ", 30.0)] + [(n, 100.0) for n in DESIGNS if n != "45-FJ"]
#: The stroke of Fig. 12's comparison of the six designs, mm
ORDERING_STROKE_MM = 100.0
THETA_MAX_DEG = (30, 45, 60)
#: The compliance band, stiff end first (as the README's effects table)
BAND = tuple(sorted(COMPLIANCE_BAND_N_PER_M, reverse=True))
#: Goal for the calibrated law: within this many points of each published R_T of 45-FJ
GOAL_POINTS = 5.0


def calibrated_key(k: float) -> str:
    return f"dem_calibrated_k{k:g}N_per_m"


#: key -> (column title, law, mobilisation m, compliance N/m)
LAWS = {"paper": ("paper law (rigid-plastic)", "paper", 0.0, None),
        f"paper_dm{DEM_REVERSAL_MOBILISATION_MM:g}mm": (
            f"paper law, d_m = {DEM_REVERSAL_MOBILISATION_MM:g} mm (DEM-fitted)", "paper",
            DEM_REVERSAL_MOBILISATION_MM * 1e-3, None),
        "dem_calibrated": ("calibrated law, rigid", "dem-calibrated", None, None)}
LAWS.update({calibrated_key(k): (f"calibrated law, k = {k:,.0f} N/m", "dem-calibrated", None, k) for k in BAND})
PAPER_LAWS = tuple(k for k, v in LAWS.items() if v[1] == "paper")
CALIBRATED_LAWS = tuple(k for k, v in LAWS.items() if v[1] == "dem-calibrated")


def calibration_status(path: Path | None = None, archived_seeds: int | None = None) -> tuple[dict | None, str]:
    """(the calibration, "") when fitted, else (None, one short cell: what is missing).  archived_seeds: how
    many seeds the DEM archive holds for every calibration case, when the caller knows (rft_model reads no
    archive; validation.records.dem_archive.calibration_status passes it)."""
    try:
        return load_calibration(path or CALIBRATION_FILE), ""
    except CalibrationMissing:
        if archived_seeds is None:
            return None, "calibration not fitted: make dem-reference, then make dem-calibration"
        if archived_seeds < MIN_SEEDS:
            return None, f"calibration not archived: {archived_seeds} of {MIN_SEEDS} seeds"
        return None, "calibration archived, not fitted: make dem-calibration"


def _paper_rt(name: str, stroke_mm: float):
    """The paper's R_T (fraction) of this row, or None (the paper gives the other designs' order only)."""
    if name != "45-FJ" or stroke_mm not in BURROWER_RUNS:
        return None
    return value(BURROWER_RUNS[stroke_mm][0])


def prediction_table(calibration: dict | None = None, status: str = "", laws=None, rows=None,
                     calibrated_rows=None, paper_runs: dict | None = None) -> dict:
    """The table (SI fractions) as a dict: rows, orderings, the calibration's provenance.

    calibration: a calibration dict (dem_fit's format), or None with ``status`` saying why (see
    calibration_status; the calibrated cells then carry that note, never a number).  laws / rows /
    calibrated_rows: subsets of LAWS, ROWS and of the rows where the calibrated laws are computed (default
    all; a cell not computed is absent, and the orderings need all six designs).  paper_runs: paper-law
    R_T already computed elsewhere, {(design, stroke mm, d_m mm): (periodic, paper window)}, reused as is
    (the rft_predictions scene passes its own table's; the same burrow calls)."""
    laws = list(LAWS) if laws is None else list(laws)
    rows_wanted = ROWS if rows is None else [r for r in ROWS if r in set(rows)]
    out_rows = []
    for name, s_mm in rows_wanted:
        d, s_m = design(name), s_mm * 1e-3
        period = paper_period_s(s_mm)
        cells = {}
        for key in laws:
            title, law, dm, k = LAWS[key]
            if law != "paper" and calibrated_rows is not None and (name, s_mm) not in set(calibrated_rows):
                continue
            if law == "paper":
                known = (paper_runs or {}).get((name, s_mm, round(dm * 1e3, 9)))
                if known is None:
                    r = burrow(d, s_m, period, mobilisation_m=dm, compliance_n_per_m=k, trajectory=False)
                    known = (r.translation_ratio, r.translation_ratio_paper_window)
                cells[key] = {"translation_ratio": known[0], "translation_ratio_paper_window": known[1],
                              "translation_ratio_u": None, "translation_ratio_paper_window_u": None, "note": ""}
            elif calibration is None:
                cells[key] = {"translation_ratio": None, "translation_ratio_paper_window": None,
                              "translation_ratio_u": None, "translation_ratio_paper_window_u": None,
                              "note": status or "calibration not given"}
            else:
                r, u = predict(d, s_m, period, compliance_n_per_m=k, calibration=calibration)
                cells[key] = {"translation_ratio": r.translation_ratio,
                              "translation_ratio_paper_window": r.translation_ratio_paper_window,
                              "translation_ratio_u": u["translation_ratio_u"],
                              "translation_ratio_paper_window_u": u["translation_ratio_paper_window_u"],
                              "translation_ratio_per_seed": u["translation_ratio_per_seed"],
                              "seeds": list(u["calibration_seeds"]), "note": ""}
        out_rows.append({"design": name, "stroke_mm": s_mm, "paper_translation_ratio": _paper_rt(name, s_mm),
                         "laws": cells})
    table = {"rows": out_rows, "laws": {k: LAWS[k][0] for k in laws},
             "mobilisation_mm": DEM_REVERSAL_MOBILISATION_MM, "compliance_band_n_per_m": list(BAND),
             "calibration": ({"fitted": True, "archive_digest": calibration.get("archive_digest"),
                              "seeds": calibration.get("seeds"), "synthetic": bool(calibration.get("synthetic")),
                              "provisional": bool(calibration.get("provisional"))}
                             if calibration is not None else {"fitted": False, "note": status})}
    table["orderings"] = orderings(table)
    table["minus_published_points"] = minus_published(table)
    return table


def _rt(table: dict, name: str, s_mm: float, key: str):
    for r in table["rows"]:
        if r["design"] == name and r["stroke_mm"] == s_mm:
            c = r["laws"].get(key)
            return None if c is None else c["translation_ratio"]
    return None


def orderings(table: dict) -> dict:
    """Fig. 12 per law (periodic R_T at ORDERING_STROKE_MM): {law: {check: {"margin_points", "holds"}}};
    margin > 0 holds; None where a value is missing (not computed, or the calibration is absent)."""
    out = {}
    for key in table["laws"]:
        rt = {n: _rt(table, n, ORDERING_STROKE_MM, key) for n in DESIGNS}
        checks = {}
        ok = all(v is not None and math.isfinite(v) for v in rt.values())
        best = rt["45-FJ"] - max(v for n, v in rt.items() if n != "45-FJ") if ok else None
        checks["order_45FJ_best"] = best
        for a in THETA_MAX_DEG:
            f, nf = rt[f"{a}-FJ"], rt[f"{a}-noFJ"]
            checks[f"order_FJ_beats_noFJ_{a}deg"] = (f - nf) if ok else None
        out[key] = {c: {"margin_points": None if m is None else 100.0 * m,
                        "holds": None if m is None else bool(m > 0)} for c, m in checks.items()}
    return out


def minus_published(table: dict) -> dict:
    """E = S - D in points of R_T (periodic and paper window) for each law at the paper's 45-FJ runs."""
    out = {}
    for key in table["laws"]:
        e = {}
        for s_mm, (rt_id, _) in sorted(BURROWER_RUNS.items()):
            row = next((r for r in table["rows"] if r["design"] == "45-FJ" and r["stroke_mm"] == s_mm), None)
            c = row["laws"].get(key) if row else None
            D = value(rt_id)
            for tag, field in (("", "translation_ratio"), ("_paper_window", "translation_ratio_paper_window")):
                S = None if c is None else c[field]
                e[f"{rt_id}{tag}"] = None if S is None or not math.isfinite(S) else 100.0 * (S - D)
        out[key] = e
    return out


# --- Markdown ---------------------------------------------------------------------------------------
def _pct(x, u=None) -> str:
    if x is None or not math.isfinite(x):
        return "n/a"
    s = f"{100 * x:.1f}"
    if u is not None and math.isfinite(u):
        s += f" ± {100 * u:.1f}"
    return s


def _cell(c: dict | None) -> str:
    if c is None:
        return ""
    if c["translation_ratio"] is None:
        return ""
    return (f"{_pct(c['translation_ratio'], c['translation_ratio_u'])} / "
            f"{_pct(c['translation_ratio_paper_window'], c['translation_ratio_paper_window_u'])}")


def _row_cells(table: dict, row: dict) -> list[str]:
    cells, noted = [], False
    for key in table["laws"]:
        c = row["laws"].get(key)
        if c is not None and c["translation_ratio"] is None and c["note"]:
            cells.append("" if noted else c["note"])       # the note once per row: one short cell
            noted = True
        else:
            cells.append(_cell(c))
    p = row["paper_translation_ratio"]
    return [row["design"], f"{row['stroke_mm']:g} mm"] + cells + ([f"{100 * p:.1f}"] if p is not None else [""])


def _ordering_cell(c: dict) -> str:
    if c["holds"] is None:
        return "n/a"
    return f"{'pass' if c['holds'] else 'fail'} ({c['margin_points']:+.1f})"


def _md(head: list[str], rows: list[list[str]]) -> list[str]:
    return ["| " + " | ".join(head) + " |", "| " + " | ".join("---" for _ in head) + " |"] + [
        "| " + " | ".join(r) + " |" for r in rows]


def intro(table: dict) -> str:
    """The sentence above the table: units, what ± is, which calibration."""
    cal = table["calibration"]
    src = ("calibration " + ("SYNTHETIC (a test fixture, not DEM) " if cal.get("synthetic") else "")
           + f"archive digest {cal['archive_digest']}, seeds {', '.join(map(str, cal['seeds']))}"
           + (" (PROVISIONAL: one pour of each case, so no uncertainty)" if cal.get("provisional") else "")
           if cal["fitted"] else f"calibrated law: {cal['note']}")
    return ("R_T, %, periodic / the paper's window of cycles 1-8 from rest; ± the standard uncertainty over the "
            f"calibration's seeds (the paper law has none); {src}. No column has a parameter fitted to a "
            "published R_T.")


def grid(table: dict) -> tuple[list[str], list[list[str]]]:
    """(head, rows) of the prediction table as cell texts (the README and the report show these)."""
    return (["design", "stroke"] + list(table["laws"].values()) + ["paper"],
            [_row_cells(table, r) for r in table["rows"]])


ORDERING_INTRO = (f"The paper's ordering (Fig. 12, Sec. 4.3; {ORDERING_STROKE_MM:g} mm, periodic R_T; margin in "
                  "points):")


def ordering_grid(table: dict) -> tuple[list[str], list[list[str]]]:
    """(head, rows) of the Fig. 12 checks per law as cell texts."""
    names = {"order_45FJ_best": published("order_45FJ_best").quantity}
    names.update({f"order_FJ_beats_noFJ_{a}deg": f"FJ above no-FJ at theta_max {a} deg" for a in THETA_MAX_DEG})
    ordr = table["orderings"]
    return (["check"] + list(table["laws"].values()),
            [[names[c]] + [_ordering_cell(ordr[k][c]) for k in table["laws"]] for c in names])


def markdown(table: dict) -> str:
    """The README's generated block: the table and the orderings."""
    lines = ["Generated by `python -m validation readme` (rft_model/prediction.py; `readme --check` holds this "
             "block to it). " + intro(table), ""]
    head, rows = grid(table)
    lines += _md(head, [r[:-1] + [f"**{r[-1]}**" if r[-1] else ""] for r in rows])     # the paper's R_T in bold
    lines += ["", ORDERING_INTRO, ""]
    lines += _md(*ordering_grid(table))
    return "\n".join(lines)


def from_metrics(block: dict) -> dict:
    """The table back from the rft_predictions scene's metrics (rows keyed by name there)."""
    return dict(block, rows=list(block["rows"].values()))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m rft_model.prediction", description=__doc__.splitlines()[0])
    p.add_argument("--json", action="store_true", help="print the table as JSON")
    p.add_argument("--calibration", type=Path, default=None,
                   help="a calibration file in dem_fit's format (default the generated one)")
    a = p.parse_args(argv)
    err = lambda m: (print(f"python -m rft_model.prediction: error: {m}", file=sys.stderr), 2)[1]
    if a.calibration is not None:
        if not a.calibration.is_file():
            return err(f"--calibration {a.calibration}: no such file (a JSON file written by python -m validation calibrate --write)")
        try:
            cal, status = json.loads(a.calibration.read_text()), ""
            table = prediction_table(cal, status)
        except (ValueError, KeyError, TypeError) as e:
            return err(f"--calibration {a.calibration}: not a usable calibration ({e})")
    else:
        cal, status = calibration_status()
        table = prediction_table(cal, status)
    if a.json:
        print(json.dumps(table, indent=1))
    else:
        print(markdown(table))
    return 0


if __name__ == "__main__":
    sys.exit(main())
