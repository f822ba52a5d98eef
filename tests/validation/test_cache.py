"""The one cache of results (validation.records.cache): a value is computed once per state of its inputs and
of its code, passed through strict JSON, and computed again when an input, the code or the spec changes."""
from __future__ import annotations

import json
import math

from validation.records import cache, provenance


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
