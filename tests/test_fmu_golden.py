"""The FMUs reproduce the golden CSVs fmu/golden/*.csv (written from rft_model by fmu/make_golden.py)."""
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "fmu"))
import harness as H  # noqa: E402
import make_golden as G  # noqa: E402
from rft_model.references import value  # noqa: E402

pytestmark = pytest.mark.fmu
RTOL = 1e-9


def read_csv(path):
    data = np.genfromtxt(path, delimiter=",", names=True)
    return {n: data[n] for n in data.dtype.names}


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
    gold = read_csv(G.GOLDEN / f"{name}.csv")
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


@pytest.mark.parametrize("name", list(G.SCENARIOS))
def test_golden_is_still_the_rft_model_reference(name):
    """The CSVs are rft_model's output (regenerate with `python fmu/make_golden.py` if rft_model changes)."""
    desc, sv, n_cycles = G.SCENARIOS[name]
    gold = read_csv(G.GOLDEN / f"{name}.csv")
    ref = G.reference(sv, n_cycles)
    for c in G.COLUMNS:
        np.testing.assert_array_equal(ref[c], gold[c], err_msg=c)
