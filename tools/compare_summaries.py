"""Compare two summary.json files of the validation job: every gate (metric, op, value, observed, verdict) and
every metric, timings and provenance aside.  Prints each difference; exit 0 when there is none.

    python tools/compare_summaries.py BEFORE/summary.json AFTER/summary.json
"""
from __future__ import annotations

import json
import math
import sys

TIMING = ("wall_s", "cpu_s", "peak_rss_mb", "run_wall_s", "elapsed", "time_s_total", "wall_s_total", "load",
          "particle_steps_per_s")


def _skip(key: str) -> bool:
    return any(t in key for t in TIMING) or key in ("wall_s_over_rft", "history", "provenance", "started_utc")


def diff(a, b, path="", out=None):
    out = [] if out is None else out
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if _skip(k):
                continue
            if k not in a or k not in b:
                out.append(f"{path}.{k}: only in {'after' if k in b else 'before'}")
            else:
                diff(a[k], b[k], f"{path}.{k}", out)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{path}: {len(a)} items before, {len(b)} after")
        for i, (x, y) in enumerate(zip(a, b)):
            diff(x, y, f"{path}[{i}]", out)
    elif isinstance(a, float) and isinstance(b, float):
        if not (a == b or (math.isnan(a) and math.isnan(b))):
            out.append(f"{path}: {a!r} -> {b!r}")
    elif a != b:
        out.append(f"{path}: {str(a)[:80]!r} -> {str(b)[:80]!r}")
    return out


def main(argv) -> int:
    before, after = (json.load(open(p)) for p in argv[:2])
    out = []
    for name in sorted(set(before["scenes"]) | set(after["scenes"])):
        e0, e1 = before["scenes"].get(name), after["scenes"].get(name)
        if e0 is None or e1 is None:
            out.append(f"{name}: only in {'after' if e0 is None else 'before'}")
            continue
        g0 = [(g["metric"], g["op"], g["value"], g["observed"], g["verdict"]) for g in e0["gates"]]
        g1 = [(g["metric"], g["op"], g["value"], g["observed"], g["verdict"]) for g in e1["gates"]]
        if g0 != g1:
            out += [f"{name}: gate {x} -> {y}" for x, y in zip(g0, g1) if x != y] or [f"{name}: gates differ in number"]
        out += [f"{name}: metrics{d}" for d in diff(e0["metrics"], e1["metrics"])]
        if e0["status"] != e1["status"]:
            out.append(f"{name}: status {e0['status']} -> {e1['status']}")
    print("\n".join(out) if out else "no difference in gates or metrics (timings aside)")
    return 1 if out else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
