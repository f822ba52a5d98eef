"""Drive the built FMUs through fmpy (FMU2Slave / FMU3Slave), and the matching rft_model references.

Used by tests/test_fmu_*.py and fmu.bench.  Variables are set and read by name;
log messages are collected in ``Slave.messages``.
"""
from __future__ import annotations

import atexit
import shutil
import tempfile
from pathlib import Path

import numpy as np

from fmu import variables
from rft_model import halfstroke
from rft_model import locomotion as L
from rft_model.designs import DESIGNS

from .generate import DEM_PARAMETERS

ROOT = Path(__file__).resolve().parents[1]
BUILD = ROOT / "build" / "fmu"
FMU_PATHS = {2: BUILD / "OrigamiBurrower.fmu", 3: BUILD / "OrigamiBurrower_fmi3.fmu"}
OUTPUTS = ("x_front_m", "x_rear_m", "x_body_m", "theta_front_rad", "theta_rear_rad", "force_front_N",
           "force_rear_N", "actuator_force_N", "extension_m", "net_displacement_m", "translation_ratio",
           "actuator_work_J", "cycle_work_J", "mean_power_W", "translation_ratio_paper_window")


def _design_parameters() -> tuple:
    return tuple(v.name for v in variables.variables() if v.design_field)


#: The design parameters (the design fields of fmu/generate.py's variable table): what a parameter set sets
DESIGN_PARAMETERS = _design_parameters()
ENUM_VALUES = {"drive_mode": {"internal": 1, "external": 2}, "waveform": {"triangle": 1, "sine": 2},
               "coupling_mode": {"quasi_static": 1, "dynamic": 2}, "force_law": {"paper": 1, "dem_calibrated": 2}}

_unzipped: dict = {}


def unzipped(version: int) -> tuple[str, object]:
    """(unzip directory, model description) of a built FMU, extracted once per process."""
    from fmpy import extract, read_model_description
    if version not in _unzipped:
        path = FMU_PATHS[version]
        if not path.exists():
            raise FileNotFoundError(f"{path} is missing: run `make fmu`")
        d = tempfile.mkdtemp(prefix=f"burrower_fmi{version}_")
        extract(str(path), d)
        _unzipped[version] = (d, read_model_description(str(path)))
    return _unzipped[version]


def design_index(name: str) -> int:
    """The FMU's DesignPreset item of a design name, or of "parameters" (the design parameters as set)."""
    names = list(DESIGNS) + ["parameters"]
    return names.index(name) + 1


class FmiCallError(RuntimeError):
    pass


