"""What shapes an archived result, derived from the code (never a typed list of files), and the one builder
of a record's provenance.

A recipe names an archive's entry points (modules, and the child processes they start) and the data files
they read (decks, C sources).  The files that shape a result are the entry points' transitive project
imports (every ``import`` statement, at module level or in a function) plus those data files; their digest,
with the result's spec, is its provenance hash.  docs/records.md says how an import is resolved.
"""
from __future__ import annotations

import ast
import hashlib
import os
import platform
import re
import subprocess
import time
import zipfile
from dataclasses import dataclass
from functools import lru_cache
from importlib import metadata
from pathlib import Path

from validation.paths import FMU_PATHS, REPO

#: The packages of this project: an import of one of them is followed, any other is the environment's.
PROJECT_PACKAGES = ("validation", "rft_model", "fmu", "reports")
#: Modules that no result depends on for its content, with the reason: the walk neither hashes nor follows
#: them (the files they point at are hashed where a recipe names them as data).
NOT_SHAPING = {"validation.paths": "where files live, not what shapes a result"}
DECKS = ("liggghts_inputs/in.bed", "liggghts_inputs/in.foot", "liggghts_inputs/in.finish")
#: The decks only some DEM runs read, hashed only for those (records.dem_archive.run_code_hash), so that an
#: open-slot run on an ungraded bed keeps its hash when they change: the closed fold's, the graded bed's.
FOLD_DECK, ZONE_DECK = "liggghts_inputs/in.fold", "liggghts_inputs/in.zone"
FMU_SOURCES = ("fmu/src/*.c", "fmu/src/*.h", "fmu/src/signal/*.c", "fmu/src/signal/*.h")


def module_file(module: str, root: Path = REPO) -> Path | None:
    """The file of a project module (a package's __init__.py) in the checkout root, or None."""
    if module.split(".")[0] not in PROJECT_PACKAGES:
        return None
    base = Path(root).joinpath(*module.split("."))
    for p in (base.with_suffix(".py"), base / "__init__.py"):
        if p.is_file():
            return p
    return None


def _module_of(path: Path, root: Path) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


@lru_cache(maxsize=None)
def _imports(path: Path, root: Path, mtime_ns: int, size: int) -> tuple[str, ...]:
    """The project modules one file imports: ``from pkg import name`` is pkg.name when that is a module, else
    pkg (its __init__.py); relative imports resolved against the file's package."""
    module = _module_of(path, root)
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                base = ".".join(anchor + ([base] if base else []))
            for a in node.names:
                sub = f"{base}.{a.name}"
                out.add(sub if module_file(sub, root) else base)
    return tuple(sorted(m for m in out if module_file(m, root)))


def imported_files(entries, root: Path = REPO) -> list[Path]:
    """The files of the entry modules and of every project module they import, transitively."""
    root = Path(root)
    seen: dict[str, Path] = {}
    todo = list(entries)
    while todo:
        m = todo.pop()
        if m in seen or m in NOT_SHAPING:
            continue
        f = module_file(m, root)
        if f is None:
            raise ValueError(f"{m!r} is not a module of this project")
        seen[m] = f
        st = f.stat()
        todo += _imports(f, root, st.st_mtime_ns, st.st_size)
    return sorted(set(seen.values()))


def files_digest(paths, root: Path = REPO) -> str:
    """sha256 over each file's path in the checkout and its bytes, in path order."""
    h = hashlib.sha256()
    for p in sorted(Path(p) for p in paths):
        h.update(str(p.relative_to(root)).encode() + b"\0")
        h.update(p.read_bytes())
    return h.hexdigest()[:16]


@dataclass(frozen=True)
class Recipe:
    """What shapes one kind of archived result: entry modules (with the child processes they start) and data
    files (globs relative to the checkout)."""
    entries: tuple[str, ...]
    data: tuple[str, ...] = ()
    what: str = ""

    def files(self, root: Path = REPO) -> list[Path]:
        data = [p for g in self.data for p in sorted(Path(root).glob(g)) if p.is_file()]
        return sorted(set(imported_files(self.entries, root)) | set(data))

    def digest(self, root: Path = REPO) -> str:
        return files_digest(self.files(root), root)


