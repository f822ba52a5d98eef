"""The heavy coupled-burrower runs as archived data: each finished heavy hybrid scene's metrics and
its table, with provenance, in validation/reference-data/hybrid/runs/<scene>/, so that the report shows them
without rerunning; an archived run whose scene content or code no longer matches is flagged stale.

  python -m validation archive add DIR        # archive the heavy hybrid scenes of a harness output DIR
  python -m validation archive status         # fresh / stale / missing per heavy hybrid scene
  python -m validation archive readme         # rewrite README.md's generated table of the archived runs

``make hybrid-heavy`` runs the heavy scenes and archives them.
"""
from __future__ import annotations

import argparse
import gzip
import json
import shutil
import sys
import tempfile
import time
from pathlib import Path

from rft_model.readme_block import ReadmeBlock
from validation.paths import HYBRID_ARCHIVE, README, REPO
from validation.records.atomic import json_safe
from validation.records.provenance import liggghts_package_version as liggghts_version
from validation.records.provenance import recipe_digest
from validation.records.rekey import matches
from validation.spec.scenes import shipped_scenes

ARCHIVE = HYBRID_ARCHIVE
def code_hash(root: Path = REPO) -> str:
    """What shapes a coupled run besides its scene: the recipe "coupled-run" (validation.records.provenance)."""
    return recipe_digest("coupled-run", root)


def study_code_hash(root: Path = REPO) -> str:
    """Provenance hash of the coupled study: the recipe "coupled-study"."""
    return recipe_digest("coupled-study", root)


def study_status(study: dict, root: Path = REPO) -> str:
    """"fresh" when the archived study's provenance hash is today's, else "stale" (also when it has none)."""
    stored = (study.get("provenance") or {}).get("code_hash")
    return "fresh" if matches("coupled-study/hybrid-test", stored, study_code_hash(root)) else "stale"


def heavy_scenes() -> dict:
    return {n: s for n, s in shipped_scenes().items() if s.kind == "hybrid-burrow" and s.heavy}


class ArchiveInputError(ValueError):
    """The harness output cannot be archived (one line: what is wrong, what to do)."""


def add(out_dir: Path) -> list[str]:
    """Archive every heavy hybrid scene that finished (status not error) in the harness output out_dir, with
    the provenance the run started with (its commit, dirty flag and code hash: a commit made while the run
    went on is not its code)."""
    try:
        summary = json.loads((Path(out_dir) / "summary.json").read_text())
    except (OSError, ValueError) as e:
        raise ArchiveInputError(f"{out_dir} holds no readable summary.json of a harness run ({type(e).__name__}); "
                                f"run: python -m validation run hybrid-heavy --out {out_dir}") from None
    start = (summary.get("history") or {}).get("provenance") or {}
    if "hybrid_code_hash_at_start" not in summary or "commit" not in start:
        raise ArchiveInputError(f"{out_dir}/summary.json has no provenance from the start of the run (a harness "
                                "output without hybrid scenes, or an older one); run `make hybrid-heavy`")
    done = []
    for name, scene in heavy_scenes().items():
        e = summary["scenes"].get(name)
        if not e or e["status"] == "error":
            continue
        table = out_dir / "scenes" / name / "hybrid.csv"
        record = {"scene": name, "status": e["status"], "gates": e["gates"], "metrics": e["metrics"],
                  "provenance": {"scene_hash": scene.content_hash, "code_hash": summary["hybrid_code_hash_at_start"],
                                 "commit": start["commit"], "dirty": start.get("dirty"),
                                 "started_utc": summary.get("started_utc"),
                                 "liggghts": liggghts_version(), "wall_s": e.get("wall_s"),
                                 "archived_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
                                 "command": "python -m validation run hybrid-heavy"}}
        dest = ARCHIVE / name
        dest.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".tmp-{name}-", dir=dest.parent))
        try:
            _write(tmp, record, table)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)          # nothing half written stays
            raise
        if dest.exists():
            shutil.rmtree(dest)
        tmp.replace(dest)
        done.append(name)
    return done


def _write(tmp: Path, record: dict, table: Path):
    (tmp / "run.json").write_text(json.dumps(json_safe(record), indent=1))
    if table.exists():
        with open(table, "rb") as src, gzip.GzipFile(tmp / "hybrid.csv.gz", "wb", mtime=0) as dst:
            shutil.copyfileobj(src, dst)


def status(root: Path = REPO) -> dict:
    """Per heavy hybrid scene: missing, fresh or stale (its scene or code changed since it ran)."""
    out, today = {}, code_hash(root)
    for name, scene in heavy_scenes().items():
        path = ARCHIVE / name / "run.json"
        if not path.exists():
            out[name] = "missing"
            continue
        prov = json.loads(path.read_text())["provenance"]
        fresh = prov["scene_hash"] == scene.content_hash and matches(f"coupled/{name}", prov["code_hash"], today)
        out[name] = "fresh" if fresh else "stale"
    return out


def load() -> list[dict]:
    """The archived heavy runs with their freshness."""
    st = status()
    runs = []
    for name, s in st.items():
        if s != "missing":
            rec = json.loads((ARCHIVE / name / "run.json").read_text())
            rec["freshness"] = s
            runs.append(rec)
    return runs


README_BLOCK = ReadmeBlock("hybrid-archive-table")


def readme_table(runs: list[dict] | None = None) -> str:
    """README.md's generated table of the archived heavy runs (the archive is its one source; a test holds
    the README to it): R_T of the last cycle beside the RFT-only run of the same FMU, rft_model's
    quasi-static R_T and the paper's, the wall time and the commit it ran at (its freshness is the report's and
    ``status``'s: a README line must not change when code does)."""
    runs = load() if runs is None else runs
    pct = lambda x: "" if x is None else f"{100.0 * x:.1f} %"
    rows = ["| scene | R_T coupled | per cycle | RFT-only, same FMU (dynamic) | rft_model quasi-static | paper | wall | "
            "commit |", "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in runs:
        m, prov = r["metrics"], r["provenance"]
        b = m.get("beside") or {}
        rows.append(f"| `{r['scene']}` ({m.get('cycle_count', '?')} cycles) | "
                    f"{pct(m.get('translation_ratio'))} | "
                    f"{', '.join(f'{100.0 * x:.1f}' for x in m.get('translation_ratio_per_cycle') or [])} | "
                    f"{pct(b.get('rft_dynamic_translation_ratio'))} | "
                    f"{pct(b.get('rft_quasi_static_translation_ratio'))} | {pct(b.get('paper_translation_ratio'))} | "
                    f"{prov.get('wall_s', 0.0):.0f} s | `{str(prov.get('commit', ''))[:10]}` |")
    if not runs:
        rows.append("| (none archived yet: make hybrid-heavy) | | | | | | | |")
    return "\n".join(rows)


def update_readme(readme: Path = README) -> bool:
    """Replace README's generated block; True when it changed."""
    return README_BLOCK.write(readme, readme_table())


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m validation archive", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    a = sub.add_parser("add")
    a.add_argument("out_dir")
    sub.add_parser("status")
    sub.add_parser("readme")
    args = p.parse_args(argv)
    if args.cmd == "readme":
        print("README.md " + ("rewritten" if update_readme() else "already up to date"))
        return 0
    if args.cmd == "status":
        for name, s in status().items():
            print(f"{s:8s} {name}")
        return 0
    out = Path(args.out_dir)
    try:
        names = add(out)
    except ArchiveInputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"archived: {', '.join(names) or 'nothing (no heavy hybrid scene finished there)'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
