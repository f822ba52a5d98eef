"""README.md's generated blocks (validation.records.readme): the block replacer, and ``python -m validation
readme --check`` agreeing with the repository's README and failing, naming the block, on a changed digit.

Each --check run makes every block's text from today's data (the prediction table in full: about two
minutes on a shared two-core machine), so the copies with a changed digit are checked in one run.
"""
from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from validation.records.readme import (
    ReadmeBlock,
    ReadmeBlockMissing,
    differing,
    rewrite,
)

REPO = Path(__file__).resolve().parents[2]
BLOCKS = ("dem-check-table", "prediction-table", "dem-reference-table", "hybrid-archive-table",
          "hybrid-study-table", "claims")


def _readme(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "validation", "readme", *args], capture_output=True, text=True,
                          cwd=REPO, timeout=1200)


def test_write_replaces_only_the_block_and_reports_a_change(tmp_path):
    readme = tmp_path / "README.md"
    readme.write_text("head\n<!-- t -->\nold\n<!-- /t -->\ntail <!-- u -->x<!-- /u -->\n")
    block = ReadmeBlock("t")
    assert block.write(readme, "new\nrows\n") is True
    assert readme.read_text() == "head\n<!-- t -->\nnew\nrows\n<!-- /t -->\ntail <!-- u -->x<!-- /u -->\n"
    assert block.read(readme) == "new\nrows"
    assert block.write(readme, "new\nrows") is False
    assert [p.name for p in tmp_path.iterdir()] == ["README.md"]


@pytest.mark.parametrize("text", ["no markers\n", "<!-- /t --> end before begin <!-- t -->\n", "<!-- t --> no end\n"])
def test_a_missing_block_is_refused_and_the_file_is_untouched(tmp_path, text):
    readme = tmp_path / "README.md"
    readme.write_text(text)
    with pytest.raises(ReadmeBlockMissing, match="<!-- t --> ... <!-- /t -->"):
        ReadmeBlock("t").write(readme, "rows")
    assert readme.read_text() == text
    assert differing(readme, {"t": "rows"}) == [("t", f"{readme} has no <!-- t --> ... <!-- /t --> block")]


def test_rewrite_writes_every_block_at_once_and_check_names_what_differs(tmp_path):
    readme = tmp_path / "README.md"
    readme.write_text("<!-- a -->\n1\n<!-- /a -->\n<!-- b -->\n2\n<!-- /b -->\n")
    texts = {"a": "1", "b": "3"}
    assert differing(readme, texts) == [("b", "differs from what its data gives today")]
    assert rewrite(readme, texts) == ["b"] and differing(readme, texts) == []
    assert rewrite(readme, texts) == []


def test_every_block_of_the_repository_readme_is_its_data_today():
    assert set(BLOCKS) <= set(re.findall(r"<!-- ([a-z-]+) -->", (REPO / "README.md").read_text()))
    p = _readme("--check")
    assert p.returncode == 0, p.stdout + p.stderr
    assert "every generated block agrees" in p.stdout


def _one_digit_changed(text: str, name: str) -> str:
    """text with the last digit inside block ``name`` changed (d -> d + 1 mod 10)."""
    a = text.index(f"<!-- {name} -->") + len(f"<!-- {name} -->")
    b = text.index(f"<!-- /{name} -->")
    i = max(j for j in range(a, b) if text[j].isdigit())
    return text[:i] + str((int(text[i]) + 1) % 10) + text[i + 1:]


def test_check_fails_naming_the_block_whose_digit_changed(tmp_path):
    text = (REPO / "README.md").read_text()
    copies = {}
    for name in BLOCKS:
        copies[name] = tmp_path / name / "README.md"
        copies[name].parent.mkdir()
        copies[name].write_text(_one_digit_changed(text, name))
    p = _readme("--check", "--readme", *map(str, copies.values()))
    assert p.returncode == 1, p.stdout + p.stderr
    named = {name: [ln for ln in p.stdout.splitlines() if ln.startswith(f"{path}:")] for name, path in copies.items()}
    assert named == {name: [f"{copies[name]}: block {name}: differs from what its data gives today"]
                     for name in BLOCKS}
    assert all(path.read_text() == _one_digit_changed(text, name) for name, path in copies.items())   # nothing written
