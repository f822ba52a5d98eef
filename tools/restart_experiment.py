"""What a LIGGGHTS restart loses on the tiny burrower (issue 22 item 5; docs/burrower.md, "The restart is not
bitwise").  A one-off experiment, kept so that it can be repeated; not part of the suite.

The tiny folding burrower is driven open-loop: the moves of a finished run's table (each exchange's
sign * phi * de for the front, -sign * (1 - phi) * de for the rear, as the master sent them) are replayed, so
every variant gets the same input and only the DEM state can differ.  At exchange X the variant does:

    plain       nothing (the reference)
    run0        a `run 0` (a second setup at the same step: forces recomputed, lists rebuilt)
    write       write_restart, then goes on in the same process
    write+run0  write_restart and `run 0` (what the resumed child does, without leaving the process)
    resume      a new process from that restart (in.burrower resume = 1, `run 0`: the child's resume)

and prints the grains' mean x-force on each pair over exchanges X+1..X+K against plain's.  The variants
with a setup at X dump every grain's force there (setup.VARIANT.txt: id, x, y, z, vx, f, omega_x, torque_x),
so that write+run0 and resume can be compared grain by grain.

    .venv/bin/python tools/restart_experiment.py TABLE.csv.gz OUT_DIR [X] [K]

One LIGGGHTS process at a time (each variant in a child process of its own).
"""
from __future__ import annotations

import csv
import gzip
import io
import json
import math
import subprocess
import sys
from pathlib import Path

VARIANTS = ("plain", "run0", "write", "write+run0", "resume")


def _moves(table: Path, stroke_m: float, n_half: int) -> list[tuple[float, float]]:
    rows = list(csv.DictReader(io.StringIO(gzip.decompress(table.read_bytes()).decode())))
    de = stroke_m / n_half
    out = []
    for r in rows:
        sign = 1 if float(r["extension"]) == 1.0 else -1
        phi = float(r["phi"])
        out.append((sign * phi * de, -sign * (1.0 - phi) * de))
    return out


def _variant(job_path: Path, moves_path: Path, x: int, k: int, variant: str, out: Path):
    from validation.run.burrower_child import _set
    from validation.run.hinge import Liggghts, OverdampedHinge
    job = json.loads(job_path.read_text())
    moves = json.loads(moves_path.read_text())
    law = job["law"]
    n = int(float(job["variables"]["steps_per_exchange"]))
    restart = out / "exp.restart"
    resume = variant == "resume"
    args = ["liggghts", "-log", str(out / f"log.{variant}"), "-screen", str(out / f"screen.{variant}")]
    variables = dict(job["variables"], resume="1" if resume else "0")
    paths = dict(job["paths"], status_file=str(out / f"status.{variant}"))
    if resume:
        paths["bed_restart"] = str(restart)
    for name, value in list(variables.items()) + list(paths.items()):
        args += ["-var", name, value]
    lmp = Liggghts(args)
    lmp.file(job["deck"])
    dt = lmp.equal("dt")
    laws = [OverdampedHinge(law["hinge_damping_Nms"], law["omega_cap_rad_s"], math.radians(law["theta_max_deg"]),
                            0.0) for _ in range(4)]
    _set(lmp, (0.0,) * 6)
    dump = f"dump dset all custom 1 {out}/setup.{variant}.txt id x y z vx fx fy fz omegax tqx"
    if resume:
        lmp.command(dump)
        lmp.command("run 0")
        lmp.command("undump dset")
    else:
        step = int(round(lmp.equal("step_now")))
        n_settle = int(round(lmp.equal("n_settle")))
        lmp.command(f"run {n_settle + (-(step + n_settle)) % n}")
    first = x if resume else 0
    rows = []
    for i in range(first, x + k):
        if i == x and not resume:
            if variant in ("write", "write+run0"):
                lmp.command(f"write_restart {restart}")
            if variant in ("run0", "write+run0"):
                lmp.command(dump)
                lmp.command("run 0")
                lmp.command("undump dset")
        dxf, dxr = moves[i]
        w = [laws[j].step(lmp.equal(t), lmp.equal(a), dt * n) for j, (t, a) in
             enumerate((("tauLF", "thLF"), ("tauRF", "thRF"), ("tauLR", "thLR"), ("tauRR", "thRR")))]
        _set(lmp, (-w[0], w[1], -w[2], w[3], dxf / (n * dt), dxr / (n * dt)))
        lmp.command(f"run {n} pre no post no")
        rows.append([i + 1, lmp.equal("fxF_mean"), lmp.equal("fxR_mean"), lmp.equal("thLF")])
    lmp.close()
    (out / f"forces.{variant}.json").write_text(json.dumps(rows))


def main(argv: list[str]) -> int:
    if argv[:1] == ["--variant"]:
        _variant(Path(argv[1]), Path(argv[2]), int(argv[3]), int(argv[4]), argv[5], Path(argv[6]))
        return 0
    from validation.run.burrower import write_job
    from validation.spec.burrower_plans import load_plan, plan_path
    table, out = Path(argv[0]), Path(argv[1]).resolve()
    x = int(argv[2]) if len(argv) > 2 else 100
    k = int(argv[3]) if len(argv) > 3 else 20
    _, cases = load_plan(plan_path("tiny"))
    case = next(c for c in cases if c.scene.foot == "folding")
    job = write_job(case.scene, case.bed_for(case.seeds[0]), out)
    n_half = case.scene.exchanges_per_half(case.bed.dt_s)
    (out / "moves.json").write_text(json.dumps(_moves(table, case.scene.stroke_m, n_half)))
    res = {}
    for v in ("plain", "run0", "write+run0", "resume", "write"):     # resume reads write+run0's restart
        subprocess.run([sys.executable, __file__, "--variant", str(job), str(out / "moves.json"), str(x), str(k),
                        v, str(out)], check=True)
        res[v] = json.loads((out / f"forces.{v}.json").read_text())
    ref = {r[0]: r for r in res["plain"]}
    print(f"exchange X = {x}; the mean x-force on the front pair (N) and each variant's difference from plain")
    for v in VARIANTS:
        after = [r for r in res[v] if r[0] > x]
        d = [(r[0], r[1] - ref[r[0]][1], r[2] - ref[r[0]][2]) for r in after]
        show = ", ".join(f"{e}: {df:+.3e}/{dr:+.3e}" for e, df, dr in d[:3] + d[-1:])
        before = max((abs(r[1] - ref[r[0]][1]) for r in res[v] if r[0] <= x), default=0.0)
        print(f"{v:11s} before X max |d| {before:.1e}; after (exchange: front/rear N) {show}")
    print("plain front force:", ", ".join(f"{r[0]}: {r[1]:.4f}" for r in res["plain"] if r[0] > x)[:200])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
