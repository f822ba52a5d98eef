"""The coupled burrower's archives: the heavy runs (each finished heavy hybrid scene's metrics and table, with
provenance, in validation/reference-data/hybrid/runs/<scene>/; flagged stale when its scene or code no longer
matches) and the stability and step study (hybrid/study.json), with the README's tables of both.

  python -m validation archive add DIR        # archive the heavy hybrid scenes of a harness output DIR
  python -m validation archive status         # fresh / stale / missing per heavy hybrid scene

``make hybrid-heavy`` runs the heavy scenes and archives them; ``python -m validation readme`` writes the tables.
"""
from __future__ import annotations

import gzip
import json
import shutil
import tempfile
import time
from pathlib import Path

from validation.paths import HYBRID_ARCHIVE, HYBRID_STUDY, REPO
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


def load_study(path: Path = HYBRID_STUDY) -> dict | None:
    """The archived stability and step study (written by ``python -m validation study hybrid``), or None."""
    try:
        return json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return None


def _g(v, digits=3):
    return "" if v is None else (f"{v:.{digits}g}" if isinstance(v, float) else str(v))


def study_tables(study: dict) -> dict:
    """Header and rows of the step study's tables, and its summary sentence, as strings (the README's
    block and the report's section show these)."""
    f, d, s, p = study["fmu_rft"], study.get("dem") or {"runs": []}, study["summary"], study["provenance"]
    fmu = [[_g(r["fraction_of_stable"], 2), _g(r["comm_step_s"] * 1e3), _g(r["translation_ratio"], 4),
            _g(r["error"], 2), _g(r["halved_change"], 2)] for r in f["runs"]]
    dem = [[str(r["steps_per_exchange"]), _g(r["comm_step_s"] * 1e3), _g(r.get("fraction_of_stable"), 2),
            _g(r.get("translation_ratio"), 3), _g(r.get("force_balance_residual_max_rel"), 2),
            _g(r.get("force_balance_residual_median_rel"), 2), _g(r.get("energy_residual"), 2),
            _g(r.get("lost_travel_max_fraction"), 2), "yes" if r.get("past_tolerance") else "no",
            _g(r.get("wall_s"), 3)] for r in d["runs"]]
    halving = ", ".join(f"{h['steps'][0]} -> {h['steps'][1]} DEM steps: {_g(h['change'], 2)}" for h in d.get("halving", []))
    summary = (f"Default: {s['default_steps_per_exchange']} DEM steps per communication step, "
               f"{_g(s['default_comm_step_s'] * 1e3)} ms. Limit: {_g(s['limit_step_s'] * 1e3)} ms ({s['limit_is']}), "
               f"margin {_g(s['margin'], 3)}; the coupled runs first go past a tolerance at "
               f"{_g((s.get('dem_first_step_past_tolerance_s') or float('nan')) * 1e3)} ms (margin {_g(s.get('dem_margin'), 3)}). "
               f"Halving the default step changes R_T by {_g(s['fmu_halving_change_at_default'], 2)} (FMU alone, tolerance "
               f"{_g(f['halving_tolerance'])}) and {_g(s['dem_halving_change_at_default'], 2)} (coupled, tolerance "
               f"{_g(d.get('halving_tolerance'))}); coupled halvings: {halving}. Three pours of the bed at the default step "
               f"span {_g(s.get('dem_seed_scatter_at_default'), 2)} in R_T, at its half {_g(s.get('dem_seed_scatter_at_half'), 2)}; "
               f"the pours' means differ by {_g(s.get('dem_halving_change_of_pour_means'), 2)} (means "
               + ", ".join(f"{k} DEM steps {_g(v['mean'], 3)} +- {_g(v['standard_error'], 2)} (standard error, {v['pours']} pours)"
                           for k, v in (s.get("dem_pour_means") or {}).items()) + "). FMU stable step "
               f"{_g(f['stable_step_s'] * 1e3)} ms; a step of 1.01 times it: refused. Provenance: commit "
               f"{p['commit'][:10]}{' (dirty)' if p['dirty'] else ''}, {p['date_utc']}, {p['machine']}, load "
               f"{_g(p['load_1min_start'], 2)}-{_g(p.get('load_1min_end'), 2)} (the machine was shared).")
    return {"fmu_head": ["step / stable", "step, ms", "R_T", f"|R_T - R_T(ref)| (tol {_g(f['error_tolerance'])})",
                         "change when halved"], "fmu": fmu,
            "dem_head": ["DEM steps", "step, ms", "step / stable", "R_T", "force residual max / F_max",
                         "median", "energy residual", "lost travel / stroke", "past a tolerance", "wall s"],
            "dem": dem, "summary": summary}


def study_markdown(study: dict | None = None) -> str:
    """README.md's generated block of the step study (the archived study.json is its one source)."""
    study = load_study() if study is None else study
    if study is None:
        return "(no step study archived yet: make hybrid-study)"
    t = study_tables(study)

    def md(head, rows):
        return "\n".join(["| " + " | ".join(head) + " |", "| " + " | ".join("---" for _ in head) + " |"]
                         + ["| " + " | ".join(r) + " |" for r in rows])
    return "\n\n".join(["FMU alone, both pairs RFT (the scheme's own step error; reference step 0.2 % of the stable step):",
                        md(t["fmu_head"], t["fmu"]),
                        "Coupled runs (hybrid-test's burrower, front pair in the tiny bed):",
                        md(t["dem_head"], t["dem"]), t["summary"]])
