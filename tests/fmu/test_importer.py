"""The FMU as an importer nobody here wrote uses it: every declared start value written first, the paper's
designs as SSP parameter sets, the stop time, the corner cases of doStep, declared bounds, the status
functions, log categories and the warnings for ignored inputs."""
import math
import zipfile

import numpy as np
import pytest

from fmu import harness as H
from rft_model import designs as D
from rft_model import locomotion as L
from rft_model.references import value

pytestmark = pytest.mark.fmu
RTOL = 1e-9
PERIOD_S = value("period_45FJ_100mm_s")
N_CYCLES = 3


def write_every_start_value(s: H.Slave):
    """What many importers do: every variable with a declared start value (parameters and inputs) is set
    to it, through the setter of its type."""
    for v in s.md.modelVariables:
        if v.start is None or v.causality not in ("parameter", "input"):
            continue
        start = v.start
        if v.type in ("Real", "Float64"):
            value = float(start)
        elif v.type == "Boolean":
            value = start in (True, "true", "1", 1)
        else:
            value = int(start)
        s.set(**{v.name: value})


def parameter_set(design: str):
    """The design's parameter set as shipped in the FMU (resources/parameter_sets/<design>.ssv), read with
    fmpy's SSP reader (which checks it against the SSV schema)."""
    from fmpy.ssp.ssd import read_ssv
    return read_ssv(str(H.FMU_PATHS[2]), resource=f"resources/parameter_sets/{design}.ssv")


def run_cycles(s: H.Slave) -> float:
    s.step(N_CYCLES * PERIOD_S)
    return s.get("translation_ratio")


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("design", list(D.DESIGNS))
def test_parameter_set_after_every_start_value_gives_the_design(design, version):
    """Acceptance of item 1: all declared start values written, then the design's .ssv: R_T equals
    rft_model's for that design to 1e-9; the same through design = <name>."""
    want = L.burrow(D.DESIGNS[design], 0.100, PERIOD_S, n_cycles=N_CYCLES).translation_ratio
    ps = parameter_set(design)
    assert sorted(p.name for p in ps.parameters) == sorted(
        v.name for v in H.unzipped(2)[1].modelVariables if v.name in H.DESIGN_PARAMETERS)
    s = H.Slave(version)
    write_every_start_value(s)
    for p in ps.parameters:
        assert p.type == "Real"
        s.set(**{p.name: float(p.value)})
    s.init()
    assert s.exit_status == 0                       # no preset, nothing ignored: no warning
    got = run_cycles(s)
    s.free()
    assert got == pytest.approx(want, rel=RTOL, abs=1e-15), design
    # the same importer selecting the design by name
    s = H.Slave(version)
    write_every_start_value(s)
    s.set(design=design)
    s.init()
    assert s.exit_status == 0                       # the start values are written, none differs: no warning
    assert run_cycles(s) == pytest.approx(want, rel=RTOL, abs=1e-15), design
    s.free()


def test_parameter_sets_are_in_the_archive_and_no_start_value_is_contradicted():
    with zipfile.ZipFile(H.FMU_PATHS[2]) as z:
        names = set(z.namelist())
    for design in D.DESIGNS:
        assert f"resources/parameter_sets/{design}.ssv" in names
    # the default: design = parameters, so every design parameter's start value is the value in use
    md = H.unzipped(2)[1]
    design = next(v for v in md.modelVariables if v.name == "design")
    assert int(design.start) == H.design_index("parameters")
    s = H.Slave(2).init()
    for v in md.modelVariables:
        if v.name in H.DESIGN_PARAMETERS:
            assert s.get(v.name) == float(v.start), v.name
    s.free()


@pytest.mark.parametrize("version", [2, 3])
def test_stop_time_is_honoured(version):
    s = H.Slave(version).init(stop_time=2 * PERIOD_S)
    s.step(PERIOD_S)
    s.step(PERIOD_S * (1 + 1e-13))                  # an importer's roundoff at the end is accepted
    before = s.outputs()
    with pytest.raises(H.FmiCallError, match=r"ends past the stop time 12.199999999999999 s given at set-up"):
        s.step(0.01)
    assert s.outputs() == before                    # refused before anything changed
    s.free()
    s = H.Slave(version).init()                     # no stop time: any step
    s.step(100.0)
    s.free()
    s = H.Slave(version)
    with pytest.raises(H.FmiCallError, match="stopTime must be finite and >= startTime"):
        s.init(start_time=5.0, stop_time=1.0)
    s.free()


