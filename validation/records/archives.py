"""Every archived result of every archive, judged by one staleness policy.

A result is ``fresh`` when the provenance hash it was archived with equals today's (validation.records.
provenance derives what shapes it), ``stale`` when it differs (or the result is no longer planned),
``failed`` when a reproducible failure is archived with today's provenance, ``missing`` when planned and not
archived.  A stale result is reported, never reused silently; it is rerun on request.

    python -m validation archive status             one line per result: <status> <archive> <case> <seed>
    python -m validation archive add DIR            archive the heavy coupled scenes of a harness output DIR
"""
from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path

from validation.paths import CALIBRATION_FILE, DEM_ARCHIVE, HYBRID_STUDY, REPO
from validation.records import dem_archive, hybrid_archive
from validation.records.provenance import recipe_digest
from validation.records.rekey import matches
from validation.spec.plans import plan, summary_cases

STATUSES = ("fresh", "stale", "failed", "missing")


def dem_results(archive: Path = DEM_ARCHIVE, root: Path = REPO) -> list[tuple[str, str, str, str]]:
    """(status, "dem", case, seed) of every planned run and of every archived run no plan names (stale)."""
    out, planned = [], set()
    for which in ("summary", "check"):       # the all plan's and the plans it summarises too, then the check
        try:
            cases = summary_cases() if which == "summary" else plan(which)
        except ValueError:                   # the check's case needs the calibration: none planned without it
            continue
        for case in cases:
            for seed in case.seeds:
                if (case.name, seed) in planned:
                    continue
                planned.add((case.name, seed))
                st = dem_archive.archived_status(dem_archive.run_dir(archive, case, seed), case, seed, root)
                out.append((st, "dem", case.name, str(seed)))
    runs = Path(archive) / "runs"
    for folder in sorted(runs.glob("*/*")) if runs.is_dir() else []:
        if folder.name.isdigit() and (folder.parent.name, int(folder.name)) not in planned:
            out.append(("stale", "dem", folder.parent.name, folder.name))
    return out


def coupled_results(root: Path = REPO) -> list[tuple[str, str, str, str]]:
    return [(st, "coupled", name, "-") for name, st in hybrid_archive.status(root).items()]


def coupled_study_results(path: Path = HYBRID_STUDY, root: Path = REPO) -> list[tuple[str, str, str, str]]:
    if not path.exists():
        return [("missing", "coupled-study", "hybrid-test", "-")]
    return [(hybrid_archive.study_status(json.loads(path.read_text()), root), "coupled-study", "hybrid-test", "-")]


def calibration_status(cal: dict, runs: Path, root: Path = REPO) -> str:
    """fresh: every input file it lists is archived with the same bytes and it was fitted by today's code."""
    for item in cal.get("inputs", []):
        p = Path(runs).parent / item["path"]
        if not p.is_file() or hashlib.sha256(p.read_bytes()).hexdigest()[:16] != item["sha256"]:
            return "stale"
    stored = (cal.get("provenance") or {}).get("code_hash") or cal.get("archive_digest")
    return "fresh" if matches("calibration/dem-calibrated", stored, recipe_digest("calibration", root)) else "stale"


def calibration_results(path: Path = CALIBRATION_FILE, archive: Path = DEM_ARCHIVE,
                        root: Path = REPO) -> list[tuple[str, str, str, str]]:
    if not path.exists():
        return [("missing", "calibration", "dem-calibrated", "-")]
    cal = json.loads(path.read_text())
    return [(calibration_status(cal, Path(archive) / "runs", root), "calibration", "dem-calibrated",
             ",".join(str(s) for s in cal.get("seeds", [])) or "-")]


def results(root: Path = REPO) -> list[tuple[str, str, str, str]]:
    """Every archived result of every archive: (status, archive, case, seed)."""
    return dem_results(root=root) + coupled_results(root) + coupled_study_results(root=root) + \
        calibration_results(root=root)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m validation archive", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    sub.add_parser("status", help="one line per archived result: <status> <archive> <case> <seed>")
    a = sub.add_parser("add", help="archive the heavy coupled scenes of a harness output folder")
    a.add_argument("out_dir")
    args = p.parse_args(argv)
    if args.cmd == "status":
        for st, archive, case, seed in results():
            print(f"{st} {archive} {case} {seed}")
        return 0
    try:
        names = hybrid_archive.add(Path(args.out_dir))
    except hybrid_archive.ArchiveInputError as e:
        print(f"{p.prog}: error: {e}", file=sys.stderr)
        return 2
    print(f"archived: {', '.join(names) or 'nothing (no heavy hybrid scene finished there)'}")
    return 0
