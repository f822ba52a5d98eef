"""Run the built FMUs and SSPs in two more co-simulation masters than fmpy: OSP libcosim (libcosimpy) and
ecos (ecospy), both from their PyPI wheels.  Each run returns the recorded variables at every communication
point after t0 (one row per step), as {name: numpy array} with "time".

    run_libcosim(path, step_s, n_steps, names, initial={...})   path: .ssp, an extracted SSP's variant .ssd, or .fmu
    run_ecos(path, step_s, n_steps, names, parameter_set=None, initial={...})   path: .ssp or .fmu

names: "component.variable" (the component of an .fmu is "burrower"); initial: start values
{"component.variable": value} written before initialisation through the masters' own API (only used for
the single-FMU runs: the SSPs carry their parameters).  The variables' types are read from the model
description (Real, Integer, Boolean; the Integer forms of the mode switches are what these masters reach).
"""
from __future__ import annotations

import tempfile
import zipfile
from pathlib import Path
from xml.etree import ElementTree

import numpy as np

#: libcosim counts time in integer nanoseconds
NS = 1_000_000_000


def _fmu_types(fmu: Path) -> dict:
    """{variable name: 'Real' | 'Integer' | 'Boolean' | 'Enumeration'} from an FMU's modelDescription.xml."""
    with zipfile.ZipFile(fmu) as z:
        root = ElementTree.fromstring(z.read("modelDescription.xml"))
    types = {}
    if root.get("fmiVersion") == "2.0":
        for sv in root.iter("ScalarVariable"):
            types[sv.get("name")] = next(iter(sv)).tag
    else:
        t3 = {"Float64": "Real", "Int32": "Integer", "Boolean": "Boolean", "Enumeration": "Enumeration"}
        for el in root.find("ModelVariables"):
            types[el.get("name")] = t3.get(el.tag, el.tag)
    return types


def _types(path: Path) -> dict:
    """{"component.variable": type} of an .fmu (component "burrower"), an .ssp, or an extracted SSP's .ssd."""
    ns = "{http://ssp-standard.org/SSP1/SystemStructureDescription}"
    path = Path(path)
    if path.suffix == ".fmu":
        return {f"burrower.{n}": t for n, t in _fmu_types(path).items()}
    with tempfile.TemporaryDirectory(prefix="ssp_types_") as tmp:
        if path.suffix == ".ssp":
            with zipfile.ZipFile(path) as z:
                z.extractall(tmp)
            d, ssd = Path(tmp), Path(tmp) / "SystemStructure.ssd"
        else:
            d, ssd = path.parent, path
        return {f"{c.get('name')}.{n}": t for c in ElementTree.parse(ssd).getroot().iter(f"{ns}Component")
                for n, t in _fmu_types(d / c.get("source")).items()}


def run_libcosim(path, step_s: float, n_steps: int, names: list[str], initial: dict | None = None,
                 log_level: str = "ERROR") -> dict:
    """libcosim's fixed-step master: an SSP (its default parameter set, the first bound on each component,
    is applied by libcosim itself) or one FMU as the slave "burrower" (initial values through
    cosim_execution_set_*_initial_value).  log_level: libcosim's (its messages go to stderr)."""
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave
    log_output_level(getattr(CosimLogLevel, log_level))
    path = Path(path)
    types = _types(path)
    step_ns = round(step_s * NS)
    assert abs(step_ns - step_s * NS) < 1e-3, "libcosim needs a step of whole nanoseconds"
    if path.suffix == ".fmu":
        ex = CosimExecution.from_step_size(step_ns)
        slave = CosimLocalSlave(fmu_path=str(path.resolve()), instance_name="burrower")
        ex.add_local_slave(slave)
    else:
        ex = CosimExecution.from_ssp_file(str(path.resolve()), step_size=step_ns)
    vrefs = {}
    for comp in {n.split(".", 1)[0] for n in [*names, *(initial or {})]}:
        idx = ex.slave_index_from_instance_name(comp)
        assert idx is not None, comp
        vrefs.update({f"{comp}.{v.name.decode()}": (idx, v.reference) for v in ex.slave_variables(idx)})
    kind = {"Real": CosimVariableType.REAL, "Integer": CosimVariableType.INTEGER,
            "Boolean": CosimVariableType.BOOLEAN}
    for name, value in (initial or {}).items():
        idx, vr = vrefs[name]
        t = types[name]
        ok = {"Real": ex.real_initial_value, "Integer": ex.integer_initial_value,
              "Boolean": ex.boolean_initial_value}[t](idx, vr, value)
        assert ok, f"libcosim refused the initial value {name} = {value!r}"
    obs = CosimObserver.create_time_series(buffer_size=n_steps + 10)
    ex.add_observer(obs)
    for name in names:
        assert name in vrefs, f"libcosim does not offer {name}"
        idx, vr = vrefs[name]
        assert obs.start_time_series(idx, vr, kind[types[name]])
    assert ex.step(n_steps), "libcosim failed to step"
    out = {}
    for name in names:
        idx, vr = vrefs[name]
        get = obs.time_series_real_samples if types[name] == "Real" else obs.time_series_integer_samples
        t_ns, steps, values = get(idx, vr, from_step=1, sample_count=n_steps)
        assert list(steps) == list(range(1, n_steps + 1)), f"{name}: libcosim recorded steps {steps[:3]}..."
        out[name] = np.array(values, dtype=float)
        out["time"] = np.array(t_ns, dtype=np.int64) / NS
    return out


def run_ecos(path, step_s: float, n_steps: int, names: list[str], parameter_set: str | None = None,
             initial: dict | None = None) -> dict:
    """ecos's fixed-step master: an SSP (parameter_set: the name of a parameter set bound in it; ecos applies
    none unless named) or one FMU (FMI 2.0 or 3.0) as the instance "burrower" (initial values set before
    init, applied by ecos at initialisation)."""
    from ecospy import (
        EcosLib,
        EcosSimulation,
        EcosSimulationStructure,
        SimulationListener,
    )
    EcosLib.set_log_level("err")
    path = Path(path)
    types = _types(path)
    get = {"Real": "get_real", "Integer": "get_integer", "Boolean": "get_bool"}
    setter = {"Real": "set_real", "Integer": "set_integer", "Boolean": "set_bool"}
    ident = {n: n.replace(".", "::", 1) for n in [*names, *(initial or {})]}
    rows = []

    class Recorder(SimulationListener):
        def post(self, info):
            rows.append([info.time] + [getattr(sim, get[types[n]])(ident[n]) for n in names])

    if path.suffix == ".fmu":
        structure = EcosSimulationStructure()
        structure.add_model("burrower", str(path.resolve()))
        sim = EcosSimulation(structure=structure, step_size=step_s)
    else:
        sim = EcosSimulation(ssp_path=str(path.resolve()), step_size=step_s)
    try:
        for name, value in (initial or {}).items():
            getattr(sim, setter[types[name]])(ident[name], value)
        assert sim.init(parameter_set=parameter_set), f"ecos failed to initialise: {EcosLib.get_last_error()}"
        sim.add_listener("recorder", Recorder())
        sim.step(n_steps)
        sim.terminate()
    finally:
        sim.free()
    a = np.array(rows, dtype=float)
    assert a.shape == (n_steps, len(names) + 1), a.shape
    return {"time": a[:, 0], **{n: a[:, i + 1] for i, n in enumerate(names)}}
