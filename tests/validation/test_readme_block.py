"""The one README block replacer (rft_model.readme_block) that the three generated README tables share."""
import pytest

from rft_model.readme_block import ReadmeBlock, ReadmeBlockMissing


def test_write_replaces_only_the_block_and_reports_a_change(tmp_path):
    readme = tmp_path / "README.md"
    readme.write_text("head\n<!-- t -->\nold\n<!-- /t -->\ntail <!-- u -->x<!-- /u -->\n")
    block = ReadmeBlock("t")
    assert block.write(readme, "new\nrows\n") is True
    assert readme.read_text() == "head\n<!-- t -->\nnew\nrows\n<!-- /t -->\ntail <!-- u -->x<!-- /u -->\n"
    assert block.read(readme) == "new\nrows"
    assert block.write(readme, "new\nrows") is False
    assert not (tmp_path / "README.md.tmp").exists()


@pytest.mark.parametrize("text", ["no markers\n", "<!-- /t --> end before begin <!-- t -->\n", "<!-- t --> no end\n"])
def test_a_missing_block_is_refused_and_the_file_is_untouched(tmp_path, text):
    readme = tmp_path / "README.md"
    readme.write_text(text)
    with pytest.raises(ReadmeBlockMissing, match="<!-- t --> ... <!-- /t -->"):
        ReadmeBlock("t").write(readme, "rows")
    assert readme.read_text() == text
