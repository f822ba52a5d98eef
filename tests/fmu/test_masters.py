"""The FMUs and SSPs in two more co-simulation masters than fmpy, OSP libcosim (libcosimpy) and ecos (ecospy):
each FMU alone (FMI 2.0 in both, FMI 3.0 in ecos) with every mode switch set through its Integer form, both
SSPs with every parameter set they bind, and the coupling example coupled without any parameter passed by
hand; all against fmpy and rft_model (R_T to 1e-12 relative, positions at every communication point to
1e-9 m)."""
import math
import zipfile

import numpy as np
import pytest

from fmu import descriptions, variables
from fmu import harness as H
from fmu import masters as M
from rft_model import designs as D
from rft_model import locomotion as L
from rft_model.references import value

pytestmark = pytest.mark.fmu
PERIOD_S = value("period_45FJ_100mm_s")
STEP_S = PERIOD_S / 100
N_CYCLES = 3
N_STEPS = 100 * N_CYCLES
SSP = H.BUILD / descriptions.SSP_BURROWER
SSP_COUPLING = H.BUILD / descriptions.SSP_COUPLING
POSITIONS = ("x_front_m", "x_rear_m", "x_body_m")
NAMES = [f"burrower.{n}" for n in (*POSITIONS, "translation_ratio", "cycle_count", "force_rear_N")]
RT_RTOL = 1e-12
X_ATOL_M = 1e-9


def assert_same_run(run, ref, what):
    """Positions at every communication point to 1e-9 m, R_T to 1e-12 relative."""
    for n in POSITIONS:
        np.testing.assert_allclose(run[f"burrower.{n}"], ref[n], rtol=0, atol=X_ATOL_M, err_msg=f"{what}: {n}")
    assert run["burrower.translation_ratio"][-1] == pytest.approx(ref["translation_ratio"], rel=RT_RTOL), what


def fmpy_run(n_steps, forces=None, **params):
    """The FMI 2.0 FMU stepped through fmpy (fmu.harness), the parameters by their Enumeration names;
    forces: the rear force input of each step."""
    s = H.Slave(2).init(**params)
    rows = []
    for k in range(n_steps):
        if forces is not None:
            s.set(rear_force_input_N=float(forces[k]))
        s.step(STEP_S)
        rows.append([s.get(n) for n in POSITIONS])
    rt = s.get("translation_ratio")
    s.free()
    a = np.array(rows)
    return {**{n: a[:, i] for i, n in enumerate(POSITIONS)}, "translation_ratio": rt}


# ---- the coupling example ----------------------------------------------------------------------------
@pytest.fixture(scope="module")
def coupled_runs():
    n = 100 * variables.PAPER_CYCLES                                       # the default experiment: 8 periods
    from fmpy.ssp.simulation import simulate_ssp
    fm = simulate_ssp(str(SSP_COUPLING), stop_time=variables.PAPER_CYCLES * PERIOD_S, step_size=STEP_S,
                      parameter_set=H.fmpy_parameter_set(SSP_COUPLING, descriptions.COUPLING_SET))
    return {"libcosim": M.run_libcosim(SSP_COUPLING, STEP_S, n, NAMES),          # the default set, by itself
            "ecos": M.run_ecos(SSP_COUPLING, STEP_S, n, NAMES, parameter_set=descriptions.COUPLING_SET),
            "fmpy": {k: fm[k][:n] for k in fm.dtype.names}, "n": n}


def test_coupling_example_is_coupled_in_every_master(coupled_runs):
    """libcosim applies the bound set by itself, ecos by its name, fmpy through fmpy_parameter_set: the coupled
    R_T 0.2423 in all three (uncoupled it is 0.888), the same to 1e-12 relative."""
    rts = {m: float(coupled_runs[m]["burrower.translation_ratio"][-1]) for m in ("libcosim", "ecos", "fmpy")}
    print("coupled R_T:", {m: repr(v) for m, v in rts.items()})
    for m, rt in rts.items():
        assert rt == pytest.approx(0.2423, abs=5e-5), (m, rt)
        assert rt == pytest.approx(rts["fmpy"], rel=RT_RTOL), (m, rt)
    uncoupled = L.burrow(D.DESIGNS["45-FJ"], 0.1, PERIOD_S, n_cycles=variables.PAPER_CYCLES).translation_ratio
    assert abs(uncoupled - 0.888) < 1e-3