_COUPLED = ("validation.run.coupled", "validation.run.hybrid_child", "validation.run.hinge", "fmu.build")
#: The one table of recipes: each archive (and cache) names its recipe here.
RECIPES = {
    "dem-run": Recipe(("validation.run.liggghts",), DECKS,
                      "a DEM foot run with the deck's hinge law (archive validation/reference-data/dem)"),
    "dem-run-library": Recipe(("validation.run.liggghts", "validation.run.hinge"), DECKS,
                              "a DEM foot run whose hinge law is stepped from Python (python -m validation.run.hinge)"),
    "dem-facts": Recipe(("validation.analysis.dem_facts", "validation.analysis.dem_studies"), (),
                        "the facts read off an archived DEM table (recomputed, never rerun)"),
    "coupled-run": Recipe(_COUPLED, DECKS + FMU_SOURCES,
                          "a coupled burrower run: the master, its LIGGGHTS child and the FMU built from its sources"),
    "coupled-study": Recipe(("validation.studies.hybrid_study",) + _COUPLED,
                            DECKS + FMU_SOURCES + ("validation/scenes/hybrid-test.json",),
                            "the coupled burrower's stability and step-convergence study"),
    "dem-burrower-run": Recipe(("validation.run.burrower", "validation.run.burrower_child"),
                               ("liggghts_inputs/in.bed", "liggghts_inputs/in.burrower", ZONE_DECK),
                               "a whole-burrower DEM run: both foot pairs in one bed (in.burrower), the quasi-static "
                               "master and its LIGGGHTS child (archive validation/reference-data/dem-burrower)"),
    "calibration": Recipe(("rft_model.dem_fit", "validation.studies.calibration"), (),
                          "the DEM-calibrated force law fitted to the archived calibration runs"),
    "dem-check": Recipe(("validation.studies.dem_check",), (),
                        "the DEM check of the calibrated law, read off its archived runs (records.cache)"),
    "rft-predictions": Recipe(("validation.studies.rft_predictions",), (),
                              "the RFT predictions scene: its tables, the prediction table and its figures "
                              "(records.cache)"),
}


def recipe_digest(name: str, root: Path = REPO) -> str:
    """The digest of what recipe ``name`` derives, in the checkout root (a test passes a copy)."""
    return RECIPES[name].digest(Path(root))


# ---- the environment a result was made in ---------------------------------------------------------------
def _git(*args) -> str | None:
    try:
        p = subprocess.run(["git", "-C", str(REPO), *args], capture_output=True, text=True, timeout=10)
        return p.stdout.strip() if p.returncode == 0 else None
    except (OSError, subprocess.SubprocessError):
        return None


def liggghts_package_version() -> str | None:
    """The Debian package's version of LIGGGHTS (the binary prints none without running)."""
    try:
        p = subprocess.run(["dpkg-query", "-W", "-f=${Version}", "liggghts"], capture_output=True, text=True,
                           timeout=10)
        return (p.stdout.strip() or None) if p.returncode == 0 else None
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


def provenance(**extra) -> dict:
    """The one provenance of a record: the commit and dirty flag, the UTC time, the machine, the load, the
    versions of Python, the numerical packages and LIGGGHTS, the FMUs' tokens; ``extra`` (hashes, seed, wall
    time) on top.  Each item is None when it cannot be read, never an error."""
    versions = {"python": platform.python_version()}
    for pkg in ("numpy", "scipy", "pandas", "fmpy", "dask", "distributed"):
        try:
            versions[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            pass
    versions["liggghts"] = liggghts_package_version()
    status = _git("status", "--porcelain", "--untracked-files=no")
    rec = {"commit": _git("rev-parse", "--short", "HEAD"), "dirty": None if status is None else bool(status),
           "utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
           "machine": f"{platform.node()} ({platform.machine()}, {os.cpu_count()} cores, {platform.system()} "
                      f"{platform.release()})",
           "host_cpus": os.cpu_count(), "load_1min": os.getloadavg()[0], "versions": versions,
           "fmu_tokens": {f"fmi{v}": fmu_token(p) for v, p in FMU_PATHS.items()}}
    rec.update(extra)
    return rec
