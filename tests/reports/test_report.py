"""The validation report of ``python -m validation run quick``, parsed: self-contained, every scene and
figure on it, the verdict table equal to summary.json, no JSON dump, no 'nan', each reference's sentence."""
from __future__ import annotations

import json
import re
from html.parser import HTMLParser

import pytest

from reports.scene_report import STATUS_TEXT, num

pytestmark = [pytest.mark.dem, pytest.mark.fmu]


class Page(HTMLParser):
    """Tags with their attributes, the text, and the tables as rows of cell texts."""

    def __init__(self):
        super().__init__()
        self.tags, self.text, self.tables = [], [], []
        self._cell = None
        self._row = None
        self.section_ids = []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        self.tags.append((tag, a))
        if tag == "section" and "id" in a:
            self.section_ids.append(a["id"])
        if tag == "table":
            self.tables.append([])
        elif tag == "tr":
            self._row = []
        elif tag in ("td", "th"):
            self._cell = []

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None:
            self._row.append("".join(self._cell).strip())
            self._cell = None
        elif tag == "tr" and self._row is not None:
            self.tables[-1].append(self._row)
            self._row = None

    def handle_data(self, data):
        self.text.append(data)
        if self._cell is not None:
            self._cell.append(data)


@pytest.fixture(scope="module")
def report(quick_run):
    base, p, _ = quick_run
    assert p.returncode == 0, p.stdout + p.stderr
    out = base / "out"
    raw = (out / "index.html").read_text()
    page = Page()
    page.feed(raw)
    return json.loads((out / "summary.json").read_text()), page, raw


def test_the_page_needs_nothing_outside_itself(report):
    _, page, raw = report
    for tag, a in page.tags:
        for attr in ("src", "href"):
            v = a.get(attr)
            if v is None:
                continue
            assert v.startswith("#") or v.startswith("data:"), f"<{tag} {attr}={v[:60]!r}> points outside the page"
        assert not (tag == "link" or (tag == "script" and "src" in a))
    assert not re.search(r"url\((?!data:)", raw)


def test_verdicts_come_after_the_matrix_and_equal_summary_json(report):
    s, page, raw = report
    assert raw.index('id="matrix"') < raw.index("Verdicts") < raw.index("Gates") < raw.index("Provenance") \
        < raw.index("<h2>Scenes")
    assert page.tables[0][0][0] == "published quantity (D ± u_D)"          # the matrix (tests/reports/test_matrix.py)
    tables = page.tables[1:]
    verdicts = tables[0]
    assert verdicts[0][:2] == ["scene", "status"]
    shown = {r[0]: r[1] for r in verdicts[1:]}
    assert shown == {n: STATUS_TEXT[e["status"]] for n, e in s["scenes"].items()}
    # the validation gates, then the sanity checks apart (validation.spec.gates.GATE_KINDS)
    assert raw.index("<h2>Gates") < raw.index('<h2 id="sanity">Sanity checks') < raw.index("Provenance")
    for table_at, kind in ((1, "validation"), (2, "sanity")):
        want = [(n, g["metric"], STATUS_TEXT[g["verdict"]]) for n, e in s["scenes"].items() for g in e["gates"]
                if g.get("kind", "validation") == kind]
        assert want and [(r[0], r[1], r[4]) for r in tables[table_at][1:]] == want, kind


def test_every_scene_and_figure_is_on_the_page(report):
    s, page, _ = report
    assert [i for i in page.section_ids if i.startswith("scene-")] == [f"scene-{n}" for n in s["scenes"]]
    imgs = [a for t, a in page.tags if t == "img"]
    assert all(a["src"].startswith("data:image/png;base64,") and len(a["src"]) > 5000 for a in imgs)
    alts = " ".join(a.get("alt", "") for a in imgs)
    for n, e in s["scenes"].items():
        if e["kind"] not in ("rft-predictions", "dem-reference"):
            assert f"{n}: every fidelity and every reference" in alts
    if "dem_reference" in s["scenes"]:            # its figures are the archived reference set's section
        assert "theta(x) of every pour of the reference cases" in alts
        assert "against the ratio of joint gap to grain size" in alts
    for fig in ("Fig. 11", "Fig. 10", "Fig. 12", "Fig. 13 A"):
        assert fig in alts


def test_no_json_dump_no_nan_and_numbers_with_sensible_digits(report):
    _, page, raw = report
    text = " ".join(page.text)
    assert "<pre" not in raw and '{"' not in text
    assert not re.search(r"\bnan\b", text, re.IGNORECASE)
    long_floats = re.findall(r"\d+\.\d{7,}", text)
    assert not long_floats, long_floats[:5]


def test_each_published_point_is_shown_with_its_sentence(report):
    s, page, _ = report
    text = " ".join(page.text)
    for r in s["published_references"]:
        assert r["sentence"] in text, r["id"]


def test_the_reversal_zoom_and_the_lab_references_are_reported(report):
    s, page, raw = report
    rev = s["scenes"]["45FJ_reversal_tiny"]["metrics"]["comparison"]["reversal"]
    text = " ".join(page.text)
    assert num(rev["E_at_reversal"], 3, "N") in text and num(rev["mean_abs_E_in_window"], 3, "N") in text
    lab = s["scenes"]["45FJ_lab_synthetic"]["metrics"]["lab_references"]
    assert set(lab) == {"45FJ_video_synthetic", "45FJ_force_synthetic"}
    assert "(synthetic)" in text
    for w in s["scenes"]["45FJ_reversal_tiny"]["metrics"].get("warnings", []):
        assert w in text


def test_provenance_names_commit_machine_versions_and_the_fmu_token(report):
    s, page, _ = report
    prov = s["history"]["provenance"]
    rows = {r[0]: r[1] for t in page.tables for r in t if len(r) == 2}
    assert prov["commit"] in rows["commit"]
    assert rows["machine"] == prov["machine"] and rows["liggghts"] == prov["versions"]["liggghts"]
    assert prov["fmu_tokens"]["fmi2"] and rows["FMU instantiation token (fmi2)"] == prov["fmu_tokens"]["fmi2"]


def test_the_prediction_table_is_the_scenes_and_the_dem_check_section_is_there(report):
    """The report shows the prediction table cell for cell as the scene's metrics hold it (rft_model.prediction
    formats both), its calibrated columns a note until the calibration is fitted, and the DEM check's section."""
    from rft_model import prediction
    s, page, raw = report
    block = s["scenes"]["rft_predictions"]["metrics"]["prediction_table"]
    head, rows = prediction.grid(prediction.from_metrics(block))
    shown = [t for t in page.tables if t and t[0] == head]
    assert len(shown) == 1 and shown[0][1:] == rows
    if not block["calibration"]["fitted"]:
        assert all(r[2 + list(prediction.LAWS).index("dem_calibrated")] == block["calibration"]["note"] for r in rows)
    assert "DEM check of the calibrated law" in raw
