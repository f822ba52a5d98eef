"""The FMUs reproduce the golden CSVs fmu/golden/*.csv (written from rft_model by fmu.make_golden)."""
import zipfile
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
from fmu import harness as H
from fmu import make_golden as G
from rft_model.references import value

pytestmark = pytest.mark.fmu
RTOL = 1e-9


def read_csv(path):
    data = np.genfromtxt(path, delimiter=",", names=True)
    return {n: data[n] for n in data.dtype.names}


def archived_csv(version, name):
    """The golden CSV as it travels in the FMU archive (documentation/golden/<name>.csv)."""
    import io
    with zipfile.ZipFile(H.FMU_PATHS[version]) as z:
        return read_csv(io.BytesIO(z.read(f"documentation/golden/{name}.csv")))


@pytest.mark.parametrize("version", [2, 3])
def test_golden_csvs_travel_in_the_archive(version):
    with zipfile.ZipFile(H.FMU_PATHS[version]) as z:
        names = sorted(n for n in z.namelist() if n.startswith("documentation/golden/"))
        assert names == sorted(f"documentation/golden/{n}.csv" for n in G.SCENARIOS)
        for n in G.SCENARIOS:
            assert z.read(f"documentation/golden/{n}.csv") == (G.GOLDEN / f"{n}.csv").read_bytes(), n


def test_every_golden_csv_belongs_to_a_documented_scenario():
    assert sorted(p.stem for p in G.GOLDEN.glob("*.csv")) == sorted(G.SCENARIOS)
    with zipfile.ZipFile(H.FMU_PATHS[2]) as z:
        page = z.read("documentation/index.html").decode()
    for name in G.SCENARIOS:
        assert name in page, name


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("name", list(G.SCENARIOS))
def test_fmu_matches_golden(name, version):
    desc, sv, n_cycles = G.SCENARIOS[name]
    gold = archived_csv(version, name)
    period = sv.get("period_s", value("period_45FJ_100mm_s"))
    r = H.simulate(version, output_interval=period / 100, stop_time=n_cycles * period, start_values=sv)
    assert len(r) == len(gold["time"])
    for c in G.COLUMNS:
        if c == "cycle_count":
            assert np.array_equal(r[c], gold[c].astype(int))
        elif c == "time":
            np.testing.assert_allclose(r[c], gold[c], rtol=1e-12, atol=1e-12)
        else:
            assert H.rel_err(r[c], gold[c]) <= RTOL, (name, c)


#: rft_model against its own archived output on another CPU: a change of the physics is many orders above this
GOLDEN_REPRODUCE_RTOL = 1e-12


@pytest.mark.parametrize("name", list(G.SCENARIOS))
def test_golden_is_still_the_rft_model_reference(name):
    """The CSVs are rft_model's output (regenerate with `python -m fmu.make_golden` if rft_model changes), to
    GOLDEN_REPRODUCE_RTOL: not bitwise, because numpy picks its sin/exp kernels by the CPU's SIMD level at run
    time (X86_V3 and X86_V4 machines differ in the last bit; seen here, 1.2e-16 relative in one angle of 801)."""
    desc, sv, n_cycles = G.SCENARIOS[name]
    gold = read_csv(G.GOLDEN / f"{name}.csv")
    ref = G.reference(sv, n_cycles)
    for c in G.COLUMNS:
        np.testing.assert_allclose(ref[c], gold[c], rtol=GOLDEN_REPRODUCE_RTOL, atol=1e-15, err_msg=c)
