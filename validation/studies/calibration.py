"""The DEM-calibrated force law fitted to the archived calibration runs: validation.records.dem_archive reads
the runs, rft_model.dem_fit fits them, and this command prints the fit or writes its one source,
rft_model/calibration/dem_calibrated.json, with its provenance.

    python -m validation calibrate [--write [--provisional] | --partial]     (make dem-calibration writes it)
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from rft_model import dem_fit
from validation.paths import CALIBRATION_FILE, DEM_ARCHIVE_RUNS
from validation.records import dem_archive
from validation.records.atomic import write_text
from validation.records.provenance import provenance, recipe_digest


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m validation calibrate", description=__doc__.splitlines()[0])
    p.add_argument("--archive", type=Path, default=DEM_ARCHIVE_RUNS, help="the archive's runs/ folder")
    p.add_argument("--write", action="store_true", help="write the generated calibration file")
    p.add_argument("--out", type=Path, default=CALIBRATION_FILE, help="where --write writes it")
    p.add_argument("--provisional", action="store_true",
                   help=f"fit with {dem_fit.MIN_SEEDS_PROVISIONAL} seed(s) of every case (central values, no "
                        "uncertainty; marked provisional)")
    p.add_argument("--partial", action="store_true",
                   help="print the PARTIAL fit of the reference reversal runs alone (writes nothing)")
    a = p.parse_args(argv)
    try:
        if a.partial:
            print(json.dumps(dem_archive.partial_reversal_fit(a.archive), indent=1))
            return 0
        cal = dem_archive.calibration_fit(a.archive, provisional=a.provisional)
    except ValueError as e:
        print(f"{p.prog}: error: {e}", file=sys.stderr)
        return 2
    if a.write:
        cal["provenance"] = provenance(code_hash=recipe_digest("calibration"))
        write_text(a.out, json.dumps(cal, indent=1) + "\n")
        print(f"wrote {a.out} (archive digest {cal['archive_digest']}, {cal['n_seeds']} seeds"
              + (", PROVISIONAL: no uncertainty)" if cal["provisional"] else ")"))
    else:
        print(json.dumps({k: cal[k] for k in ("archive_digest", "seeds", "parameters", "u")}, indent=1))
    return 0
