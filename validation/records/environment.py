"""What a run ran on, for its provenance: the machine, the LIGGGHTS package and the FMUs' tokens.
Standard library only; each item is None when it cannot be read (never an error)."""
from __future__ import annotations

import os
import platform
import re
import subprocess
import zipfile
from pathlib import Path

from validation.paths import FMU_PATHS

FMUS = {f"fmi{v}": p for v, p in FMU_PATHS.items()}


def liggghts_version() -> str | None:
    """The Debian package's version of LIGGGHTS (the binary prints none without running)."""
    try:
        p = subprocess.run(["dpkg-query", "-W", "-f=${Version}", "liggghts"], capture_output=True, text=True, timeout=10)
        return p.stdout.strip() or None if p.returncode == 0 else None
    except (OSError, subprocess.SubprocessError):
        return None


def fmu_token(path: Path) -> str | None:
    """The FMU's guid (FMI 2.0) or instantiationToken (FMI 3.0), read from its modelDescription.xml."""
    try:
        with zipfile.ZipFile(path) as z:
            md = z.read("modelDescription.xml").decode("utf-8", "replace")
    except (OSError, KeyError, zipfile.BadZipFile):
        return None
    m = re.search(r'\b(?:guid|instantiationToken)="([^"]+)"', md)
    return m.group(1) if m else None


def environment() -> dict:
    return {"machine": f"{platform.node()} ({platform.machine()}, {os.cpu_count()} cores, {platform.system()} "
                       f"{platform.release()})",
            "liggghts": liggghts_version(),
            "fmu_tokens": {k: fmu_token(p) for k, p in FMUS.items()}}