@pytest.mark.parametrize("master", ["libcosim", "ecos"])
def test_coupling_example_matches_fmpy_and_rft_model_at_every_step(coupled_runs, master):
    """libcosim and ecos pass the signal's output at t_k into the step from t_k (3 N in the first step):
    every communication point equals rft_model's external-force law with those forces and an fmpy-driven
    burrower given the same forces."""
    run, n = coupled_runs[master], coupled_runs["n"]
    t_k = np.arange(n) * STEP_S
    forces = 3.0 + 1.5 * np.sin(2 * math.pi * t_k / 4.0)
    np.testing.assert_allclose(run["burrower.force_rear_N"], forces, rtol=1e-12)   # the law: force = |input|
    np.testing.assert_allclose(run["time"], t_k + STEP_S, rtol=1e-12)
    ref, rt = H.reference_coupled(t_k, STEP_S, forces, D.DESIGNS["45-FJ"], PERIOD_S)
    rft = {n_: ref[:, i] for i, n_ in enumerate(POSITIONS)} | {"translation_ratio": rt}
    assert_same_run(run, rft, f"{master} vs rft_model")
    assert_same_run(run, fmpy_run(n, forces, rear_force_external=True), f"{master} vs fmpy")
    assert int(run["burrower.cycle_count"][-1]) == variables.PAPER_CYCLES


# ---- OrigamiBurrower.ssp with every parameter set ------------------------------------------------------
@pytest.fixture(scope="module")
def ssp_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("ssp")
    with zipfile.ZipFile(SSP) as z:
        z.extractall(d)
    return d


def rft_burrow(design, n_cycles=N_CYCLES, **kw):
    r = L.burrow(D.DESIGNS[design], 0.100, PERIOD_S, n_cycles=n_cycles, **kw)
    return {"x_front_m": r.x_front_m[1:], "x_rear_m": r.x_rear_m[1:],
            "x_body_m": (r.x_front_m[1:] + r.x_rear_m[1:]) / 2, "translation_ratio": r.translation_ratio}


@pytest.mark.parametrize("design", list(D.DESIGNS))
def test_every_design_set_of_the_ssp_in_every_master(design, ssp_dir):
    """ecos by the set's name, libcosim by the design's variant .ssd (and, for 45-FJ, the .ssp itself: its
    default set), fmpy by fmpy_parameter_set: each equals rft_model and fmpy's own run of the FMU."""
    from fmpy.ssp.simulation import simulate_ssp
    rft = rft_burrow(design)
    runs = {"ecos": M.run_ecos(SSP, STEP_S, N_STEPS, NAMES, parameter_set=design),
            "libcosim variant": M.run_libcosim(ssp_dir / f"{design}.ssd", STEP_S, N_STEPS, NAMES)}
    if design == variables.DEFAULT_DESIGN:
        runs["libcosim default"] = M.run_libcosim(SSP, STEP_S, N_STEPS, NAMES)
    fm = simulate_ssp(str(SSP), stop_time=N_CYCLES * PERIOD_S, step_size=STEP_S,
                      parameter_set=H.fmpy_parameter_set(SSP, design))
    runs["fmpy"] = {k: fm[k][:N_STEPS] for k in fm.dtype.names}
    fmpy_alone = fmpy_run(N_STEPS, design=design)
    for m, run in runs.items():
        assert_same_run(run, rft, f"{m} vs rft_model ({design})")
        assert_same_run(run, fmpy_alone, f"{m} vs fmpy ({design})")
        assert int(run["burrower.cycle_count"][-1]) == N_CYCLES
    other = rft_burrow("45-FJ" if design != "45-FJ" else "60-noFJ")       # the set changes the result
    assert abs(rft["translation_ratio"] - other["translation_ratio"]) > 1e-3


