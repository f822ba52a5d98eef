"""The one check of where a file the user names may be written: its nearest existing ancestor."""
from __future__ import annotations

import os
from pathlib import Path


def unwritable_ancestor(path: Path) -> Path | None:
    """The nearest existing ancestor of path when it is not a folder this process can write in, else None
    (nothing is created)."""
    ancestor = Path(path).parent
    while not ancestor.exists():
        ancestor = ancestor.parent
    if not ancestor.is_dir() or not os.access(ancestor, os.W_OK | os.X_OK):
        return ancestor
    return None
