"""The output folder (``--out``): never a folder the harness did not write, replaced whole.

``--out`` must be absent, an empty folder, or a folder this harness wrote before: its marker file
(MARKER) lists every path the harness put there, and a folder holding anything else is refused before
anything runs, and left untouched.  The new folder is built beside it and swapped in with one atomic
rename (Linux renameat2 RENAME_EXCHANGE where the C library has it), then the old one is removed; an
empty folder the user made is filled in place rather than replaced.  The folder is left mode 0755.
"""
from __future__ import annotations

import ctypes
import json
import os
import shutil
from pathlib import Path

from validation.paths import REPO
from validation.records.folders import unwritable_ancestor

MARKER = ".burrower-validation"
#: The output folder's mode: everyone may read it, only its owner write.
MODE = 0o755
_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


class OutputError(ValueError):
    """An --out that the harness refuses (the message says why and what is allowed)."""


def _listing(folder: Path) -> set[str]:
    out = set()
    for root, dirs, files in os.walk(folder):
        rel = Path(root).relative_to(folder)
        for n in dirs + files:
            out.add(str(rel / n) if str(rel) != "." else n)
    return out


def check_out(out: Path) -> Path:
    """The resolved --out if the harness may write it (OutputError naming the reason otherwise)."""
    given = str(out)
    out = Path(out)
    if out.is_symlink():
        raise OutputError(f"--out {given!r} is a symbolic link; give a real folder")
    res = out.resolve()
    cwd = Path.cwd().resolve()
    if res == cwd or res in cwd.parents:
        raise OutputError(f"--out {given!r} is the current folder or holds it; give a new or empty subfolder")
    if res == REPO or res in REPO.parents:
        raise OutputError(f"--out {given!r} is the checkout or holds it; give a new or empty subfolder")
    if REPO / ".git" in (res, *res.parents):
        raise OutputError(f"--out {given!r} is inside the checkout's .git")
    ancestor = unwritable_ancestor(res)
    if ancestor is not None:
        raise OutputError(f"--out {given!r}: cannot write in {str(ancestor)!r}")
    if not res.exists():
        return res
    if not res.is_dir():
        raise OutputError(f"--out {given!r} exists and is not a folder")
    entries = _listing(res)
    if not entries:
        return res
    marker = res / MARKER
    if not marker.is_file():
        raise OutputError(f"--out {given!r} holds files this harness did not write (no {MARKER} marker); "
                          "give a new or empty folder")
    try:
        known = set(json.loads(marker.read_text())["files"])
    except (OSError, ValueError, KeyError, TypeError):
        raise OutputError(f"--out {given!r}: its {MARKER} marker is unreadable; give a new or empty folder") from None
    foreign = sorted(entries - known - {MARKER})
    if foreign:
        raise OutputError(f"--out {given!r} holds {foreign[0]!r}, which this harness did not write; move it away "
                          "or give another folder")
    return res


def write_marker(folder: Path):
    """List everything in folder in its marker (so that the next run may replace exactly that)."""
    files = sorted(_listing(folder) - {MARKER})
    (folder / MARKER).write_text(json.dumps({"written_by": "python -m validation run (burrower validation suite); "
                                             "the next run replaces this folder", "files": files}, indent=0) + "\n")


def _exchange(a: Path, b: Path) -> bool:
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        fn = libc.renameat2
    except (OSError, AttributeError):
        return False
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    return fn(_AT_FDCWD, os.fsencode(str(a)), _AT_FDCWD, os.fsencode(str(b)), _RENAME_EXCHANGE) == 0


def publish(tmp: Path, out: Path):
    """Put the finished folder tmp at out (checked by check_out before the run), readable by others (mode
    0755, as a web server serving it needs; the temporary folder was made 0700)."""
    write_marker(tmp)
    os.chmod(tmp, MODE)
    if not out.exists():
        os.replace(tmp, out)
        return
    if not any(out.iterdir()):                     # the user's empty folder: filled, not replaced
        for p in sorted(tmp.iterdir(), key=lambda p: p.name == MARKER):
            os.replace(p, out / p.name)
        tmp.rmdir()
        return
    check_out(out)                                 # still only ours (nothing was added while we ran)
    if _exchange(tmp, out):                        # one atomic swap; tmp now holds the old folder
        shutil.rmtree(tmp, ignore_errors=True)
        return
    old = tmp.with_name(tmp.name + "-old")
    os.replace(out, old)
    os.replace(tmp, out)
    shutil.rmtree(old, ignore_errors=True)
