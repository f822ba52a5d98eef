"""One-time migration (kept for the record; docs/records.md): re-key every archived result that was fresh
under the typed provenance recipes of commit FROM to the derived recipes of the current tree, writing
validation/reference-data/rekey.json.  Refuses unless the archived data are byte-identical to FROM's.

    .venv/bin/python tools/rekey_archives.py FROM [--tiny-check DIR]
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

OLD_STATUS = r'''
import json, sys
from validation.dem import reference as R
from validation import hybrid_archive, hybrid_study
out = {}
for which in ("all", "check"):
    for case in R.plan(which):
        for seed in case.seeds:
            st, _ = R.archived_state(R.run_dir(R.ARCHIVE_DIR, case, seed), case, seed)
            out[f"dem/{case.name}/{seed}"] = {"status": st, "hash": R.run_code_hash(case, seed)}
for name, st in hybrid_archive.status().items():
    out[f"coupled/{name}"] = {"status": st, "hash": hybrid_archive.code_hash()}
study = json.load(open(hybrid_study.ARCHIVE))
out["coupled-study/hybrid-test"] = {"status": hybrid_study.status(study), "hash": hybrid_study.code_hash()}
json.dump(out, sys.stdout)
'''


def git(*a, cwd=REPO) -> str:
    return subprocess.run(["git", *a], cwd=cwd, check=True, capture_output=True, text=True).stdout.strip()


def main(argv=None) -> int:
    from validation.paths import (
        DEM_ARCHIVE,
    )
    from validation.records import dem_archive
    from validation.records.rekey import REKEY_FILE
    from validation.spec.plans import plan

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("from_commit")
    p.add_argument("--tiny-check", type=Path, default=None, help="tiny_check.json written beside (the bitwise rerun)")
    a = p.parse_args(argv)
    frm = git("rev-parse", a.from_commit)
    data = ["validation/reference-data/dem"]
    if subprocess.run(["git", "diff", "--quiet", frm, "--", *data], cwd=REPO).returncode != 0:
        sys.exit(f"rekey: the archived data differ from {frm[:12]}'s; re-keying is only for unchanged data")
    with tempfile.TemporaryDirectory() as tmp:
        wt = Path(tmp) / "old"
        git("worktree", "add", "--detach", str(wt), frm)
        try:
            old = json.loads(subprocess.run([sys.executable, "-c", OLD_STATUS], cwd=wt, check=True,
                                            capture_output=True, text=True).stdout)
        finally:
            git("worktree", "remove", "--force", str(wt))
    results = {}
    for which in ("all", "check"):
        for case in plan(which):
            for seed in case.seeds:
                key = f"dem/{case.name}/{seed}"
                if old.get(key, {}).get("status") not in ("fresh", "failed"):
                    continue
                folder = dem_archive.run_dir(DEM_ARCHIVE, case, seed)
                rec = folder / ("run.json" if old[key]["status"] == "fresh" else dem_archive.FAILED_FILE)
                stored = json.loads(rec.read_text())["provenance"]["run_code_hash"]
                assert stored == old[key]["hash"], key
                results[key] = {"from": stored, "to": dem_archive.run_code_hash(case, seed),
                                "old_status": old[key]["status"]}
    # the coupled runs, the coupled study and the calibration are not re-keyed: the FMU and the calibrated law
    # changed beside the move (the runs go stale and are rerun), and the calibration is refitted in seconds
    table = {"about": "One-time re-keying of the DEM archive to the derived provenance recipes (docs/records.md; "
                      "tools/rekey_archives.py). 'from' is the hash a record stores, 'to' the derived hash at the "
                      "move; a record is fresh while 'to' is today's hash.",
             "from_commit": frm, "to_commit_parent": git("rev-parse", "HEAD"),
             "tiny_check": json.loads(a.tiny_check.read_text()) if a.tiny_check else None,
             "results": results}
    REKEY_FILE.write_text(json.dumps(table, indent=1, sort_keys=False) + "\n")
    print(f"rekey: {len(results)} results re-keyed from {frm[:12]} into {REKEY_FILE}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
