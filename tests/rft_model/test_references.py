"""The published points as one checked data set (rft_model.references), and no stray copy of them.

Every published number lives in rft_model/references.py; code and data files import it.  The search
below reads every tracked code and data file (Python through its tokens: numbers, strings and comments;
C, JSON, decks and make files as text) for the published values, in the paper's unit and in SI.
Documentation pages (README.md, docs/, readme.md) quote the paper for readers and are not searched.
"""
from __future__ import annotations

import io
import math
import re
import subprocess
import tokenize
from pathlib import Path

import pytest

from rft_model import designs as D
from rft_model import references as R

ROOT = Path(__file__).resolve().parents[2]
HOME = {"rft_model/references.py", "tests/rft_model/test_references.py"}   # the data, and this test's planted copies
#: Values that are also everyday numbers of this code (a stroke of 100 mm, a 10 mm mobilisation length,
#: 5 cycles, 45 deg designs ...): searched for only where written with their unit as the paper does.
_EVERYDAY = {0.0, 5.0, 8.0, 10.0, 20.0, 30.0, 40.0, 45.0, 70.0, 90.0, 100.0, 150.0}
#: (file, text on the line) -> why a hit there is not a copy of a published point.
ALLOWED = {
    ("liggghts_inputs/in.bed", "see README on the 3.5 cm depth"): "the DEM bed depth of Sec. 3.3.2, not a period",
    ("tests/fmu/test_parity.py", "np.sin(2 * np.pi * t / 2.3)"): "an arbitrary period of a test signal",
    ("tests/fixtures/dem_calibrated_synthetic.json", "2.3,"): "the synthetic penetrating force constant c0, N",
    ("validation/plans/calibration.json", "legs 10/70/40/20/40 mm"): "the reversal matrix's leg lengths (a plan)",
    ("validation/plans/domain-study.json", "then 20 mm (5 d, 1.0 h) and 40 mm (10 d, 2.0 h)"):
        "the domain study's floor depths and its cost in hours (a plan)",
    ("validation/plans/domain-study.json", "the baseline's 45 mm (11 d, 1.5 l)"): "the baseline bed's end clearance",
    ("validation/plans/domain-study.json", "floor 40 mm below the foot's bottom edge"): "a domain case's floor",
    ("validation/plans/burrower/tiny.json", "a 45 mm body"): "the tiny test burrower's body length (a choice)",
    ("validation/spec/burrower.py", "a 45 mm body"): "the tiny test burrower's body length (a choice)",
    ("tests/dem/test_sensitivity.py", "A synthetic two-leg table (made up here"): "a synthetic table's leg lengths",
    ("validation/plans/domain-study.json", "the baseline's 45 mm, 11 d, 1.5 l"): "the baseline bed's end clearance",
}


def _value_points():
    return [r for r in R.REFERENCES.values() if r.form in ("value", "statement") and r.value is not None]


def _numbers():
    """Published values as they would be typed in code: the paper's unit and SI."""
    out = {}
    for r in _value_points():
        if r.value in _EVERYDAY or r.unit in ("cycles", "Hz"):
            continue
        for v in (r.value, r.si):
            out[round(v, 12)] = r.id
    return out


def _text_patterns():
    """Published values written with their unit, as in the paper's sentences."""
    pats = []
    for r in _value_points():
        if r.unit in ("mm", "deg", "s", "%", "m") and r.value not in (5.0, 10.0, 20.0, 30.0, 100.0):
            num = re.escape(f"{r.value:g}")
            unit = {"mm": r"mm(?!/)", "deg": r"(?:deg|°)", "s": r"s\b", "%": r"%", "m": r"m\b"}[r.unit]
            pats.append((re.compile(rf"(?<![\w.]){num}\s*{unit}"), r.id))
    pats.append((re.compile(r"(?<![\w.])46\.8|(?<![\w.])26\.8|0\.383|0\.083"), "R_T / distances, Sec. 4.3"))
    return pats


def _tracked():
    p = subprocess.run(["git", "-C", str(ROOT), "ls-files"], capture_output=True, text=True, check=True)
    files = [f for f in p.stdout.split() if f not in HOME]
    return [f for f in files if (ROOT / f).is_file()]


def _is_doc(f: str) -> bool:
    return f.endswith(".md") or f.startswith("docs/")


def _hits_python(f: str, text: str):
    nums, pats = _numbers(), _text_patterns()
    lines = text.splitlines()
    for tok in tokenize.generate_tokens(io.StringIO(text).readline):
        line = lines[tok.start[0] - 1] if tok.start[0] - 1 < len(lines) else ""
        if tok.type == tokenize.NUMBER:
            try:
                v = round(float(tok.string.replace("_", "")), 12)
            except ValueError:
                continue
            if v in nums:
                yield tok.start[0], line, nums[v]
        elif tok.type in (tokenize.STRING, tokenize.COMMENT) or tok.type == getattr(tokenize, "FSTRING_MIDDLE", -1):
            for pat, rid in pats:
                if pat.search(tok.string):
                    yield tok.start[0], line, rid