# ---- each FMU alone, the mode switches as Integers ------------------------------------------------------
#: (Integer start values, the same case with the Enumerations in fmpy, extra start values for both)
SWITCH_CASES = {
    "defaults": ({}, {}, {}),
    "design": ({"design_int": 1}, {"design": "30-FJ"}, {}),
    "waveform": ({"waveform_int": 2}, {"waveform": "sine"}, {}),
    "force_law": ({"force_law_int": 2}, {"force_law": "dem_calibrated"}, {}),
    "coupling_mode": ({"coupling_mode_int": 2}, {"coupling_mode": "dynamic"}, {"substeps": 200}),
    "drive_mode": ({"drive_mode_int": 2}, {"drive_mode": "external"}, {"actuator_extension_m": 0.05}),
}
MASTERS = [("libcosim", 2), ("ecos", 2), ("ecos", 3)]


@pytest.fixture(scope="module")
def fmpy_cases():
    return {case: fmpy_run(N_STEPS, **enum, **extra) for case, (_, enum, extra) in SWITCH_CASES.items()}


@pytest.mark.parametrize("master,version", MASTERS, ids=[f"{m}-fmi{v}" for m, v in MASTERS])
@pytest.mark.parametrize("case", list(SWITCH_CASES))
def test_each_fmu_alone_with_the_switches_as_integers(case, master, version, fmpy_cases):
    """Each switch set through its Integer form in libcosim / ecos gives what fmpy gives with the Enumeration,
    and changes the result."""
    ints, _, extra = SWITCH_CASES[case]
    initial = {f"burrower.{k}": v for k, v in {**ints, **extra}.items()}
    run = M.run_libcosim(H.FMU_PATHS[version], STEP_S, N_STEPS, NAMES, initial) if master == "libcosim" else \
        M.run_ecos(H.FMU_PATHS[version], STEP_S, N_STEPS, NAMES, initial=initial)
    assert_same_run(run, fmpy_cases[case], f"{master} FMI {version}, {case}")
    if case != "defaults":
        assert np.max(np.abs(run["burrower.x_body_m"] - fmpy_cases["defaults"]["x_body_m"])) > 1e-3, case
    if case in ("defaults", "design"):
        assert_same_run(run, rft_burrow("45-FJ" if case == "defaults" else "30-FJ"), f"{master}, {case} vs rft_model")


def test_integer_and_enumeration_forms_agree():
    """Both forms naming the same item is that item; different items are refused at initialisation with a
    sentence naming both; 0 follows the Enumeration."""
    same = fmpy_run(50, design="60-FJ", design_int=5)
    np.testing.assert_array_equal(same["x_body_m"], fmpy_run(50, design_int=5)["x_body_m"])
    np.testing.assert_array_equal(fmpy_run(50, design="60-FJ", design_int=0)["x_body_m"], same["x_body_m"])
    for version in (2, 3):
        for name, enum, integer in (("design", "60-FJ", 2), ("waveform", "sine", 1), ("drive_mode", "external", 1)):
            s = H.Slave(version)
            with pytest.raises(H.FmiCallError, match=f"{name} = .* and its Integer form {name}_int = {integer} select"):
                s.init(**{name: enum, f"{name}_int": integer})
            s.free()


def test_fmi_library_reads_the_fmi2_model_description_without_error(capfd, tmp_path):
    """libcosim's FMI Library used to log "Start attribute is required" for the FMI 2.0 `time` variable; with
    it undeclared nothing is logged at error level (the Enumerations' warnings show the log is read).  Fresh
    copies: libcosim parses an FMU once per path and process."""
    import shutil
    for fmu in (H.FMU_PATHS[2], H.BUILD / f"{variables.SIGNAL_NAME}.fmu"):
        copy = tmp_path / fmu.name
        shutil.copy2(fmu, copy)
        M.run_libcosim(copy, STEP_S, 2, [], log_level="WARNING")
    cap = capfd.readouterr()
    err = cap.err + cap.out
    assert "Enumeration variable type not supported" in err
    assert "Start attribute is required" not in err and "[error]" not in err, err
