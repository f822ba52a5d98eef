"""What makes the FMUs portable to other importers and platforms, beyond the masters' runs
(tests/test_fmu_masters.py): the licence in every archive and model description, the declared bounds of the
DEM law's lengths, the coupling example's documented fmpy behaviour."""
import zipfile

import pytest

from fmu import descriptions, variables
from fmu import harness as H
from rft_model.references import value

pytestmark = pytest.mark.fmu
PERIOD_S = value("period_45FJ_100mm_s")
STEP_S = PERIOD_S / 100
SSP_COUPLING = H.BUILD / descriptions.SSP_COUPLING
ARCHIVES = [H.FMU_PATHS[2], H.FMU_PATHS[3], H.BUILD / f"{variables.SIGNAL_NAME}.fmu", H.BUILD / descriptions.SSP_BURROWER, SSP_COUPLING]


@pytest.mark.parametrize("archive", ARCHIVES, ids=lambda p: p.name)
def test_every_archive_carries_the_licence_it_names(archive):
    """BSD-2-Clause: the LICENSE file in the archive, named by the model description's (or SSD's) license
    and copyright attributes; the FMUs inside an SSP carry it too."""
    from xml.etree import ElementTree
    licence = (H.ROOT / "LICENSE").read_bytes()
    assert b"BSD 2-Clause License" in licence and b"The burrower validation suite authors" in licence
    with zipfile.ZipFile(archive) as z:
        assert z.read(variables.LICENSE_FILE) == licence
        root = ElementTree.fromstring(z.read("SystemStructure.ssd" if archive.suffix == ".ssp" else "modelDescription.xml"))
        inner = [n for n in z.namelist() if n.endswith(".fmu")]
        for n in inner:
            with zipfile.ZipFile(z.open(n)) as f:
                assert f.read(variables.LICENSE_FILE) == licence, n
    assert root.get("license") == variables.LICENSE_TEXT and "BSD-2-Clause" in root.get("license")
    assert root.get("copyright") == f"Copyright (c) {variables.COPYRIGHT_YEAR} {variables.COPYRIGHT_HOLDER}"
    assert (archive.suffix == ".ssp") == bool(inner)


def test_pyproject_declares_the_licence():
    import tomllib
    project = tomllib.loads((H.ROOT / "pyproject.toml").read_text())["project"]
    assert project["license"] == variables.LICENSE_ID and project["license-files"] == ["LICENSE"]
    assert any(d.startswith("libcosimpy") for d in project["optional-dependencies"]["dev"])
    assert any(d.startswith("ecospy") for d in project["optional-dependencies"]["dev"])


def test_every_real_parameter_with_a_valid_range_declares_it():
    """Every Real parameter has min and max, except the kinematics coefficients whose only constraint is a
    sign or finiteness (O1, O3, C3: any finite value; C1 >= 0; C2, C4 <= 0)."""
    md = H.unzipped(2)[1]
    unbounded = {v.name: (v.min, v.max) for v in md.modelVariables
                 if v.causality == "parameter" and v.type == "Real" and (v.min is None or v.max is None)}
    assert unbounded == {"O1_rad_per_m2": (None, None), "O3_rad": (None, None), "C3_rad": (None, None),
                         "O2_rad_per_m": ("0.0", None), "C1_rad": ("0.0", None), "C2_per_m": (None, "0.0"),
                         "C4_per_m": (None, "0.0")}, unbounded
    dem = {v.name: (float(v.min), float(v.max)) for v in md.modelVariables if v.name.startswith("dem_")}
    assert len(dem) == 10 and all(lo <= float(next(x.start for x in md.modelVariables if x.name == n)) <= hi
                                  for n, (lo, hi) in dem.items())


def test_negative_dem_law_lengths_are_refused_by_their_declared_bounds():
    """d_0, d_inf and lambda are declared in [0, 10] m: a negative one is refused at the set call, naming the
    range (lambda = 0, the declared minimum, is accepted there and refused at initialisation, above)."""
    for name in ("dem_anchor_lambda_m", "dem_penetrate_d0_m", "dem_anchor_d_inf_m"):
        s = H.Slave(2)
        with pytest.raises(H.FmiCallError, match=rf"{name} must be in \[0, 10\] m, got -0.001"):
            s.set(**{name: -0.001})
        s.free()


def test_fmpy_runner_behaviour_documented_in_the_coupling_example():
    """What the coupling example's description says of fmpy.ssp.simulate_ssp, measured: 801 steps for
    48.8 s / 0.061 s (t summed while t < stop), 0 N in rear_force_input_N in the first step (the rear pair
    gives way by the first step's 2 mm of travel); a result row is labelled with its step's start time."""
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import read_ssd
    assert descriptions.FMPY_SSP_NOTE in read_ssd(str(SSP_COUPLING)).system.description
    r = simulate_ssp(str(SSP_COUPLING), stop_time=8 * PERIOD_S, step_size=STEP_S,
                     parameter_set=H.fmpy_parameter_set(SSP_COUPLING, "coupling"))
    assert len(r) == 801 and r["time"][0] == 0.0 and r["time"][-1] < 8 * PERIOD_S
    assert r["burrower.force_rear_N"][0] == 0.0 and r["burrower.x_rear_m"][0] == pytest.approx(-0.1 / 50, rel=1e-12)
    assert r["burrower.x_front_m"][0] == 0.0 and r["burrower.force_rear_N"][1] == pytest.approx(3.0, rel=0.1)
    assert int(r["burrower.cycle_count"][799]) == 8
    assert r["burrower.translation_ratio"][799] == pytest.approx(0.2423, abs=5e-5)     # coupled (uncoupled: 0.888)
