"""README.md's generated blocks: the one place that finds, compares and rewrites them.

A block is the text between ``<!-- name -->`` and ``<!-- /name -->``.  Its text is made where its data is (the
CLI hands the generators in, one zero-argument function per block); this module only compares that text with
the README and writes it, the whole file at once or not at all.

    python -m validation readme                    rewrite every generated block
    python -m validation readme --check            exit 1 naming each block that differs from its data
"""
from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from validation.paths import README
from validation.records.atomic import write_text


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

    def body(self, text: str, readme: Path = README) -> str:
        """The block's body in the README's text, stripped of the blank lines around it."""
        a, b = self._span(text, readme)
        return text[a:b].strip()

    def replaced(self, text: str, body: str, readme: Path = README) -> str:
        """The README's text with the block's body replaced by ``body``."""
        a, b = self._span(text, readme)
        return text[:a] + "\n" + body.strip() + "\n" + text[b:]

    def read(self, readme: Path) -> str:
        return self.body(Path(readme).read_text(), readme)

    def write(self, readme: Path, body: str) -> bool:
        """Replace the block's body with ``body``; True when the file changed."""
        return rewrite(readme, {self.name: body}) == [self.name]


def differing(readme: Path, texts: dict[str, str]) -> list[tuple[str, str]]:
    """(block, why) of every block whose README body is not its text today (or that the README lacks)."""
    text, out = Path(readme).read_text(), []
    for name, body in texts.items():
        try:
            if ReadmeBlock(name).body(text, readme) != body.strip():
                out.append((name, "differs from what its data gives today"))
        except ReadmeBlockMissing as e:
            out.append((name, str(e)))
    return out


def rewrite(readme: Path, texts: dict[str, str]) -> list[str]:
    """Replace every named block's body with its text, in one write; the names that changed.
    ReadmeBlockMissing (nothing written) when a block is absent."""
    old = Path(readme).read_text()
    new, changed = old, []
    for name, body in texts.items():
        block = ReadmeBlock(name)
        if block.body(new, readme) != body.strip():
            changed.append(name)
        new = block.replaced(new, body, readme)
    if new != old:
        write_text(Path(readme), new)
    return changed


def main(argv, generators: dict[str, Callable[[], str]]) -> int:
    p = argparse.ArgumentParser(prog="python -m validation readme", description=__doc__.splitlines()[0])
    p.add_argument("--check", action="store_true", help="write nothing; exit 1 naming each block that differs")
    p.add_argument("--readme", type=Path, nargs="+", default=[README], metavar="PATH",
                   help="the README file(s) (default the repository's); the blocks' texts are made once for all")
    a = p.parse_args(argv)
    unreadable = [str(r) for r in a.readme if not Path(r).is_file()]
    if unreadable:
        print(f"{p.prog}: error: no such README: {', '.join(unreadable)}", file=sys.stderr)
        return 2
    texts = {name: make() for name, make in generators.items()}
    status = 0
    for readme in a.readme:
        if a.check:
            for name, why in differing(readme, texts):
                print(f"{readme}: block {name}: {why}")
                status = 1
            continue
        try:
            changed = rewrite(readme, texts)
        except ReadmeBlockMissing as e:
            print(f"{p.prog}: error: {e}; nothing written", file=sys.stderr)
            return 2
        print(f"{readme}: " + (f"rewrote {', '.join(changed)}" if changed else "every generated block up to date"))
    if a.check and status == 0:
        print(f"{', '.join(map(str, a.readme))}: every generated block agrees with its data ({', '.join(texts)})")
    return status
