"""The SSP files run in fmpy.ssp.simulate_ssp: the RFT-only burrower with each design's parameter set, and the
coupling example (the rear pair's force input driven by ForceSignal, a second small FMU) checked against
rft_model's external-force law, step by step; fmpy's documented first-step and step-count behaviour.
(tests/test_fmu_masters.py runs the same archives in libcosim and ecos.)"""
import math
import zipfile

import numpy as np
import pytest

from fmu import descriptions, variables
from fmu import harness as H
from rft_model import designs as D
from rft_model import locomotion as L
from rft_model.references import value

pytestmark = pytest.mark.fmu
PERIOD_S = value("period_45FJ_100mm_s")
STEP_S = PERIOD_S / 100
N_CYCLES = 3
SSP = H.BUILD / descriptions.SSP_BURROWER
SSP_COUPLING = H.BUILD / descriptions.SSP_COUPLING


def test_ssp_archives_hold_what_they_say():
    """The parameter sets are bound on the Component (where libcosim and ecos read them) with unprefixed
    names: six selectable design sets (the default, 45-FJ, first), one variant .ssd per design, the licence."""
    from fmpy.ssp.ssd import (  # fmpy checks both against the SSD schema
        read_ssd,
        read_ssv,
    )
    with zipfile.ZipFile(SSP) as z:
        names = set(z.namelist())
        ssd = z.read("SystemStructure.ssd").decode()
    assert {"SystemStructure.ssd", "resources/OrigamiBurrower.fmu", variables.LICENSE_FILE} <= names
    assert {f"resources/{d}.ssv" for d in D.DESIGNS} | {f"{d}.ssd" for d in D.DESIGNS} <= names
    assert '<ssd:DefaultExperiment startTime="0" stopTime="48.8"/>' in ssd
    assert f'license="{variables.LICENSE_TEXT}"' in ssd
    with zipfile.ZipFile(SSP_COUPLING) as z:
        assert {"resources/OrigamiBurrower.fmu", "resources/ForceSignal.fmu", "resources/coupling.ssv",
                variables.LICENSE_FILE} <= set(z.namelist())
    for p, sets in ((SSP, list(descriptions.SSP_DESIGN_ORDER)), (SSP_COUPLING, ["coupling"])):
        s = read_ssd(str(p))
        assert not s.system.parameterBindings                          # nothing at system level
        burrower = next(e for e in s.system.elements if e.name == "burrower")
        bound = [read_ssv(str(p), resource=b.source) for b in burrower.parameterBindings]
        assert [b.name for b in bound] == sets and sets[0] in ("45-FJ", "coupling")
        md_names = {v.name for v in H.unzipped(2)[1].modelVariables}
        assert all(q.name in md_names for b in bound for q in b.parameters)   # unprefixed FMU variable names
    for d in D.DESIGNS:                                                # each variant binds its design only
        with zipfile.ZipFile(SSP) as z:
            variant = z.read(f"{d}.ssd").decode()
        assert variant.count("<ssd:ParameterBinding ") == 1 and f'source="resources/{d}.ssv"' in variant


@pytest.mark.parametrize("design", list(D.DESIGNS))
def test_simulate_ssp_runs_each_design(design):
    from fmpy.ssp.simulation import simulate_ssp
    r = simulate_ssp(str(SSP), stop_time=N_CYCLES * PERIOD_S, step_size=STEP_S,
                     parameter_set=H.fmpy_parameter_set(SSP, design))
    want = L.burrow(D.DESIGNS[design], 0.100, PERIOD_S, n_cycles=N_CYCLES).translation_ratio
    assert int(r["burrower.cycle_count"][-1]) == N_CYCLES
    assert r["burrower.translation_ratio"][-1] == pytest.approx(want, rel=1e-9)


def test_coupling_example_matches_rft_model_external_force_law():
    from fmpy.ssp.simulation import simulate_ssp
    ps = H.fmpy_parameter_set(SSP_COUPLING, "coupling")
    r = simulate_ssp(str(SSP_COUPLING), stop_time=N_CYCLES * PERIOD_S, step_size=STEP_S, parameter_set=ps)
    # the force the rear pair had in each step: fmpy's master passes, in step k, the signal's output after
    # step k-1 (the force at t_k), and 0 (every connector's initial value) in the first step
    applied = np.concatenate([[0.0], r["burrower.rear_force_input_N"][:-1]])
    t_k = r["time"]
    expected_F = 3.0 + 1.5 * np.sin(2 * math.pi * t_k[1:] / 4.0)
    np.testing.assert_allclose(applied[1:], expected_F, rtol=1e-12)      # a time-varying signal, 1.5-4.5 N
    assert applied[1:].max() - applied[1:].min() > 2.9
    ref, rt = H.reference_coupled(t_k, STEP_S, applied, D.DESIGNS["45-FJ"], PERIOD_S)
    for i, name in enumerate(("x_front_m", "x_rear_m", "x_body_m")):
        assert H.rel_err(r[f"burrower.{name}"], ref[:, i]) <= 1e-9, name
    np.testing.assert_allclose(r["burrower.force_rear_N"][1:], applied[1:], rtol=1e-12)  # the law: force = |input|
    assert int(r["burrower.cycle_count"][-1]) == N_CYCLES
    assert r["burrower.translation_ratio"][-1] == pytest.approx(rt, rel=1e-9)
    # the coupling changes the result: RFT at the rear gives another R_T
    assert abs(rt - L.burrow(D.DESIGNS["45-FJ"], 0.1, PERIOD_S, n_cycles=N_CYCLES).translation_ratio) > 0.01


def test_the_coupled_systems_structure_travels_beside_the_rft_only_system():
    """the coupled burrower's structure (which signals cross, at what step) is documented
    in the SSP beside the RFT-only system fmpy simulates (test_simulate_ssp_runs_each_design)."""
    with zipfile.ZipFile(SSP) as z:
        text = z.read("resources/coupled_system.md").decode()
    assert text == descriptions.COUPLED_SYSTEM
    md = H.unzipped(2)[1]
    names = {v.name: v for v in md.modelVariables}
    for signal in ("front_force_input_N", "v_front_m_per_s", "x_front_m", "stable_step_s", "coupling_mode"):
        assert signal in text and signal in names, signal
    assert names["front_force_input_N"].causality == "input" and names["v_front_m_per_s"].causality == "output"

