"""The validation matrix the report opens with (validation.analysis.matrix, rendered by reports.matrix), on the
quick suite's own run: its cells on the page and in the JUnit XML equal summary.json's; the R_T rows are "not
validated" while |E| > u_val, with E recomputed here from the scenes' own figures (never typed in)."""
from __future__ import annotations

import copy
import html
import json
import re
import xml.etree.ElementTree as ET

import pytest

from validation.analysis.matrix import RT_ROWS, validation_matrix
from validation.records.junit import matrix_message

pytestmark = [pytest.mark.dem, pytest.mark.fmu]
CELL = re.compile(r'<td class="[^"]*" data-row="([^"]+)" data-fidelity="([^"]+)" data-verdict="([^"]+)">'
                  r'<span class="mark">\S+ ([^<]+)</span>')


@pytest.fixture(scope="module")
def run(quick_run):
    base, p, _ = quick_run
    assert p.returncode == 0, p.stdout + p.stderr
    out = base / "out"
    return json.loads((out / "summary.json").read_text()), (out / "index.html").read_text(), base / "junit.xml"


def test_the_page_opens_with_the_matrix_and_its_cells_equal_summary_json(run):
    s, raw, _ = run
    m = s["validation_matrix"]
    want = {(r["id"], f["id"]): r["cells"][f["id"]]["verdict"] for r in m["rows"] for f in m["fidelities"]}
    shown = {(row, fid): (verdict, word) for row, fid, verdict, word in CELL.findall(raw)}
    assert set(shown) == set(want) and len(want) == 8 * 5
    for k, v in want.items():
        assert shown[k] == (v, v), k          # the word on the page is the verdict, beside its symbol
    # the matrix and its headline come first; the exit status and the gates after it
    assert raw.index('id="matrix"') < raw.index(html.escape(m["headline"])) < raw.index("Exit status") \
        < raw.index("<h2>Gates") < raw.index('id="sanity"')
    assert 'class="pass"' not in raw[:raw.index('id="verdicts"')]      # no green banner over the matrix


def test_the_rt_rows_are_not_validated_while_E_is_beyond_u_val(run):
    s, _, _ = run
    rows = {r["id"]: r for r in s["validation_matrix"]["rows"]}
    scenes = s["scenes"]
    judged = 0
    for s_mm, rid in RT_ROWS.items():
        cells = rows[rid]["cells"]
        # E recomputed from the scenes' own figures, here
        rft = scenes["rft_predictions"]["metrics"]["published_points"][rid]
        assert cells["rft_paper"]["E"] == pytest.approx(rft["S"]["rft"] - rft["D"])
        burrow = next(e for n, e in scenes.items() if e["kind"] == "burrow"
                      and rid in e["metrics"]["published_points"]
                      and "mobilisation" not in e["metrics"]["published_points"][rid].get("note", ""))
        fmu = burrow["metrics"]["published_points"][rid]
        assert cells["fmu"]["E"] == pytest.approx(fmu["S"]["fmu"] - fmu["D"])
        dist = scenes["rft_predictions"]["metrics"]["prediction_table"]["seed_distributions"]["dem_calibrated"][
            f"45-FJ_{s_mm:.0f}mm"]
        assert cells["rft_calibrated"]["E"] == pytest.approx(sum(dist["per_seed_pct"]) / dist["n"] - dist["D_pct"])
        for fid, c in cells.items():
            if c["E"] is None:
                continue
            judged += 1
            if abs(c["E"]) > c["u_val"]:
                assert c["verdict"] in ("not validated", "stale"), (rid, fid, c)
            elif c.get("seed_split"):
                assert c["verdict"] == "not validated", (rid, fid, c)
    assert judged >= 6
    assert "R_T is validated by no fidelity" in s["validation_matrix"]["headline"] or any(
        rows[r]["cells"][f]["verdict"] == "validated" for r in RT_ROWS.values() for f in rows[r]["cells"])


def test_the_junit_xml_carries_the_same_cells(run):
    s, _, junit = run
    m = s["validation_matrix"]
    suite = next(x for x in ET.parse(junit).getroot().iter("testsuite") if x.get("name") == "validation matrix")
    titles = {f["id"]: f["title"] for f in m["fidelities"]}
    want = {(titles[fid], r["quantity"]): c for r in m["rows"] for fid, c in r["cells"].items()
            if c["verdict"] != "not computed"}
    got = {(c.get("classname"), c.get("name")): c for c in suite.iter("testcase")}
    assert set(got) == set(want)
    for k, c in want.items():
        skip = got[k].find("skipped")
        if c["verdict"] == "validated":
            assert skip is None, k
        else:
            assert skip.get("message") == matrix_message(c) and skip.get("message").startswith(c["verdict"]), k
    assert suite.find("properties/property").get("value") == m["headline"]


def test_the_matrix_says_what_the_scenes_give_and_nothing_more(run):
    """On the run's own entries: a scene taken away makes its cells "not computed"; seeds that split keep the
    calibrated R_T "not validated" even where the mean is within u_val; a stale DEM archive makes the DEM cells
    "stale"."""
    s, _, _ = run
    entries = s["scenes"]
    without = {n: e for n, e in entries.items() if e["kind"] != "rft-predictions"}
    m = {r["id"]: r["cells"] for r in validation_matrix(without)["rows"]}
    for rid in RT_ROWS.values():
        assert m[rid]["rft_calibrated"]["verdict"] == "not computed"
    assert m["order_fig12"]["rft_paper"]["verdict"] == "not computed"
    # the seeds' mean moved onto the robot's R_T: with the seeds split it still does not validate
    moved = copy.deepcopy(entries)
    d = moved["rft_predictions"]["metrics"]["prediction_table"]["seed_distributions"]["dem_calibrated"]["45-FJ_100mm"]
    d["E_mean_pct"], d["seed_split"] = 0.0, True
    c = {r["id"]: r["cells"] for r in validation_matrix(moved)["rows"]}[RT_ROWS[100.0]]["rft_calibrated"]
    assert c["verdict"] == "not validated"
    d["seed_split"] = False
    c = {r["id"]: r["cells"] for r in validation_matrix(moved)["rows"]}[RT_ROWS[100.0]]["rft_calibrated"]
    assert c["verdict"] == "validated"
    stale = copy.deepcopy(entries)
    stale["dem_reference"]["metrics"]["stale_runs"] = 3
    m = {r["id"]: r["cells"] for r in validation_matrix(stale)["rows"]}
    assert {m[r]["dem"]["verdict"] for r in ("open_distance_45FJ_mm", "theta_min_FJ_deg")} == {"stale"}
