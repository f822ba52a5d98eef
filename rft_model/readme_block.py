"""A generated block of README.md: the text between ``<!-- name -->`` and ``<!-- /name -->``.

The README carries several tables generated from archived data (the DEM reference set, the prediction table,
the archived coupled runs). Each generator owns one block; this module is the one place that finds a block,
reads it and rewrites it, whole or not at all (written to a temporary file beside the README, then renamed).
It lives in rft_model, the lowest layer, so that validation/ and reports/ may both import it.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path


class ReadmeBlockMissing(ValueError):
    """The README has no such block (or its markers are out of order)."""


@dataclass(frozen=True)
class ReadmeBlock:
    name: str

    @property
    def begin(self) -> str:
        return f"<!-- {self.name} -->"

    @property
    def end(self) -> str:
        return f"<!-- /{self.name} -->"

    def _span(self, text: str, readme: Path) -> tuple[int, int]:
        a, b = text.find(self.begin), text.find(self.end)
        if a < 0 or b < a:
            raise ReadmeBlockMissing(f"{readme} has no {self.begin} ... {self.end} block")
        return a + len(self.begin), b

    def read(self, readme: Path) -> str:
        """The block's body, stripped of the blank lines around it."""
        text = readme.read_text()
        a, b = self._span(text, readme)
        return text[a:b].strip()

    def write(self, readme: Path, body: str) -> bool:
        """Replace the block's body with ``body``; True when the file changed."""
        text = readme.read_text()
        a, b = self._span(text, readme)
        new = text[:a] + "\n" + body.strip() + "\n" + text[b:]
        if new == text:
            return False
        tmp = readme.with_name(readme.name + ".tmp")
        tmp.write_text(new)
        tmp.replace(readme)
        return True