class Slave:
    """One FMU instance, driven call by call."""

    def __init__(self, version: int = 2, name: str = "burrower", logging: bool = False):
        from fmpy.fmi2 import (
            FMU2Slave,
            calloc,
            fmi2CallbackAllocateMemoryTYPE,
            fmi2CallbackFreeMemoryTYPE,
            fmi2CallbackFunctions,
            fmi2CallbackLoggerTYPE,
            free,
        )
        from fmpy.fmi3 import FMU3Slave
        self.version = version
        self.messages: list[str] = []
        d, md = unzipped(version)
        self.md = md
        self.vars = {v.name: v for v in md.modelVariables}
        if version == 2:
            self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier,
                                 instanceName=name)

            def log2(env, inst, status, cat, msg):
                self.messages.append(msg.decode())
            cb = fmi2CallbackFunctions()
            cb.logger = fmi2CallbackLoggerTYPE(log2)
            cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
            cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
            self._cb = cb
            self.fmu.instantiate(callbacks=cb, loggingOn=logging)
        else:
            self.fmu = FMU3Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier,
                                 instanceName=name)

            def log3(env, status, cat, msg):
                self.messages.append(msg.decode())
            self.fmu.instantiate(loggingOn=logging, logMessage=log3)
        self.t = 0.0

    # calls that raise FmiCallError (with the logged message) on a non-OK status -------------------
    def _call(self, f, *args):
        n = len(self.messages)
        try:
            return f(*args)
        except Exception as e:   # fmpy raises FMICallException on fmiError
            raise FmiCallError(" | ".join(self.messages[n:]) or str(e)) from e

    def set(self, **values):
        for name, value in values.items():
            v = self.vars[name]
            if isinstance(value, str):
                value = ENUM_VALUES[name][value] if name in ENUM_VALUES else design_index(value)
            vr = [v.valueReference]
            if v.type in ("Real", "Float64"):
                self._call(self.fmu.setReal if self.version == 2 else self.fmu.setFloat64, vr, [float(value)])
            elif v.type == "Boolean":
                self._call(self.fmu.setBoolean, vr, [bool(value)])
            elif v.type == "Enumeration":
                self._call(self.fmu.setInteger if self.version == 2 else self.fmu.setInt64, vr, [int(value)])
            else:
                self._call(self.fmu.setInteger if self.version == 2 else self.fmu.setInt32, vr, [int(value)])

    def get(self, name):
        v = self.vars[name]
        vr = [v.valueReference]
        if v.type in ("Real", "Float64"):
            return self._call(self.fmu.getReal if self.version == 2 else self.fmu.getFloat64, vr)[0]
        if v.type == "Boolean":
            return self._call(self.fmu.getBoolean, vr)[0]
        if v.type == "Enumeration":
            return self._call(self.fmu.getInteger if self.version == 2 else self.fmu.getInt64, vr)[0]
        return self._call(self.fmu.getInteger if self.version == 2 else self.fmu.getInt32, vr)[0]

    def outputs(self) -> dict:
        vrs = [self.vars[n].valueReference for n in OUTPUTS]
        vals = self._call(self.fmu.getReal if self.version == 2 else self.fmu.getFloat64, vrs)
        out = dict(zip(OUTPUTS, vals))
        out["cycle_count"] = self.get("cycle_count")
        return out

    def init(self, start_time: float = 0.0, stop_time: float | None = None, **params):
        """Set-up (start time, optional stop time), the parameters, initialisation; returns the exit status."""
        if self.version == 2:
            self._call(self.fmu.setupExperiment, None, start_time, stop_time)
        self.set(**params)
        if self.version == 2:
            self._call(self.fmu.enterInitializationMode)
        else:
            self._call(self.fmu.enterInitializationMode, None, start_time, stop_time)
        raw = self.fmu.fmi2ExitInitializationMode if self.version == 2 else self.fmu.fmi3ExitInitializationMode
        self.exit_status = self._call(raw, self.fmu.component)      # fmpy's wrapper returns the raw status
        self.t = start_time
        return self

    def refused_initialisation(self, **params) -> list[str]:
        """FMI 2.0: set the parameters, set-up, enter initialisation, and an exit from it that must be
        refused (AssertionError if it is not); the lines the FMU logged on that exit.  The instance stays in
        initialisation, so a corrected value can be set and the exit called again."""
        self.set(**params)
        self._call(self.fmu.setupExperiment, None, 0.0)
        self._call(self.fmu.enterInitializationMode)
        n = len(self.messages)
        try:
            self._call(self.fmu.exitInitializationMode)
        except FmiCallError:
            return self.messages[n:]
        raise AssertionError(f"exitInitializationMode accepted {params}")

    def step(self, h: float, t: float | None = None):
        t = self.t if t is None else t
        self._call(self.fmu.doStep, t, h)
        self.t = t + h

    def step_to(self, t_end: float):
        """One step to t_end (none if already there: FMI refuses a step of 0)."""
        if t_end > self.t:
            self.step(t_end - self.t)

    # FMU state (FMI 2.0 and 3.0 spell the functions differently)
    def _fn(self, v2: str, v3: str):
        return getattr(self.fmu, v2 if self.version == 2 else v3)

    def get_state(self):
        return self._call(self._fn("getFMUstate", "getFMUState"))

    def set_state(self, state):
        self._call(self._fn("setFMUstate", "setFMUState"), state)

    def free_state(self, state):
        self._call(self._fn("freeFMUstate", "freeFMUState"), state)

    def serialize(self, state) -> bytes:
        return self._call(self._fn("serializeFMUstate", "serializeFMUState"), state)

    def deserialize(self, data: bytes):
        return self._call(self._fn("deSerializeFMUstate", "deserializeFMUState"), data)

    def terminate(self):
        self._call(self.fmu.terminate)

    def reset(self):
        self._call(self.fmu.reset)
        self.t = 0.0

    def free(self):
        try:
            self.fmu.terminate()
        except Exception:
            pass
        self.fmu.freeInstance()


