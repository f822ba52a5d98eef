"""The library-loop hinge: a hinge law with state between steps, stepped from Python through libliggghts.

The derivation and the choices behind it: docs/dem.md, section validation.run.hinge.
"""
from __future__ import annotations

import ctypes
import ctypes.util
import json
import math
import sys
import time
from dataclasses import dataclass

LIB_NAMES = ("liggghts", "libliggghts.so.3", "libliggghts.so.3.8.0")


@dataclass
class OverdampedHinge:
    """omega = w_cap u / (1 + |u|), u = tau / (c w_cap); zero when pushed past a stop (same as in.foot)."""
    damping_Nms: float
    omega_cap: float
    theta_max: float
    theta_closed: float

    def step(self, tau: float, theta: float, dt: float) -> float:
        u = tau / (self.damping_Nms * self.omega_cap)
        omega = self.omega_cap * u / (1.0 + abs(u))
        if (theta >= self.theta_max and tau > 0) or (theta <= self.theta_closed and tau < 0):
            return 0.0
        return omega


@dataclass
class InertialHinge:
    """I domega/dt = tau - c omega with the plate's inertia about its hinge; held rigid at the stops."""
    inertia_kgm2: float
    damping_Nms: float
    omega_cap: float
    theta_max: float
    theta_closed: float
    omega: float = 0.0

    def step(self, tau: float, theta: float, dt: float) -> float:
        # implicit in the damping term: stable for any c dt / I
        omega = (self.omega + dt * tau / self.inertia_kgm2) / (1.0 + dt * self.damping_Nms / self.inertia_kgm2)
        omega = max(-self.omega_cap, min(self.omega_cap, omega))
        if (theta >= self.theta_max and omega > 0) or (theta <= self.theta_closed and omega < 0):
            omega = 0.0
        self.omega = omega
        return omega


def plate_inertia_kgm2(density: float, l: float, h: float, t: float) -> float:
    """Moment of inertia of a plate l x h x t about its edge of length h."""
    return density * l * h * t * (l * l + t * t) / 3.0


def load_library():
    for name in LIB_NAMES:
        path = ctypes.util.find_library(name) if "." not in name else name
        if not path:
            continue
        try:
            return ctypes.CDLL(path, mode=ctypes.RTLD_GLOBAL)
        except OSError:
            continue
    raise OSError("libliggghts not found (install the Debian package libliggghts3 / liggghts)")


class Liggghts:
    """A minimal ctypes wrapper of the LAMMPS C interface that libliggghts exports."""

    def __init__(self, args: list[str]):
        self.lib = lib = load_library()
        lib.lammps_open_no_mpi.argtypes = [ctypes.c_int, ctypes.POINTER(ctypes.c_char_p),
                                           ctypes.POINTER(ctypes.c_void_p)]
        lib.lammps_command.argtypes = [ctypes.c_void_p, ctypes.c_char_p]
        lib.lammps_command.restype = ctypes.c_char_p
        lib.lammps_file.argtypes = [ctypes.c_void_p, ctypes.c_char_p]
        lib.lammps_extract_variable.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_char_p]
        lib.lammps_extract_variable.restype = ctypes.c_void_p
        lib.lammps_free.argtypes = [ctypes.c_void_p]
        lib.lammps_close.argtypes = [ctypes.c_void_p]
        argv = (ctypes.c_char_p * len(args))(*[a.encode() for a in args])
        self.handle = ctypes.c_void_p()
        lib.lammps_open_no_mpi(len(args), argv, ctypes.byref(self.handle))

    def file(self, path: str):
        self.lib.lammps_file(self.handle, path.encode())

    def command(self, text: str):
        self.lib.lammps_command(self.handle, text.encode())

    def equal(self, name: str) -> float:
        """Value of an equal-style variable (the library mallocs it; we free it)."""
        ptr = self.lib.lammps_extract_variable(self.handle, name.encode(), None)
        if not ptr:
            raise RuntimeError(f"variable {name} not found")
        value = ctypes.cast(ptr, ctypes.POINTER(ctypes.c_double))[0]
        self.lib.lammps_free(ptr)
        return value

    def close(self):
        self.lib.lammps_close(self.handle)


def open_job(job: dict) -> Liggghts:
    """The LIGGGHTS instance of a coupled child's job (validation.run.hybrid_child, validation.run.burrower_child),
    its deck read: the job's log and screen files, then every variable and every path as a -var, in that order."""
    args = ["liggghts", "-log", job["log"], "-screen", job["screen"]]
    for name, value in list(job["variables"].items()) + list(job["paths"].items()):
        args += ["-var", name, value]
    lmp = Liggghts(args)
    lmp.file(job["deck"])
    return lmp


def set_omega(lmp: Liggghts, name: str, value: float):
    """Redefine an equal-style variable to a number (a float we computed, printed with all its digits)."""
    if not math.isfinite(value):
        raise ValueError(f"hinge law gave a non-finite omega for {name}")
    lmp.command(f"variable {name} equal {float(value)!r}")


def main(job_path: str) -> int:
    job = json.loads(open(job_path).read())
    v = {k: float(x) for k, x in job["variables"].items()}
    # the screen is this process's stdout (a file, line-buffered by the parent's stdbuf): "-screen none"
    # crashes LIGGGHTS's STL reader, and a LIGGGHTS error->one() aborts without flushing stdio
    args = ["liggghts", "-log", job["log"]]
    for name, value in list(job["variables"].items()) + list(job["paths"].items()):
        args += ["-var", name, value]
    lmp = Liggghts(args)
    lmp.file(job["deck"])
    dt = lmp.equal("dt")
    n_drive = int(lmp.equal("n_drive"))
    th_max, th_closed = math.radians(v["theta_max_deg"]), math.radians(v["theta_closed_deg"])
    plates = v["plates"] > 0
    if job["law"] == "overdamped":
        laws = [OverdampedHinge(v["hinge_damping"], v["omega_cap"], th_max, th_closed) for _ in range(2)]
    elif job["law"] == "inertial":
        inertia = plate_inertia_kgm2(v["body_density"], v["l"], v["h"], v["t"])
        laws = [InertialHinge(inertia, v["hinge_damping"], v["omega_cap"], th_max, th_closed) for _ in range(2)]
    else:
        raise ValueError(f"unknown hinge law {job['law']!r}")
    k = int(job["steps_per_call"])
    t_lib = 0.0
    t0 = time.perf_counter()
    done = 0
    first = True
    while done < n_drive:
        ta = time.perf_counter()
        if plates:
            w_left = laws[0].step(lmp.equal("tauL"), lmp.equal("thL"), dt * k)
            w_right = laws[1].step(lmp.equal("tauR"), lmp.equal("thR"), dt * k)
            set_omega(lmp, "omega_z_left", -w_left)
            set_omega(lmp, "omega_z_right", w_right)
        t_lib += time.perf_counter() - ta
        n = min(k, n_drive - done)
        lmp.command(f"run {n}" if first else f"run {n} pre no post no")
        first = False
        done += n
    t_total = time.perf_counter() - t0
    lmp.file(job["finish"])
    lmp.close()
    with open(job["timing_file"], "w") as f:
        json.dump({"drive_wall_s": t_total, "python_law_s": t_lib, "n_steps": n_drive, "steps_per_call": k}, f)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
