"""The one cache of results (validation.records.cache): a value is computed once per state of its inputs and
of its code, passed through strict JSON, and computed again when an input, the code or the spec changes."""
from __future__ import annotations

import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

from validation.paths import CALIBRATION_FILE
from validation.records import cache, provenance
from validation.studies import rft_predictions as rp

REPO = Path(__file__).resolve().parents[2]


def test_a_value_is_computed_once_per_state_of_its_inputs_code_and_spec(tmp_path, monkeypatch):
    monkeypatch.setattr(cache, "FOLDER", tmp_path / "cache")
    data = tmp_path / "input.csv"
    data.write_text("1\n")
    calls = []

    def compute():
        calls.append(1)
        return {"x": (1.5, math.nan), "n": len(calls)}

    first = cache.cached("dem-check", [data], compute)
    assert first == {"x": [1.5, None], "n": 1}                       # strict JSON, the same as a read
    assert cache.cached("dem-check", [data], compute) == first and len(calls) == 1
    stored = json.loads((tmp_path / "cache" / "dem-check.json").read_text())
    assert stored["value"] == first and stored["key"] == cache.key("dem-check", [data])
    data.write_text("2\n")
    assert cache.cached("dem-check", [data], compute)["n"] == 2       # an input changed
    assert cache.cached("dem-check", [data], compute, spec={"a": 1})["n"] == 3     # another spec
    data.unlink()
    assert cache.cached("dem-check", [data], compute)["n"] == 4       # an input went missing
    real = provenance.Recipe.digest
    monkeypatch.setattr(provenance.Recipe, "digest", lambda self, root=provenance.REPO: real(self, root) + "x")
    assert cache.cached("dem-check", [data], compute)["n"] == 5       # the code changed
    (tmp_path / "cache" / "dem-check.json").write_text("{half a fi")
    assert cache.cached("dem-check", [data], compute)["n"] == 6       # a torn file is recomputed


def test_lookup_says_whether_the_value_was_read_or_computed(tmp_path, monkeypatch):
    monkeypatch.setattr(cache, "FOLDER", tmp_path / "cache")
    data = tmp_path / "input.csv"
    data.write_text("1\n")
    assert cache.lookup("dem-check", [data], lambda: {"n": 1}) == ({"n": 1}, False)
    assert cache.lookup("dem-check", [data], lambda: {"n": 2}) == ({"n": 1}, True)
    data.write_text("2\n")
    assert cache.lookup("dem-check", [data], lambda: {"n": 3}) == ({"n": 3}, False)


_TWIN = """
import json, sys, time
from pathlib import Path
from validation.records import cache
cache.FOLDER = Path(sys.argv[1])
def compute():
    with open(sys.argv[3], "a") as f:
        f.write("computed\\n")
    time.sleep(3.0)
    return {"n": 1}
print(json.dumps(cache.lookup("dem-check", [sys.argv[2]], compute)))
"""


def test_two_processes_wanting_one_entry_compute_it_once(tmp_path):
    """Two processes ask for the same entry at once (as two test workers, or make validate beside readme
    --check): one computes it while the other waits for the lock, then reads what the first wrote."""
    data, log = tmp_path / "input.csv", tmp_path / "computed.log"
    data.write_text("1\n")
    log.write_text("")
    procs = [subprocess.Popen([sys.executable, "-c", _TWIN, str(tmp_path / "cache"), str(data), str(log)],
                              cwd=REPO, stdout=subprocess.PIPE, text=True) for _ in range(2)]
    outs = [json.loads(p.communicate(timeout=120)[0]) for p in procs]
    assert [value for value, _ in outs] == [{"n": 1}, {"n": 1}]
    assert sorted(reused for _, reused in outs) == [False, True]
    assert log.read_text() == "computed\n"


def _copy(tmp_path) -> Path:
    root = tmp_path / "checkout"
    for part in ("validation", "rft_model", "fmu", "reports"):
        shutil.copytree(REPO / part, root / part, ignore=shutil.ignore_patterns("reference-data", "__pycache__"))
    return root


def test_the_rft_predictions_scene_misses_the_cache_when_its_code_or_the_calibration_changes(tmp_path):
    """The key of the RFT predictions scene (studies.rft_predictions.scene) in a copy of the checkout: the
    same while nothing that shapes the tables changes, another after a real edit of the burrower's code or
    of the calibration (a fitted parameter changed)."""
    root = _copy(tmp_path)
    _, spec = rp.inputs()
    cal = root / CALIBRATION_FILE.relative_to(REPO)

    def key():
        return cache.key("rft-predictions", [cal], spec, root=root)

    k0 = key()
    assert key() == k0
    with open(root / "validation" / "run" / "hybrid_child.py", "a") as f:       # shapes no table of the scene
        f.write("# a comment line\n")
    assert key() == k0
    with open(root / "rft_model" / "locomotion.py", "a") as f:                   # the burrower: every R_T
        f.write("# a comment line\n")
    k1 = key()
    assert k1 != k0
    data = json.loads(cal.read_text())
    data["parameters"]["anchor_N"][0] *= 1.01                                   # a fitted constant
    cal.write_text(json.dumps(data, indent=1) + "\n")
    assert key() != k1
