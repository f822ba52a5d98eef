"""The DEM side of the whole burrower (validation.run.burrower): both foot pairs in one LIGGGHTS bed
(liggghts_inputs/in.burrower), each pair moved by the displacement increment the quasi-static master sends,
in a child process of its own (a LIGGGHTS ERROR calls exit() and may only kill this child).

    python -m validation.run.burrower_child job.json      (started by validation.run.burrower, never by hand)

The protocol, one line each way per command (the process's original stdout; fd 1 goes to stderr, because
LIGGGHTS writes to stdout whatever -screen says):

    child at start:  ``DT N NATOMS``              time step, steps per exchange, spheres at the drive's start
    ``move DXF DXR`` the pairs' x-displacements over the next exchange of N steps (m, signed)
    child:  ``FXF FXR XF XR THLF THRF THLR THRR``  the grains' mean x-force on each pair over the exchange (N),
                                                   each pair's displacement from its start (m), the plate
                                                   angles (rad)
    ``checkpoint PATH``  write the LIGGGHTS restart to PATH; child: ``ok``
    ``end``              child: ``NATOMS`` (the spheres now; the parent checks that none was lost) and exits

Each pair's passive hinges follow in.foot's overdamped law (validation.run.hinge.OverdampedHinge), advanced
once per exchange from the torques at its start; a locked foot's rates stay 0.  The six rates and speeds the
loop redefines are redefined in one order every exchange (docs/references.md, LIGGGHTS 3.8's variable list).
"""
from __future__ import annotations

import json
import math
import os
import sys

from validation.run.hinge import OverdampedHinge, open_job, set_omega

_ORDER = ("omega_LF", "omega_RF", "omega_LR", "omega_RR", "vxF", "vxR")


def _set(lmp, values):
    for name, value in zip(_ORDER, values):
        set_omega(lmp, name, value)


def main(job_path: str) -> int:
    sys.stdout.flush()
    proto = os.fdopen(os.dup(1), "w")
    os.dup2(2, 1)

    def reply(values):
        proto.write(" ".join(repr(float(v)) for v in values) + "\n")
        proto.flush()

    job = json.loads(open(job_path).read())
    v = {k: float(x) for k, x in job["variables"].items()}
    law = job["law"]
    n = int(v["steps_per_exchange"])
    lmp = open_job(job)
    dt = lmp.equal("dt")
    th_max, th_closed = math.radians(law["theta_max_deg"]), math.radians(law["theta_closed_deg"])
    laws = None if law["locked"] else [OverdampedHinge(law["hinge_damping_Nms"], law["omega_cap_rad_s"], th_max,
                                                       th_closed) for _ in range(4)]
    x_front, x_rear = v["x_front"], v["x_rear"]
    resume = v["resume"] > 0
    _set(lmp, (0.0,) * 6)          # redefined once before the first run with pre yes (the list's order)
    if resume:
        lmp.command("run 0")       # the forces at the checkpoint's step (a restart holds none)
    else:
        step = int(round(lmp.equal("step_now")))
        n_settle = int(round(lmp.equal("n_settle")))
        # settle the grains around the resting feet, ending on a multiple of n (ave/time's output steps)
        lmp.command(f"run {n_settle + (-(step + n_settle)) % n}")
    natoms = int(round(lmp.equal("n_start")))
    reply((dt, n, natoms))
    for line in sys.stdin:
        words = line.split()
        if not words:
            continue
        if words[0] == "end":
            break
        if words[0] == "checkpoint" and len(words) == 2:
            lmp.command(f"write_restart {words[1]}")
            proto.write("ok\n")
            proto.flush()
            continue
        if words[0] != "move" or len(words) != 3:
            raise ValueError(f"burrower_child: unknown command {line.strip()!r}")
        dxf, dxr = float(words[1]), float(words[2])
        if laws is None:
            rates = (0.0, 0.0, 0.0, 0.0)
        else:
            wlf = laws[0].step(lmp.equal("tauLF"), lmp.equal("thLF"), dt * n)
            wrf = laws[1].step(lmp.equal("tauRF"), lmp.equal("thRF"), dt * n)
            wlr = laws[2].step(lmp.equal("tauLR"), lmp.equal("thLR"), dt * n)
            wrr = laws[3].step(lmp.equal("tauRR"), lmp.equal("thRR"), dt * n)
            rates = (-wlf, wrf, -wlr, wrr)      # rotation about +z: a left plate opens with negative omega_z
        _set(lmp, rates + (dxf / (n * dt), dxr / (n * dt)))
        lmp.command(f"run {n} pre no post no")
        reply((lmp.equal("fxF_mean"), lmp.equal("fxR_mean"), lmp.equal("hxF") - x_front,
               lmp.equal("hxR") - x_rear, lmp.equal("thLF"), lmp.equal("thRF"), lmp.equal("thLR"),
               lmp.equal("thRR")))
    _set(lmp, (0.0,) * 6)
    natoms = int(round(lmp.equal("n_start")))
    lmp.close()
    reply((natoms,))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
