"""The built FMUs: fmpy validate finds no problem, fmpy simulate runs the default experiment, the two
model descriptions come from one table and the design table, and the shipped sources rebuild."""
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from fmu import descriptions, variables

ROOT = Path(__file__).resolve().parents[2]
from fmu import harness as H
from rft_model import designs as D
from rft_model import locomotion as L
from rft_model.references import value

T_PAPER, N_PAPER = value("period_45FJ_100mm_s"), int(value("cycles_45FJ_100mm"))

pytestmark = pytest.mark.fmu
VERSIONS = [2, 3]


@pytest.mark.parametrize("version", VERSIONS)
def test_fmpy_validate_finds_no_problem(version):
    from fmpy.validation import validate_fmu
    assert validate_fmu(str(H.FMU_PATHS[version])) == []
    cli = subprocess.run([sys.executable, "-m", "fmpy", "validate", str(H.FMU_PATHS[version])],
                         capture_output=True, text=True)
    assert cli.returncode == 0 and "No problems found" in cli.stdout, cli.stdout + cli.stderr


@pytest.mark.parametrize("version", VERSIONS)
def test_fmpy_simulate_default_experiment(version):
    """`fmpy simulate` with the default experiment: the paper's run (45-FJ, 100 mm, its period and cycles, Sec. 4.3)."""
    import fmpy
    r = fmpy.simulate_fmu(str(H.FMU_PATHS[version]))
    assert r["time"][-1] == pytest.approx(N_PAPER * T_PAPER)
    assert r["cycle_count"][-1] == 8
    py = L.burrow(D.DESIGNS["45-FJ"], 0.1, T_PAPER, n_cycles=N_PAPER)
    assert r["translation_ratio"][-1] == pytest.approx(py.translation_ratio, rel=1e-9)
    cli = subprocess.run([sys.executable, "-m", "fmpy", "simulate", str(H.FMU_PATHS[version])],
                         capture_output=True, text=True)
    assert cli.returncode == 0, cli.stderr


def test_one_variable_table_for_both_versions():
    from fmpy import read_model_description
    m2, m3 = (read_model_description(str(H.FMU_PATHS[v])) for v in VERSIONS)
    v2 = {v.name: v for v in m2.modelVariables}
    v3 = {v.name: v for v in m3.modelVariables}
    # FMI 2.0 does not declare the independent variable (optional there; the FMI Library refuses it)
    assert list(v2) == [n for n in v3 if v3[n].causality != "independent"] and v3["time"].causality == "independent"
    for n in v2:
        a, b = v2[n], v3[n]
        assert (a.valueReference, a.causality, a.variability, a.start, a.min, a.max, a.description) == \
               (b.valueReference, b.causality, b.variability, b.start, b.min, b.max, b.description), n
        if a.causality != "independent" and a.type in ("Real", "Float64"):
            assert a.unit and a.description, n
    assert m2.guid == m3.instantiationToken
    assert m2.coSimulation.canGetAndSetFMUstate and m2.coSimulation.canSerializeFMUstate
    assert m3.coSimulation.canGetAndSetFMUstate and m3.coSimulation.canSerializeFMUstate


def test_defaults_and_presets_come_from_the_design_table():
    """The design parameters' start values are 45-FJ's; the DesignPreset items are the table's six designs and
    'parameters', the default (the design parameters as set: no start value is contradicted by a preset)."""
    from fmpy import read_model_description
    md = read_model_description(str(H.FMU_PATHS[2]))
    v = {x.name: x for x in md.modelVariables}
    d = D.DESIGNS["45-FJ"]
    for name, value in H.fmu_design_params(d).items():
        assert float(v[name].start) == value, name
    k = d.kinematics()
    assert (float(v["O1_rad_per_m2"].start), float(v["O2_rad_per_m"].start), float(v["O3_rad"].start)) == k.O
    items = [i.name for i in md.typeDefinitions[0].items] if md.typeDefinitions[0].name == "DesignPreset" else None
    assert items == list(D.DESIGNS) + ["parameters"]
    assert int(v["design"].start) == len(items)
    s = H.Slave(2)
    s.set(design="60-noFJ")
    assert s.get("theta_max_rad") == d.theta_max_rad     # a plain parameter: selecting a design changes no value
    s.free()