@pytest.mark.parametrize("version", [2, 3])
def test_step_of_zero_and_negative_are_refused(version):
    s = H.Slave(version).init()
    for h in (0.0, -0.1, float("nan")):
        with pytest.raises(H.FmiCallError, match=r"communicationStepSize > 0"):
            s.step(h)
    s.free()


@pytest.mark.parametrize("version", [2, 3])
def test_every_declared_bound_is_accepted_and_nothing_beyond(version):
    md = H.unzipped(version)[1]
    checked = 0
    for v in md.modelVariables:
        if v.causality not in ("parameter", "input") or v.type not in ("Real", "Float64", "Integer", "Int32"):
            continue
        for bound, beyond in ((v.min, -math.inf), (v.max, math.inf)):
            if bound is None:
                continue
            s = H.Slave(version)
            value = float(bound) if v.type in ("Real", "Float64") else int(bound)
            s.set(**{v.name: value})                # the declared bound itself: accepted
            assert s.get(v.name) == value
            outside = np.nextafter(float(bound), beyond) if v.type in ("Real", "Float64") else \
                int(bound) + (1 if beyond > 0 else -1)
            with pytest.raises(H.FmiCallError, match=f"{v.name} must be"):
                s.set(**{v.name: outside})
            s.free()
            checked += 1
    assert checked >= 25, checked


def test_fmi2_status_functions_are_consistent():
    s = H.Slave(2).init()
    s.step(1.0)
    from fmpy.fmi2 import (
        fmi2DoStepStatus,
        fmi2LastSuccessfulTime,
        fmi2PendingStatus,
        fmi2Terminated,
    )
    for kind in (fmi2DoStepStatus, fmi2PendingStatus):
        with pytest.raises(H.FmiCallError, match="never returns fmi2Pending"):
            s._call(s.fmu.getStatus, kind)
    assert s._call(s.fmu.getRealStatus, fmi2LastSuccessfulTime) == 1.0
    assert s._call(s.fmu.getBooleanStatus, fmi2Terminated) is False
    # the raw function returns fmi2Error (3), the level it logs at
    from ctypes import byref, c_int
    value = c_int(0)
    n = len(s.messages)
    assert s.fmu.dll.fmi2GetStatus(s.fmu.component, fmi2DoStepStatus, byref(value)) == 3
    assert len(s.messages) == n + 1
    s.free()


@pytest.mark.parametrize("version", [2, 3])
def test_log_categories(version):
    md = H.unzipped(version)[1]
    assert [c.name for c in md.logCategories] == ["logEvents", "logStatusWarning", "logStatusError"]
    s = H.Slave(version)
    with pytest.raises(H.FmiCallError, match='no log category "logEverything"'):
        s._call(s.fmu.setDebugLogging, True, ["logEverything"])
    s._call(s.fmu.setDebugLogging, True, ["logEvents"])
    s.init(design="60-FJ", stroke_m=0.05)
    assert any("design 60-FJ" in m and "internal drive (triangle)" in m for m in s.messages), s.messages
    s.free()
    s = H.Slave(version)                            # events are off unless asked for
    s.init()
    assert s.messages == []
    s.free()


@pytest.mark.parametrize("version", [2, 3])
def test_ignored_inputs_warn(version):
    # set before initialisation: the end of initialisation says so (status Warning)
    s = H.Slave(version)
    s.set(actuator_extension_m=0.02, rear_force_input_N=3.0)
    s.init()
    assert s.exit_status == 1
    assert any("actuator_extension_m = 0.02 is ignored: drive_mode is internal" in m for m in s.messages)
    assert any("rear_force_input_N = 3 is ignored: rear_force_external is false" in m for m in s.messages)
    # set in step mode: that call returns Warning and logs
    n = len(s.messages)
    setter = s.fmu.fmi2SetReal if version == 2 else s.fmu.fmi3SetFloat64
    from ctypes import c_double, c_uint
    vr = (c_uint * 1)(s.vars["front_force_input_N"].valueReference)
    val = (c_double * 1)(2.5)
    status = setter(s.fmu.component, vr, 1, val) if version == 2 else setter(s.fmu.component, vr, 1, val, 1)
    assert status == 1
    assert "front_force_input_N = 2.5 is ignored: front_force_external is false" in s.messages[n]
    s.step(1.0)                                     # and the input had no effect
    ref = H.Slave(version).init()
    ref.step(1.0)
    assert s.outputs() == ref.outputs()
    s.free(), ref.free()
    # used inputs, and inputs at their start values, are silent
    s = H.Slave(version).init(drive_mode="external", front_force_external=True)
    s.set(actuator_extension_m=0.01, front_force_input_N=2.0, rear_force_input_N=0.0)
    s.step(0.1)
    assert s.messages == [] and s.exit_status == 0
    s.free()
