"""A later re-keying step (docs/records.md): after a change that changes no physics, map the provenance hash
every archived DEM result had at commit FROM to today's, as one more step of
validation/reference-data/rekey.json (validation.records.rekey follows the steps in order).

    .venv/bin/python tools/rekey_step.py NAME FROM --tiny-check FILE [--cases PREFIX ...]
        [--exclude-cases PREFIX ...] [--from-plans PLAN,...] [--about TEXT]

FROM's own staleness check decides what is re-keyed: in a worktree of FROM (the flat layout of validation.dem
or the layers), every run of today's archive whose case FROM plans is judged by FROM's code; a run fresh (or
failed) there is re-keyed from FROM's hash to today's.  The run folders are FROM's bytes where FROM's tree
holds them (refused otherwise), else copied into the worktree (runs archived beside FROM, by FROM's code:
their stored hash must be FROM's).  FILE is the bitwise check that justifies the step (a JSON object).
"""
from __future__ import annotations

import argparse
import filecmp
import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

# FROM's status of every planned DEM run, in its own layout: {"archive": its folder, "runs": {key: {"status",
# "hash"}}}; argv[1] the plans, comma-separated ("" for none: the archive's folder alone)
FROM_STATUS = r'''
import json, sys
from pathlib import Path
import validation
flat = not (Path(validation.__file__).parent / "spec").is_dir()
if flat:
    from validation.dem import reference as R
    plan, state, run_dir, code_hash, archive = R.plan, R.archived_state, R.run_dir, R.run_code_hash, R.ARCHIVE_DIR
else:
    from validation.records import dem_archive as R
    from validation.spec.plans import plan
    state, run_dir, code_hash, archive = R.archived_state, R.run_dir, R.run_code_hash, R.ARCHIVE_DIR
out = {"archive": str(Path(archive).relative_to(Path(validation.__file__).parents[1])), "runs": {}}
for which in [w for w in sys.argv[1].split(",") if w]:
    for case in plan(which):
        for seed in case.seeds:
            st, _ = state(run_dir(archive, case, seed), case, seed)
            out["runs"][f"dem/{case.name}/{seed}"] = {"status": st, "hash": code_hash(case, seed)}
json.dump(out, sys.stdout)
'''


def git(*a, cwd=REPO) -> str:
    return subprocess.run(["git", *a], cwd=cwd, check=True, capture_output=True, text=True).stdout.strip()


def _same_tree(a: Path, b: Path) -> bool:
    cmp = filecmp.dircmp(a, b)
    return not (cmp.left_only or cmp.right_only or cmp.diff_files or cmp.funny_files) and \
        all(_same_tree(a / d, b / d) for d in cmp.common_dirs)


def main(argv=None) -> int:
    from validation.paths import DEM_ARCHIVE
    from validation.records import dem_archive, rekey
    from validation.spec.plans import plan, summary_cases

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("name")
    p.add_argument("from_commit")
    p.add_argument("--tiny-check", type=Path, required=True)
    p.add_argument("--from-plans", default="all,check", help="FROM's plans to judge (comma-separated)")
    p.add_argument("--cases", nargs="*", default=None, help="re-key only cases whose name starts so")
    p.add_argument("--exclude-cases", nargs="*", default=[], help="never re-key cases whose name starts so (their "
                   "inputs changed on purpose: they are stale, or missing where FROM archived a failure)")
    p.add_argument("--about", default="")
    a = p.parse_args(argv)
    frm = git("rev-parse", a.from_commit)
    today = summary_cases()
    try:
        today += plan("check")
    except ValueError:
        pass
    runs = [(c, s) for c in today for s in c.seeds
            if (a.cases is None or c.name.startswith(tuple(a.cases)))
            and not (a.exclude_cases and c.name.startswith(tuple(a.exclude_cases)))
            and any((dem_archive.run_dir(DEM_ARCHIVE, c, s) / f).exists() for f in ("run.json", dem_archive.FAILED_FILE))]
    with tempfile.TemporaryDirectory() as tmp:
        wt = Path(tmp) / "from"
        git("worktree", "add", "--detach", str(wt), frm)
        try:
            probe = json.loads(subprocess.run([sys.executable, "-c", FROM_STATUS, ""], cwd=wt, check=True,
                                              capture_output=True, text=True).stdout)
            from_archive = wt / probe["archive"]
            for case, seed in runs:
                src = dem_archive.run_dir(DEM_ARCHIVE, case, seed)
                dst = from_archive / "runs" / case.name / str(seed)
                if dst.exists():
                    if not _same_tree(src, dst):
                        sys.exit(f"rekey: {src} differs from {frm[:12]}'s {dst.relative_to(wt)}; re-keying is only "
                                 "for unchanged data")
                else:
                    shutil.copytree(src, dst)
            old = json.loads(subprocess.run([sys.executable, "-c", FROM_STATUS, a.from_plans], cwd=wt, check=True,
                                            capture_output=True, text=True).stdout)["runs"]
        finally:
            git("worktree", "remove", "--force", str(wt))
    results, skipped = {}, []
    for case, seed in runs:
        key = f"dem/{case.name}/{seed}"
        if old.get(key, {}).get("status") not in ("fresh", "failed"):
            skipped.append(f"{key} ({old.get(key, {}).get('status', 'not planned')} at {frm[:12]})")
            continue
        folder = dem_archive.run_dir(DEM_ARCHIVE, case, seed)
        rec = folder / ("run.json" if old[key]["status"] == "fresh" else dem_archive.FAILED_FILE)
        stored = json.loads(rec.read_text())["provenance"]["run_code_hash"]
        if old[key]["hash"] not in rekey.chain(key, stored):
            sys.exit(f"rekey: {key}: its stored hash {stored} does not lead to {frm[:12]}'s {old[key]['hash']}")
        results[key] = {"from": old[key]["hash"], "to": dem_archive.run_code_hash(case, seed),
                        "old_status": old[key]["status"]}
    data = json.loads(rekey.REKEY_FILE.read_text())
    step = {"name": a.name, "about": a.about, "from_commit": frm, "to_commit_parent": git("rev-parse", "HEAD"),
            "tiny_check": json.loads(a.tiny_check.read_text()),
            **({"excluded_cases": a.exclude_cases} if a.exclude_cases else {}), "results": results}
    data["steps"] = [s for s in data.get("steps", []) if s.get("name") != a.name] + [step]
    rekey.REKEY_FILE.write_text(json.dumps(data, indent=1, sort_keys=False) + "\n")
    for line in skipped:
        print(f"rekey: not re-keyed: {line}")
    print(f"rekey: step {a.name}: {len(results)} results re-keyed from {frm[:12]} into {rekey.REKEY_FILE}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
