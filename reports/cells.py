"""The report's building blocks: numbers with sensible digits, table cells (an empty one says why), tables,
embedded figures, the labels of statuses, fidelities and published points."""
from __future__ import annotations

import base64
import html
import math
from pathlib import Path

STYLE = {"rft": dict(color="C0", ls="--", label="RFT"), "dem": dict(color="C3", ls="-", label="DEM (LIGGGHTS)"),
         "fmu": dict(color="C2", ls=":", lw=2.5, label="FMU (fmpy co-simulation)")}
FIDELITY_NAMES = {"rft": "RFT (rft_model)", "dem": "DEM (LIGGGHTS)", "fmu": "FMU (fmpy co-simulation)"}
KIND_LABEL = {"experiment": "experiment", "paper-DEM": "the paper's DEM", "paper-RFT": "the paper's RFT"}
STATUS_TEXT = {"pass": "pass", "fail": "FAIL", "known-fail": "known failure", "error": "ERROR",
               "unexpected-pass": "UNEXPECTED PASS"}
#: The plural of each status's label, for counts ("6 known failures", "1 pass").
STATUS_PLURAL = {"pass": "passes", "fail": "FAILS", "known-fail": "known failures", "error": "ERRORS",
                 "unexpected-pass": "UNEXPECTED PASSES"}
EXIT_TEXT = {0: "every gate passed or is a known failure", 1: "a gate failed or a figure regressed",
             2: "bad input", 3: "a simulation failed or a gate has no figure"}


# --- numbers and cells ------------------------------------------------------------------------------------
def count(n: int, status: str) -> str:
    """n with the status's label, singular or plural: "1 pass", "6 known failures"."""
    return f"{n} {STATUS_TEXT.get(status, status) if n == 1 else STATUS_PLURAL.get(status, status)}"


def plural(n: int, one: str, many: str | None = None) -> str:
    return f"{n} {one if n == 1 else (many or one + 's')}"


def duration(s) -> str:
    """A wall time a reader takes in at once: 12.3 s, 4.5 min, 16.5 h ('' for a missing one)."""
    if s is None or isinstance(s, bool) or not isinstance(s, (int, float)) or not math.isfinite(s):
        return ""
    if s < 120:
        return f"{s:.3g} s"
    if s < 7200:
        return f"{s / 60:.3g} min"
    return f"{s / 3600:.3g} h"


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


def img(path: Path, alt: str) -> str:
    if not path.exists():
        return f"<p class=\"empty\">(figure {html.escape(path.name)} was not drawn)</p>"
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    return f"<figure><img alt=\"{html.escape(alt)}\" src=\"data:image/png;base64,{data}\"><figcaption>{html.escape(alt)}</figcaption></figure>"


def ref_label(p: dict) -> str:
    tol = f" ± {num(p['u_D'])}" if p.get("u_D") is not None else ""
    return f"{num(p['D'])}{tol} {p['unit']} ({KIND_LABEL.get(p['kind'], p['kind'])}, Sec. {p['section']})"


def table(head: list[str], rows: list[str], cls: str = "") -> str:
    h = "".join(f"<th>{html.escape(c)}</th>" for c in head)
    return f"<table class=\"{cls}\"><tr>{h}</tr>{''.join(rows)}</table>"
