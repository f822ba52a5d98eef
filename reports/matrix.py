"""The validation matrix the report opens with, as the job computed it (summary.json's ``validation_matrix``,
validation.analysis.matrix): one row per published quantity, one column per fidelity, each cell its verdict as a
symbol and a word (never colour alone), E and u_val, and why behind a <details>.  It lays out, computes nothing."""
from __future__ import annotations

import html

from .cells import num

#: verdict -> (symbol, css class); the word is the verdict itself, so the cell reads without its colour.
MARKS = {"validated": ("\u2714", "v-ok"), "not validated": ("\u2718", "v-no"), "input": ("\u25c6", "v-input"),
         "stale": ("\u26a0", "v-stale"), "not computed": ("\u2013", "v-none")}
#: Colour-blind-safe fills (Okabe-Ito light tints) behind the symbol and the word.
CSS = """table.matrix{table-layout:fixed;width:100%} table.matrix td{font-size:12px}
table.matrix td.v-ok{background:#d6ebff} table.matrix td.v-no{background:#ffe2c4} table.matrix td.v-input{background:#eee}
table.matrix td.v-stale{background:#f3e6f7} table.matrix td.v-none{color:#666}
.mark{font-weight:bold;white-space:nowrap} .headline{font-size:16px;border-left:6px solid #0072b2;padding:6px 10px;background:#f4f8fb}
table.matrix details summary{cursor:pointer;color:#555}"""


def _cell(row: dict, fid: str, c: dict) -> str:
    sym, cls = MARKS.get(c["verdict"], ("?", ""))
    unit = c.get("unit") or ""
    lines = []
    if c.get("E") is not None:
        lines.append(f"E = {num(c['E'], 3, unit)}")
        if c.get("u_val") is not None:
            lines.append(f"u_val = {num(c['u_val'], 3, unit)}")
        if c.get("seed_split"):
            lines.append("the seeds split: " + ", ".join(num(x, 3) for x in c.get("per_seed") or []) + f" {unit}")
    elif c.get("S") is not None and c.get("checks"):
        lines.append(f"{c['held']} of {c['checks']} hold")
        lines.append(f"worst margin {num(c['S'], 3, unit)}")
    why = "; ".join(x for x in (c.get("note"), c.get("source")) if x)
    return (f"<td class=\"{cls}\" data-row=\"{html.escape(row['id'])}\" data-fidelity=\"{html.escape(fid)}\" "
            f"data-verdict=\"{html.escape(c['verdict'])}\"><span class=\"mark\">{sym} {html.escape(c['verdict'])}</span>"
            + "".join(f"<br>{html.escape(x)}" for x in lines)
            + (f"<details><summary>why</summary>{html.escape(why)}</details>" if why else "") + "</td>")


def section(matrix: dict | None) -> str:
    """The matrix's section: the headline, the table, the key to its symbols."""
    if not matrix:
        return ("<h2 id=\"matrix\">Validation matrix</h2><p class=\"headline\">This run's summary.json holds no "
                "validation matrix: what is validated is not computed.</p>")
    head = "".join(f"<th>{html.escape(f['title'])}</th>" for f in matrix["fidelities"])
    rows = []
    for r in matrix["rows"]:
        ref = (f"{num(r['D'], 4, r['unit'])} ± {num(r['u_D'], 3, r['unit'])}" if r.get("D") is not None
               else "a check")
        rows.append(f"<tr><td><b>{html.escape(r['quantity'])}</b><br><small>{html.escape(ref)} ({html.escape(r['kind'])}, "
                    f"Sec. {html.escape(r['section'])})</small></td>"
                    + "".join(_cell(r, f["id"], r["cells"][f["id"]]) for f in matrix["fidelities"]) + "</tr>")
    key = " &middot; ".join(f"{MARKS[v][0]} {html.escape(v)}" for v in matrix["verdicts"] if v in MARKS)
    return (f"<h2 id=\"matrix\">Validation matrix: what is and is not validated</h2>"
            f"<p class=\"headline\"><b>{html.escape(matrix['headline'])}</b></p>"
            f"<table class=\"matrix\"><tr><th>published quantity (D ± u_D)</th>{head}</tr>{''.join(rows)}</table>"
            f"<p class=\"meta\">{key}. {html.escape(matrix['rule'])}; E = S - D in the quantity's unit (points of "
            "R_T for R_T). <i>input</i>: the fidelity is built from that point, so agreeing with it validates "
            "nothing. <i>stale</i>: the archive it comes from says the code or scene changed since it ran.</p>")