@pytest.mark.parametrize("version", VERSIONS)
def test_archive_layout_and_sources_rebuild(version, tmp_path):
    plat = "linux64" if version == 2 else "x86_64-linux"
    with zipfile.ZipFile(H.FMU_PATHS[version]) as z:
        names = set(z.namelist())
        z.extractall(tmp_path)
    assert {"modelDescription.xml", f"binaries/{plat}/OrigamiBurrower.so", "documentation/index.html",
            "sources/burrower.c", "sources/cosim.c", "sources/model.c", f"sources/fmi{version}.c"} <= names
    if version == 3:
        assert "sources/buildDescription.xml" in names
    src = tmp_path / "sources"
    out = tmp_path / "rebuilt.so"
    files = [str(src / f) for f in ("burrower.c", "cosim.c", "model.c", f"fmi{version}.c")]
    subprocess.run(["gcc", "-std=c99", "-shared", "-fPIC", "-O2", "-I", str(src), *files, "-o", str(out), "-lm"],
                   check=True)
    syms = subprocess.run(["nm", "-D", "--defined-only", str(out)], capture_output=True, text=True).stdout
    assert f"fmi{version}DoStep" in syms and f"fmi{version}GetFMU{'s' if version == 2 else 'S'}tate" in syms


def test_documentation_page_covers_the_user_questions():
    with zipfile.ZipFile(H.FMU_PATHS[2]) as z:
        page = z.read("documentation/index.html").decode()
    for phrase in ("Drive modes", "Coupling inputs", "Step size advice", "Numerically hard cases", "theta_max = theta_min",
                   "depth -> 0", "89.9 deg", "tie", "10,000 cycles", "get/set FMU state", "NaN / Inf",
                   "Calls out of order", "Parameter sets", "Stop time", "Log categories", "Ignored inputs", "front_force_input_N", "actuator_extension_m", "mobilisation"):
        assert phrase in page, phrase


@pytest.mark.parametrize("version", VERSIONS)
def test_model_description_metadata(version):
    """generationDateAndTime (the commit's time, ISO 8601 UTC), version (pyproject.toml), license, and a
    quantity on every physical (unit-carrying, non-dimensionless) Real variable."""
    import re
    import tomllib

    from fmpy import read_model_description
    md = read_model_description(str(H.FMU_PATHS[version]))
    assert re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ", md.generationDateAndTime)
    assert md.version == tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    assert md.license and md.author
    physical = [v for v in md.modelVariables if v.type in ("Real", "Float64") and v.unit not in (None, "1")]
    assert len(physical) >= 30
    assert all(v.quantity for v in physical), [v.name for v in physical if not v.quantity]
    assert {v.name: v.quantity for v in physical}["force_front_N"] == "Force"


def test_dem_law_start_values_are_generated_from_the_archived_calibration(tmp_path, monkeypatch):
    """One source: the generator reads the ten dem_* start values from rft_model/calibration/dem_calibrated.json
    when it exists (with its digest into the header and the GUID), and still generates the FMU without it."""
    import json

    from fmu import generate as G
    from rft_model import dem_law as DL
    fixture = json.loads((ROOT / "tests" / "fixtures" / "dem_calibrated_synthetic.json").read_text())
    cal = tmp_path / "dem_calibrated.json"
    cal.write_text(json.dumps({**fixture, "archive_digest": "f00dfeed" * 8}))
    monkeypatch.setattr(DL, "CALIBRATION_FILE", cal)
    V = variables.variables()
    starts = {v.name: v.start for v in V if v.name.startswith("dem_")}
    assert starts == H.dem_start_values(fixture["parameters"]) and len(starts) == 10
    hdr = G.model_vars_h(V, descriptions._guid(V))
    assert "#define DEM_CALIBRATION_AVAILABLE 1" in hdr and '"' + "f00dfeed" * 8 + '"' in hdr
    monkeypatch.setattr(DL, "CALIBRATION_FILE", tmp_path / "absent.json")
    V0 = variables.variables()
    assert all(v.start == 0.0 for v in V0 if v.name.startswith("dem_"))
    assert "#define DEM_CALIBRATION_AVAILABLE 0" in G.model_vars_h(V0, descriptions._guid(V0)) and descriptions._guid(V0) != descriptions._guid(V)


def test_built_fmu_carries_the_calibration_or_says_how_to_build_it():
    """The built FMU's dem_* start values are the archived calibration's; without one, initialising with
    force_law = dem_calibrated fails with one logged line naming the file and `make dem-calibration`,
    unless all ten parameters are set."""
    import json

    from rft_model.dem_law import CALIBRATION_FILE
    _, md = H.unzipped(2)
    starts = {v.name: float(v.start) for v in md.modelVariables if v.name.startswith("dem_")}
    if CALIBRATION_FILE.exists():
        assert starts == H.dem_start_values(json.loads(CALIBRATION_FILE.read_text())["parameters"])
        s = H.Slave(2).init(force_law="dem_calibrated")
        s.step(T_PAPER)
        assert s.get("cycle_count") == 1
        s.free()
        return
    assert set(starts.values()) == {0.0}
    s = H.Slave(2)
    new = s.refused_initialisation(force_law="dem_calibrated", dem_anchor_c0_N=2.0)
    assert len(new) == 1 and "dem_calibrated.json is missing" in new[0] and "make dem-calibration" in new[0]
    assert "dem_anchor_c1_N" in new[0] and "dem_anchor_c0_N," not in new[0]
    s.free()
