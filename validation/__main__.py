"""``python -m validation``: the one command line of the suite; each command dispatches to the layer that
does the work (validation.job for list and run, validation.studies for the DEM, check and study commands,
validation.records for the archives and the README's generated blocks).

  python -m validation list                          one line per shipped scene and suite, its name first
  python -m validation run NAME|PATH ... [--out DIR] [--jobs N] [--dask ADDRESS] [--history DB]
                                                     [--compare-history | --no-compare-history]
                                                     [--fresh] [--junit FILE]
  python -m validation dem {smoke,paper,bench,run,meshes,reference} ...   the DEM runs and the archived reference
  python -m validation check                         the DEM check of the calibrated law, from the archive
  python -m validation study hybrid ...              the coupled burrower's stability and step study
  python -m validation study master ...              the quasi-static master's hard-case study (RFT pairs)
  python -m validation study ranks ...               1 MPI rank against 2 on one pour, beside round-off realisations
  python -m validation archive {status,add}          every archived result: fresh / stale / failed / missing
  python -m validation calibrate [--write]           fit the DEM-calibrated law to the archived runs
  python -m validation readme [--check]              rewrite (or check) every generated block of README.md
  python -m validation import DATASET.json           import a lab data set to a CSV
  python -m validation bench                         the benchmark record of this machine (make bench)

NAME is a shipped scene or suite (quick, paper, nightly, all), PATH a scene file.  Writes DIR/summary.json
(schema_version 2) and DIR/index.html, and its last line is ``report: DIR/index.html``.  The exit statuses
are EXIT_STATUSES below (``--help`` prints them with the suites).  ``burrower-validate`` (the installed
console script) is this command line.
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from validation.job.estimate import estimate, rough_cost_s
from validation.job.pipeline import validate
from validation.paths import HISTORY_DB
from validation.records import archives, dem_archive, hybrid_archive, readme
from validation.records.atomic import write_text
from validation.run.lifecycle import Interrupted
from validation.spec import importers
from validation.spec.scenes import shipped_scenes
from validation.spec.suites import load_suites
from validation.studies import (
    bench,
    calibration,
    claims,
    dem_check,
    dem_runs,
    hybrid_study,
    master_study,
    ranks_study,
    rft_predictions,
)

EXIT_STATUSES = """exit status of run: 0 every gate passed or is a known failure; 1 a gate failed or a figure
regressed against history; 2 bad input (one line, nothing run, nothing written); 3 a simulation or the
report failed, or a gate has no finite figure; 4 an infrastructure fault (a scheduler not reachable, a full disk: one line, no verdict);
130 / 143 / 129 interrupted by SIGINT / SIGTERM / SIGHUP."""
HISTORY_HELP = ("history file (default %s: the checkout's or the installed tree's, wherever --out is)"
                % HISTORY_DB)
#: README.md's generated blocks: block name -> the function that makes its text from today's data.
README_BLOCKS = {"dem-check-table": dem_check.readme_table, "prediction-table": rft_predictions.readme_text,
                 "dem-reference-table": dem_archive.readme_text,
                 "hybrid-archive-table": hybrid_archive.readme_table,
                 "hybrid-study-table": hybrid_archive.study_markdown, "claims": claims.readme_text}


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message}\n")


def _plural(n: int, one: str, many: str | None = None) -> str:
    return f"{n} {one if n == 1 else (many or one + 's')}"


def _list() -> int:
    scenes = shipped_scenes()
    suites = load_suites(scenes)
    for name, sc in scenes.items():
        cost, source = estimate(sc)
        print(f"{name}\tscene\t{sc.kind}\t{','.join(sc.fidelities)}\t{'heavy' if sc.heavy else 'light'}"
              f"\t~{cost:.0f} s ({source})")
    for name, su in suites.items():
        cost = sum(rough_cost_s(scenes[n]) for n in su["scenes"])
        heavy = any(scenes[n].heavy for n in su["scenes"])
        fids = sorted({f for n in su["scenes"] for f in scenes[n].fidelities})
        print(f"{name}\tsuite\t{_plural(len(su['scenes']), 'scene')}"
              f"{', compared with history' if su['compare_history'] else ''}"
              f"\t{','.join(fids)}\t{'heavy' if heavy else 'light'}\t~{cost:.0f} s on one core")
    return 0


def _suites_text() -> str:
    """The shipped suites for --help, one a line (a broken scene file must not stop --help)."""
    try:
        suites = load_suites(shipped_scenes())
    except (ValueError, OSError) as e:
        return f"suites: unreadable ({e})"
    return "suites (run NAME; python -m validation list gives every scene):\n" + "\n".join(
        f"  {name}: {_plural(len(su['scenes']), 'scene')}; {su.get('description', '')}" for name, su in suites.items())


def _drift(summary: dict, scene: str, fig: str) -> str:
    for row in summary.get("history", {}).get("drift", {}).get(scene, []):
        if row["figure"] == fig:
            return (f"{fig} drifted beyond its tolerance against history: now {row['now']:.6g}, baseline "
                    f"{row['baseline']:.6g} (median of the last {_plural(row['runs'], 'run')}), change "
                    f"{row['change']:+.3g}, tolerance {row['tolerance']:.3g}")
    return f"{fig} drifted beyond its tolerance against history"


def _headlines(summary: dict) -> list[str]:
    """One line per scene and per gate that did not simply pass, for a nightly log."""
    lines = []
    for name, e in summary["scenes"].items():
        wall = e.get("wall_s")
        lines.append(f"{name}: {e['status']}" + (f" ({wall:.1f} s{', cached' if e.get('cached') else ''})"
                                                  if wall is not None else "")
                     + (f": {e['error']}" + (f" (log: {e['log']})" if e.get("log") else "") if e.get("error") else ""))
        for g in e["gates"]:
            if g["verdict"] != "pass":
                obs = "none" if g["observed"] is None else f"{g['observed']:.6g}"
                loud = "UNEXPECTED PASS of a known failure: " if g["verdict"] == "unexpected-pass" else ""
                val = f"{g['value']:.4g}" if isinstance(g["value"], float) else g["value"]
                lines.append(f"  {loud}{'sanity check' if g.get('kind') == 'sanity' else 'gate'} {g['metric']} "
                             f"{g['op']} {val}: observed {obs}, {g['verdict']}")
                if g.get("seeds"):
                    lines.append(f"    the seeds: {g['seeds']}")
        for fig in e.get("regressions", []):
            lines.append(f"  {_drift(summary, name, fig)}")
    return lines


def _import(argv) -> int:
    """python -m validation import DATASET.json [--out CSV]: one lab data set to a CSV."""
    p = argparse.ArgumentParser(prog="python -m validation import",
                                description="import a lab data set (video tracking or force sensor) to a CSV")
    p.add_argument("dataset", help="the data set's JSON file")
    p.add_argument("--out", help="CSV to write (default: print a summary only)")
    a = p.parse_args(argv)
    try:
        df = importers.import_dataset(a.dataset)
    except importers.DataError as e:
        print(f"{p.prog}: error: {e}", file=sys.stderr)
        return 2
    if a.out:
        write_text(Path(a.out), df.to_csv(index=False))
    print(f"{df.attrs['dataset']}: {len(df)} samples, {df.leg.max() + 1} leg(s), "
          f"{df.displacement_mm.iloc[-1]:.1f} mm of path" + (" (synthetic)" if df.attrs["synthetic"] else ""))
    return 0


#: Commands whose arguments their own module parses (the rest of argv is handed on whole).
DELEGATED = {"dem": dem_runs.main, "check": dem_check.main, "import": _import, "bench": bench.main,
             "archive": archives.main, "calibrate": calibration.main,
             "readme": lambda argv: readme.main(argv, README_BLOCKS)}
STUDIES = {"hybrid": hybrid_study.main, "master": master_study.main, "ranks": ranks_study.main}


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv and argv[0] in DELEGATED:
        return DELEGATED[argv[0]](argv[1:])
    if argv and argv[0] == "study":
        if len(argv) < 2 or argv[1] not in STUDIES:
            print(f"python -m validation study: error: name a study: {', '.join(STUDIES)}", file=sys.stderr)
            return 2
        return STUDIES[argv[1]](argv[2:])
    p = _Parser(prog="python -m validation", formatter_class=argparse.RawDescriptionHelpFormatter,
                description="The burrower validation suite: run scenes and suites across the fidelities, the "
                            "DEM runs and studies, and the archives.",
                epilog=EXIT_STATUSES + "\n\n" + _suites_text())
    sub = p.add_subparsers(dest="cmd", required=True, parser_class=_Parser)
    sub.add_parser("list", help="the shipped scenes and suites, one a line")
    for name, help_ in (("dem", "the DEM runs and the archived DEM reference set"),
                        ("check", "the DEM check of the calibrated law"), ("study", "a study: hybrid, master, ranks"),
                        ("archive", "every archived result's status; add for the coupled runs"),
                        ("import", "import a lab data set"), ("bench", "the benchmark record"),
                        ("calibrate", "fit the DEM-calibrated law to the archived calibration runs"),
                        ("readme", "rewrite (or --check) every generated block of README.md")):
        sub.add_parser(name, help=help_, add_help=False)
    r = sub.add_parser("run", help="run scenes and suites and write their report",
                       formatter_class=argparse.RawDescriptionHelpFormatter,
                       epilog=EXIT_STATUSES + "\n\n" + _suites_text())
    r.add_argument("targets", nargs="+", metavar="NAME|PATH", help="a shipped scene or suite, or a scene file")
    r.add_argument("--out", default="build/validate", help="output folder (default build/validate)")
    r.add_argument("--jobs", type=int, default=None, help="local worker processes (default: the core count)")
    r.add_argument("--dask", metavar="ADDRESS", default=None, help="run the scenes on this dask.distributed scheduler")
    r.add_argument("--history", metavar="DB", default=None, help=HISTORY_HELP)
    g = r.add_mutually_exclusive_group()
    g.add_argument("--compare-history", dest="compare", action="store_true", default=None,
                   help="a figure drifting beyond its tolerance fails the run (the nightly suite does this)")
    g.add_argument("--no-compare-history", dest="compare", action="store_false")
    r.add_argument("--quiet", action="store_true", help="no progress on stderr")
    r.add_argument("--fresh", action="store_true",
                   help="make again every DEM run the DEM run cache holds for these scenes (the new runs replace "
                        "the cache's entries); archived results are read as they are")
    r.add_argument("--junit", metavar="FILE", default=None,
                   help="also write the run as JUnit XML: one testcase per gate (known failures skipped)")
    a = p.parse_args(argv)
    if a.cmd == "list":
        return _list()
    prog = "python -m validation run"
    try:
        summary = validate(a.targets, out=a.out, jobs=a.jobs, dask=a.dask, history_db=a.history,
                           compare_history=a.compare, progress=not a.quiet, fresh=a.fresh, junit=a.junit)
    except ValueError as e:                   # SceneError, OutputError: bad input, nothing run or written
        print(f"{prog}: error: {e}", file=sys.stderr)
        return 2
    except OSError as e:                      # the machine, not the model: a scheduler not there, a full disk
        print(f"{prog}: error: infrastructure: {type(e).__name__}: {e}".splitlines()[0], file=sys.stderr)
        return 4
    except Interrupted as e:
        print(f"{prog}: interrupted by {e}: children stopped, nothing written", file=sys.stderr)
        return e.exit_status
    except KeyboardInterrupt:                 # before the harness's own handlers were in place
        print(f"{prog}: interrupted by SIGINT before anything ran", file=sys.stderr)
        return 130
    if summary.get("interrupted_after_writing"):
        e = Interrupted(summary["interrupted_after_writing"])
        print(f"{prog}: interrupted by {e} after the run was written to {summary['out']}", file=sys.stderr)
        return e.exit_status
    for line in _headlines(summary):
        print(f"validation: {line}")
    if summary.get("report_error"):
        print(f"{prog}: error: summary.json written to {summary['out']}, but the report failed: "
              f"{summary['report_error']}", file=sys.stderr)
        return 3
    print(f"validation: exit status {summary['exit_status']} ({summary['wall_s']:.1f} s); history run "
          f"{summary['history']['run_id']} in {summary['history']['db']}"
          + (f"; JUnit XML in {summary['junit']}" if summary.get("junit") else ""))
    print(f"report: {summary['out']}/index.html")
    return summary["exit_status"]


def _main() -> int:
    """main(), and a reader that closes the pipe early (``... | head``) ends the output, not in a traceback."""
    try:
        return main()
    except BrokenPipeError:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())          # the interpreter's last flush must not fail again
        return 141                                     # 128 + SIGPIPE, as a shell reports it


if __name__ == "__main__":
    sys.exit(_main())
