"""The DEM side of the coupled burrower (validation.run.coupled): one foot pair in LIGGGHTS, moved step by step at
the velocity the co-simulation master sends, in a child process of its own (a LIGGGHTS ERROR calls exit()
and may only kill this child).

The derivation and the choices behind it: docs/coupling.md, section validation.run.hybrid_child.
"""
from __future__ import annotations

import json
import math
import os
import sys
import time

from validation.run.hinge import OverdampedHinge, open_job, set_omega

#: the protocol's channel: the process's original stdout; fd 1 itself goes to stderr, because LIGGGHTS
#: writes a few lines to stdout whatever -screen says
_PROTO = None


def _reply(values):
    _PROTO.write(" ".join(repr(float(v)) for v in values) + "\n")
    _PROTO.flush()


def _set_drive(lmp, omega_z_left: float, omega_z_right: float, vx: float):
    """The three variables the loop redefines, always in this order (see main)."""
    set_omega(lmp, "omega_z_left", omega_z_left)
    set_omega(lmp, "omega_z_right", omega_z_right)
    set_omega(lmp, "vx", vx)


def main(job_path: str) -> int:
    global _PROTO
    sys.stdout.flush()
    _PROTO = os.fdopen(os.dup(1), "w")
    os.dup2(2, 1)
    job = json.loads(open(job_path).read())
    v = {k: float(x) for k, x in job["variables"].items()}
    n = int(job["steps_per_exchange"])
    lmp = open_job(job)
    dt = lmp.equal("dt")
    th_max, th_closed = math.radians(v["theta_max_deg"]), math.radians(v["theta_closed_deg"])
    laws = [OverdampedHinge(v["hinge_damping"], v["omega_cap"], th_max, th_closed) for _ in range(2)]
    lmp.command(f"fix hybrid_fx all ave/time 1 {n} {n} v_fx_total")
    lmp.command("variable hybrid_fxm equal f_hybrid_fx")
    # the deck's x_disp re-evaluates the path variables behind x_h0 at every use (milliseconds): the hinge's
    # x alone, less x_h0 read once
    lmp.command("variable hybrid_x equal f_intr[7]")
    x_h0 = lmp.equal("x_h0")
    # LIGGGHTS 3.8 re-appends a redefined variable at the end of its list, shifting the later ones, while a
    # fix keeps the index it looked up at the last "run" with pre yes: so the variables redefined every step
    # are redefined here first, in the loop's order, and the next run (pre yes) looks them up; each step's
    # redefinitions in the same order then restore that list (docs/references.md, LIGGGHTS)
    _set_drive(lmp, 0.0, 0.0, 0.0)                    # the master moves the foot from here on
    step = int(round(lmp.equal("step_now")))
    lmp.command(f"run {(-step) % n + n}")            # ends on a multiple of n: the average is defined there
    t_lib = t_run = 0.0
    exchanges = 0

    def state():
        return (lmp.equal("hybrid_fxm"), lmp.equal("fx_total"), lmp.equal("hybrid_x") - x_h0, lmp.equal("thL"),
                lmp.equal("thR"))

    _reply((dt, n, *state()))
    for line in sys.stdin:
        words = line.split()
        if not words:
            continue
        if words[0] == "end":
            break
        if words[0] != "step" or len(words) != 2:
            raise ValueError(f"hybrid_child: unknown command {line.strip()!r}")
        vx = float(words[1])
        ta = time.perf_counter()
        w_left = laws[0].step(lmp.equal("tauL"), lmp.equal("thL"), dt * n)
        w_right = laws[1].step(lmp.equal("tauR"), lmp.equal("thR"), dt * n)
        _set_drive(lmp, -w_left, w_right, vx)
        tb = time.perf_counter()
        lmp.command(f"run {n} pre no post no")
        tc = time.perf_counter()
        t_lib += tb - ta
        t_run += tc - tb
        exchanges += 1
        _reply(state())
    _set_drive(lmp, 0.0, 0.0, 0.0)
    lmp.file(job["finish"])
    lmp.close()
    with open(job["timing_file"], "w") as f:
        json.dump({"liggghts_run_s": t_run, "python_s": t_lib, "exchanges": exchanges, "steps_per_exchange": n,
                   "dt_s": dt}, f)
    _PROTO.write("done\n")
    _PROTO.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
