"""The run as JUnit XML (``run --junit FILE``), the report CI systems read: one testsuite per scene, one testcase
per gate (classname the scene, name the metric).  A known failure is a skipped test with its reason, a failed
or unexpectedly passing gate a failure with the observed value against its bound, a scene whose simulation
failed one error testcase; a figure that drifted against history fails as its own testcase.  The validation
matrix (summary.json's ``validation_matrix``) is one more testsuite, "validation matrix", one testcase per cell a
fidelity computes (classname the fidelity, name the quantity): "validated" passes, any other verdict is skipped
with the verdict, E and u_val as its message (the matrix judges the model, not the run: it never fails a run,
as the report's matrix does not); the headline is the testsuite's property."""
from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

from validation.records.atomic import write_bytes
from validation.records.folders import unwritable_ancestor


def _num(x) -> str:
    return "none" if x is None else f"{x:.6g}" if isinstance(x, float) else str(x)


def _bound(g: dict) -> str:
    v = g["value"]
    shown = f"[{_num(v[0])}, {_num(v[1])}]" if isinstance(v, (list, tuple)) else _num(v)
    return f"{g['op']} {shown}"


def _case(suite: ET.Element, scene: str, name: str, time_s=None) -> ET.Element:
    attrs = {"classname": scene, "name": name}
    if time_s is not None:
        attrs["time"] = f"{time_s:.3f}"
    return ET.SubElement(suite, "testcase", attrs)


def _drift_text(summary: dict, scene: str, figure: str) -> str:
    for row in summary.get("history", {}).get("drift", {}).get(scene, []):
        if row["figure"] == figure:
            return (f"{figure} = {_num(row['now'])} against a baseline of {_num(row['baseline'])} (median of "
                    f"{row['runs']} runs), change {_num(row['change'])} beyond the tolerance {_num(row['tolerance'])}")
    return f"{figure} drifted beyond its tolerance against history"


def document(summary: dict) -> bytes:
    """The JUnit XML of a run's summary (summary.json's dict), as bytes with its declaration."""
    root = ET.Element("testsuites", {"name": f"burrower validation: {summary.get('suite', '')}"})
    totals = {"tests": 0, "failures": 0, "errors": 0}
    for scene, e in summary["scenes"].items():
        suite = ET.SubElement(root, "testsuite", {"name": scene})
        counts = {"tests": 0, "failures": 0, "errors": 0, "skipped": 0}
        if e["status"] == "error":
            case = _case(suite, scene, "simulation", e.get("wall_s"))
            err = ET.SubElement(case, "error", {"type": "SimulationError", "message": e.get("error") or "failed"})
            err.text = (e.get("error") or "") + (f"\nlog: {e['log']}" if e.get("log") else "")
            counts["tests"] += 1
            counts["errors"] += 1
        for g in e.get("gates", []):
            case = _case(suite, scene, g["metric"])
            counts["tests"] += 1
            observed = f"observed {_num(g['observed'])}, bound {_bound(g)}"
            if g["verdict"] == "known-fail":
                skip = ET.SubElement(case, "skipped", {"message": f"known failure: {g.get('known_failure', '')}"})
                skip.text = f"{observed}\n{g.get('why', '')}"
                counts["skipped"] += 1
            elif g["verdict"] in ("fail", "unexpected-pass"):
                what = ("a known failure passed: revisit its reason" if g["verdict"] == "unexpected-pass"
                        else g.get("note") or "the gate does not hold")
                fail = ET.SubElement(case, "failure", {"type": g["verdict"], "message": f"{observed}: {what}"})
                fail.text = g.get("why", "")
                counts["failures"] += 1
        for fig in e.get("regressions", []):
            case = _case(suite, scene, f"history drift: {fig}")
            counts["tests"] += 1
            text = _drift_text(summary, scene, fig)
            # drift fails the run only when history is compared (the nightly suite); otherwise it is reported
            if summary.get("compare_history"):
                ET.SubElement(case, "failure", {"type": "drift", "message": text})
                counts["failures"] += 1
            else:
                ET.SubElement(case, "skipped", {"message": f"not compared with history in this run: {text}"})
                counts["skipped"] += 1
        suite.set("tests", str(counts["tests"]))
        suite.set("failures", str(counts["failures"]))
        suite.set("errors", str(counts["errors"]))
        suite.set("skipped", str(counts["skipped"]))
        if e.get("wall_s") is not None:
            suite.set("time", f"{e['wall_s']:.3f}")
        for k in totals:
            totals[k] += counts[k]
    matrix = summary.get("validation_matrix")
    if matrix:
        counts = _matrix_suite(root, matrix)
        for k in totals:
            totals[k] += counts.get(k, 0)
    for k, v in totals.items():
        root.set(k, str(v))
    if summary.get("wall_s") is not None:
        root.set("time", f"{summary['wall_s']:.3f}")
    ET.indent(root)
    return ET.tostring(root, encoding="utf-8", xml_declaration=True) + b"\n"


def matrix_message(c: dict) -> str:
    """A matrix cell in one line: its verdict, E with u_val, and its note (the JUnit skip message)."""
    unit = f" {c['unit']}" if c.get("unit") else ""
    nums = (f": E = {_num(c['E'])}{unit}, u_val = {_num(c['u_val'])}{unit}" if c.get("E") is not None
            and c.get("u_val") is not None else f": S = {_num(c['S'])}{unit}" if c.get("S") is not None else "")
    return f"{c['verdict']}{nums}" + (f" ({c['note']})" if c.get("note") else "")


def _matrix_suite(root: ET.Element, matrix: dict) -> dict:
    suite = ET.SubElement(root, "testsuite", {"name": "validation matrix"})
    props = ET.SubElement(suite, "properties")
    ET.SubElement(props, "property", {"name": "headline", "value": matrix.get("headline", "")})
    counts = {"tests": 0, "failures": 0, "errors": 0, "skipped": 0}
    for row in matrix["rows"]:
        for f in matrix["fidelities"]:
            c = row["cells"][f["id"]]
            if c["verdict"] == "not computed":
                continue
            case = _case(suite, f["title"], row["quantity"])
            counts["tests"] += 1
            if c["verdict"] != "validated":
                ET.SubElement(case, "skipped", {"message": matrix_message(c)})
                counts["skipped"] += 1
    for k, v in counts.items():
        suite.set(k, str(v))
    return counts


def check_target(path: Path) -> Path:
    """The --junit file if it can be written (a ValueError naming the reason otherwise); nothing is created."""
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"--junit {str(path)!r} is a folder; give a file")
    ancestor = unwritable_ancestor(path)
    if ancestor is not None:
        raise ValueError(f"--junit {str(path)!r}: cannot write in {str(ancestor)!r}")
    return path


def write(path: Path, summary: dict) -> Path:
    """path with the run's JUnit XML, written whole or not at all."""
    return write_bytes(Path(path), document(summary))
