"""The coupled burrower's archived stability and step-convergence study (validation/reference-data/hybrid/
study.json, written by ``python -m validation study hybrid``) as tables: HTML for the validation report's
hybrid scenes, markdown for the README (between its hybrid-study markers).  It lays out what the study
computed and computes nothing.

    python -m reports.hybrid_study [--readme README.md]     # rewrite the README's table from the archive
"""
from __future__ import annotations

import argparse
import html
import json
import sys
from pathlib import Path

from rft_model.readme_block import ReadmeBlock
from validation.records.hybrid_archive import study_status as status

REPO = Path(__file__).resolve().parents[1]
ARCHIVE = REPO / "validation" / "reference-data" / "hybrid" / "study.json"
README_BLOCK = ReadmeBlock("hybrid-study-table")


def load(path: Path = ARCHIVE) -> dict | None:
    try:
        return json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return None


def _g(v, digits=3):
    return "" if v is None else (f"{v:.{digits}g}" if isinstance(v, float) else str(v))


def tables(study: dict) -> dict:
    """Header and rows of the study's tables, as strings."""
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


def markdown(study: dict) -> str:
    t = tables(study)

    def md(head, rows):
        return "\n".join(["| " + " | ".join(head) + " |", "| " + " | ".join("---" for _ in head) + " |"]
                         + ["| " + " | ".join(r) + " |" for r in rows])
    return "\n\n".join(["FMU alone, both pairs RFT (the scheme's own step error; reference step 0.2 % of the stable step):",
                        md(t["fmu_head"], t["fmu"]),
                        "Coupled runs (hybrid-test's burrower, front pair in the tiny bed):",
                        md(t["dem_head"], t["dem"]), t["summary"]])


def html_tables(study: dict) -> str:
    """The report's tables, with the study's freshness (its provenance hash against today's code: a stale
    study is shown, flagged, never silently reused; the README's copy carries no freshness, so that it does
    not change when code does)."""
    t = tables(study)
    fresh = status(study) == "fresh"
    flag = ("<p>Fresh: the study's provenance hash matches today's decks, master, FMU sources and study code.</p>"
            if fresh else
            "<p class='fail'>STALE: the decks, the coupling master, the FMU's sources or the study's code changed "
            "since this study ran (its provenance hash differs); its figures are of the older code. Rerun: "
            "make hybrid-study.</p>")

    def tab(head, rows):
        h = "".join(f"<th>{html.escape(c)}</th>" for c in head)
        body = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in rows)
        return f"<table><tr>{h}</tr>{body}</table>"
    return ("<h4>Stability and step convergence (archived: validation/reference-data/hybrid/study.json)</h4>"
            "<p>FMU alone, both pairs RFT:</p>" + tab(t["fmu_head"], t["fmu"])
            + "<p>Coupled runs:</p>" + tab(t["dem_head"], t["dem"]) + f"<p>{html.escape(t['summary'])}</p>" + flag)


def update_readme(readme: Path, study: dict) -> bool:
    """Replace README's generated block; True when it changed."""
    return README_BLOCK.write(readme, markdown(study))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m reports.hybrid_study")
    ap.add_argument("--readme", default=str(REPO / "README.md"))
    a = ap.parse_args(argv)
    study = load()
    if study is None:
        print(f"reports.hybrid_study: no study at {ARCHIVE} (run make hybrid-study)", file=sys.stderr)
        return 2
    update_readme(Path(a.readme), study)
    return 0


if __name__ == "__main__":
    sys.exit(main())
