"""rft_model opens no file of validation/reference-data: the archive is validation's to read, and what the
model needs of it (a calibration, a count of seeds) is handed in."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
REFERENCE_DATA = REPO / "validation" / "reference-data"

PROBE = """
import json, os, sys
opened = []
sys.addaudithook(lambda ev, a: opened.append(os.path.abspath(os.fsdecode(a[0])))
                 if ev == "open" and isinstance(a[0], (str, bytes, os.PathLike)) else None)
import rft_model
from rft_model import design
from rft_model.dem_law import predict
from rft_model.prediction import calibration_status, prediction_table
from rft_model.references import paper_period_s
res, u = predict(design("45-FJ"), 0.03, paper_period_s(30))
cal, status = calibration_status()
table = prediction_table(cal, status, laws=["paper", "dem_calibrated"], rows=[("45-FJ", 100.0)])
print(json.dumps({"opened": opened, "rt": res.translation_ratio, "cells": len(table["rows"][0]["laws"])}))
"""


def test_no_module_of_rft_model_names_the_reference_data():
    named = [str(p.relative_to(REPO)) for p in sorted((REPO / "rft_model").rglob("*.py"))
             if "reference-data" in p.read_text()]
    assert named == []


def test_importing_and_running_rft_model_opens_nothing_under_the_reference_data():
    p = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, cwd=REPO, timeout=600)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout.strip().splitlines()[-1])
    assert out["cells"] == 2 and 0.0 < out["rt"] < 1.0
    assert any(f.endswith("dem_calibrated.json") for f in out["opened"])       # the probe saw the model's reads
    assert [f for f in out["opened"] if Path(f).is_relative_to(REFERENCE_DATA)] == []