def simulate(version: int = 2, output_interval: float | None = None, stop_time: float | None = None,
             start_values: dict | None = None, **kw):
    """fmpy.simulate_fmu on the (once-extracted) FMU."""
    import fmpy
    d, md = unzipped(version)
    sv = {}
    for k, v in (start_values or {}).items():
        if isinstance(v, str):
            v = ENUM_VALUES[k][v] if k in ENUM_VALUES else design_index(v)
        sv[k] = v
    return fmpy.simulate_fmu(d, model_description=md, output_interval=output_interval, stop_time=stop_time,
                             start_values=sv, **kw)


# ---- rft_model references ------------------------------------------------------------------------------


def reference_coupled(times, h, forces, d, period_s: float, stroke_m: float = 0.100):
    """rft_model's external-force law under the FMU's internal triangle drive: the rear pair's force in step
    k is forces[k] (held over the step; a change closes and reopens the half-stroke,
    Burrower.set_external_force); the drive begins a half-stroke at every turning point t = j T/2, a
    communication point within 1e-9 half-periods of one being on it (the FMU's rule).  times: each step's
    start; returns (rows of x_front, x_rear, x_body, work at each step's end, R_T of the last cycle)."""
    b = L.Burrower(d, law=halfstroke.PerPairLaw(d, 0.0, None, forces[0]))
    b.begin_half(+1)
    half_T, k = period_s / 2, 0
    rows = []
    for t, F in zip(times, forces):
        b.set_external_force("rear", F)
        tau = t + h
        tol = 1e-9 * half_T + 4 * np.finfo(float).eps * abs(tau)
        while True:
            tp = (k + 1) * half_T
            sign = +1 if k % 2 == 0 else -1
            if tau < tp - tol:
                b.move_to(L.extension_at("triangle", stroke_m, sign, (tau - k * half_T) / half_T))
                break
            b.move_to(stroke_m if sign > 0 else 0.0)
            b.begin_half(-sign)
            k += 1
            if tau <= tp + tol:
                break
        rows.append((b.x_front, b.x_rear, b.x_body, b.work))
    rt = b.translation_ratio
    return np.array(rows), rt


def fmu_design_params(d) -> dict:
    """FMU parameters that describe an rft_model FootDesign completely."""
    return {"theta_max_rad": d.theta_max_rad, "theta_min_rad": d.theta_min_rad, "l_m": d.l_m, "h_m": d.h_m,
            "w_c_m": d.w_c_m, "depth_m": d.depth_m, "zeta": d.medium.zeta,
            "opening_distance_m": d.opening_distance_m, "closing_distance_m": d.closing_distance_m}


def rel_err(a, b, floor_frac: float = 1e-6) -> float:
    """max |a - b| / max(|b|, floor) with the floor a fraction of the signal's scale (values that pass
    through zero, e.g. forces and positions at the start, are compared against the signal scale)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    scale = max(float(np.max(np.abs(b))), 1e-300)
    return float(np.max(np.abs(a - b) / np.maximum(np.abs(b), floor_frac * scale)))


@atexit.register
def cleanup():
    """Remove the extracted FMUs (also at interpreter exit)."""
    for d, _ in _unzipped.values():
        shutil.rmtree(d, ignore_errors=True)
    _unzipped.clear()


def dem_start_values(parameters: dict) -> dict:
    """The FMU's ten dem_* parameters from a calibration's "parameters" (rft_model.dem_law.DemLawParameters
    .as_dict form), by fmu/generate.py's table of them."""
    return {name: float(parameters[key][i]) for name, _, key, i, *_ in DEM_PARAMETERS}


def fmpy_parameter_set(ssp, name: str):
    """The parameter set `name` bound on a component of an .ssp, as fmpy.ssp.simulate_ssp's parameter_set:
    fmpy does not apply an SSD's bindings and expects the names prefixed by the component ("burrower.x")."""
    from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd, read_ssv
    ssd = read_ssd(str(ssp))
    for component in ssd.system.elements:
        for binding in component.parameterBindings:
            ps = read_ssv(str(ssp), resource=binding.source)
            if ps.name == name:
                return ParameterSet(name=name, parameters=[
                    Parameter(name=f"{component.name}.{p.name}", type=p.type, value=p.value) for p in ps.parameters])
    raise KeyError(f"{ssp} binds no parameter set named {name!r}")
