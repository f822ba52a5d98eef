"""A cost ladder's figure and table are drawn from the scene's metrics alone: the panels (each point's error,
its bar and the Pareto front) are validation.analysis.pareto.panels', written by the job; SYNTHETIC points."""
from __future__ import annotations

import json

from reports import cost_report
from reports.cells import img
from validation.analysis import pareto
from validation.studies import cost


def _point(fid, setting, wall_s, force_rms_N, rms_over_u_D, fresh=True):
    return {"fidelity": fid, "setting": setting, "wall_s": wall_s, "cpu_s": wall_s, "peak_rss_mb": 100.0,
            "fresh": fresh, "stale": False, "error_bar": {"force_rms_N": 0.1 * force_rms_N},
            "error": {"vs_finest_dem": {"force_rms_N": {"all": force_rms_N}}, "vs_published": {"rms_E_over_u_D": rms_over_u_D}}}


def test_the_figure_and_the_table_read_the_panels_the_job_wrote(tmp_path):
    metrics = {"ladder": "reversal", "finest_dem": cost.finest_dem_case().name, "finest_dem_pours": 4, "window_mm": 20.0,
               "reversal_mm": 100.0,
               "pareto": [_point("rft", "paper law", 0.01, 3.0, 2.0), _point("fmu", "fmu 100", 0.5, 2.5, 2.1),
                          _point("dem", "d6", 300.0, 1.0, 1.5, fresh=False), _point("dem", "d5", 900.0, 1.2, 1.4, fresh=False)]}
    metrics["panels"] = pareto.panels(metrics)
    metrics = json.loads(json.dumps(metrics))                       # as summary.json holds it
    assert [p["front"] for p in metrics["panels"]] == [["paper law", "fmu 100", "d6"], ["paper law", "d6", "d5"]]
    assert metrics["panels"][0]["error"] == [3.0, 2.5, 1.0, 1.2]
    cost_report.figure(tmp_path, metrics)
    assert (tmp_path / "pareto.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    page = cost_report.section(tmp_path, metrics, img)
    assert "front of resistance: RMS of E against the finest DEM, N: paper law → fmu 100 → d6" in page
    assert "<td class='n'>3 ± 0.3</td>" in page and "data:image/png;base64," in page