def _hits_text(f: str, text: str):
    nums, pats = _numbers(), _text_patterns()
    num_re = re.compile(r"(?<![\w.])\d+\.\d+(?:[eE][-+]?\d+)?|(?<![\w.])\d+(?![\w.])")
    for i, line in enumerate(text.splitlines(), 1):
        for m in num_re.finditer(line):
            v = round(float(m.group()), 12)
            if v in nums:
                yield i, line, nums[v]
        for pat, rid in pats:
            if pat.search(line):
                yield i, line, rid


def test_no_published_number_is_typed_outside_the_references_module():
    stray = []
    for f in _tracked():
        if _is_doc(f) or not re.search(r"\.(py|c|h|json|mk|sh)$|(^|/)Makefile$|(^|/)in\.\w+$", f):
            continue
        if f.startswith(("fmu/golden/", "rft_model/golden/", "validation/reference-data/", "rft_model/calibration/",
                          "tests/fixtures/plan_cases.json")):
            continue      # generated outputs: the archive and the golden files record the published value they
                          # were computed with; the DEM calibration holds the archive's own legs and angles; the
                          # plan snapshot is the plans' own notes
        text = (ROOT / f).read_text(errors="replace")
        hits = _hits_python(f, text) if f.endswith(".py") else _hits_text(f, text)
        for line_no, line, rid in hits:
            if any(af == f and snippet in line for (af, snippet) in ALLOWED):
                continue
            stray.append(f"{f}:{line_no}: {line.strip()}  [{rid}]")
    assert not stray, "published numbers typed outside rft_model/references.py:\n" + "\n".join(sorted(set(stray)))


def test_the_search_finds_a_planted_copy():
    """The search is not vacuous: a typed 46.8 %, a 0.047 m and '90 mm' in a comment are each found."""
    code = "x = 0.468\ny = 0.047  # open\n# closes after about 90 mm\nz = 90\n"
    found = {ln for ln, _, _ in _hits_python("planted.py", code)}
    assert found == {1, 2, 3}


def test_every_point_has_a_sentence_a_section_a_kind_and_a_tolerance_with_its_source():
    assert len(R.REFERENCES) >= 30
    for r in R.REFERENCES.values():
        assert r.kind in R.KINDS and r.section and len(r.sentence) > 20
        assert r.sentence.replace("...", "").count(". ") == 0, r.id     # one sentence
        if r.form == "value":
            assert r.tolerance is not None and r.tolerance >= 0 and r.tolerance_reason
            assert r.tolerance_source in ("paper", "reading")
        if r.value is not None and r.unit not in ("cycles",) and r.id != "opening_force_agreement_mm":
            assert f"{r.value:g}".rstrip("0").rstrip(".") in r.sentence.replace("≈", "").replace(",", ""), r.id


def test_the_kinds_the_issue_names_are_all_there():
    kinds = {r.kind for r in R.REFERENCES.values()}
    forms = {r.form for r in R.REFERENCES.values()}
    assert kinds == set(R.KINDS) and forms == set(R.FORMS)


def test_lookup_names_the_known_ids():
    with pytest.raises(KeyError, match="open_distance_45FJ_mm"):
        R.published("open_distance_45FJ")
    assert R.value("RT_45FJ_100mm_pct") == 0.468 and R.value("open_distance_45FJ_mm") == 0.047
    assert R.value("theta_min_FJ_deg") == pytest.approx(math.radians(10.0))


def test_the_design_table_reads_the_published_closed_angles_and_distances():
    for d in D.DESIGNS.values():
        assert d.theta_min_deg == pytest.approx(R.theta_min_deg(d.theta_max_deg, d.flexible_joint))
    assert D.DESIGNS["45-FJ"].opening_distance_m == pytest.approx(R.value("open_distance_45FJ_mm"), rel=1e-15)
    assert D.DESIGNS["45-FJ"].closing_distance_m == pytest.approx(R.value("close_distance_45FJ_mm"), rel=1e-15)


def test_the_paper_own_R_T_cross_check_is_the_stated_tolerance():
    """Sec. 4.3: 0.383 m in 8 cycles of 100 mm is 47.9 %, 1.1 points from the stated 46.8 %."""
    rt = R.published("RT_45FJ_100mm_pct")
    own = R.value("distance_45FJ_100mm_m") / (R.published("cycles_45FJ_100mm").value * 0.1) * 100
    assert abs(own - rt.value) == pytest.approx(rt.tolerance, abs=0.05)


def test_no_file_points_outside_the_project():
    bad = []
    for f in _tracked():
        if f == "tests/rft_model/test_references.py":
            continue
        text = (ROOT / f).read_text(errors="replace")
        for pat in ("REFERENCES.md", "ARCHITECTURE.md", "LIGGGHTS-NOTES", "/work/shared", "../shared"):
            if pat in text:
                bad.append(f"{f}: {pat}")
    assert not bad, bad
