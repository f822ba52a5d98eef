"""The claims this project made that its evidence does not support, each corrected and generated from the archive: the
DEM-calibrated R_T per seed at both strokes, R_T with the calibrated steady curves lowered by the DEM check's own
bias, the coupled runs' cycles and the front pair at 30 mm, the closed angle's scatter over the full-bed runs,
the paper law's anisotropy at the same angle, the calibration fit's bounds and its mobilisation points.

``facts()`` computes the figures (strict JSON), ``sentences(facts)`` the corrected sentences; the README's block
``claims`` (``python -m validation readme``) and the report's section "Claims held to the archive" (the
dem_reference scene writes claims.json) show the same sentences.
"""
from __future__ import annotations

import copy
import gzip
import json
import math

import numpy as np
import pandas as pd

from rft_model.dem_law import predict
from rft_model.dem_fit import EXTRA_REVERSAL_CASES
from rft_model.designs import design
from rft_model.forces import StageForces
from rft_model.references import BURROWER_RUNS, paper_period_s, published
from validation.analysis.backslip import backslip_mm
from validation.analysis.dem_facts import reference_case
from validation.analysis.uncertainty import fit_diagnostics, seed_distribution
from validation.paths import HYBRID_ARCHIVE
from validation.records import dem_archive, hybrid_archive
from validation.studies import dem_check

README_BLOCK_NAME = "claims"
#: The design whose reference case (the one the plans flag: analysis.dem_facts.reference_case) the closed
#: angle's claim reads, and the full-bed runs of the open-slot foot on the same grains, gap and depth with a
#: free hinge: the calibration's reversal matrices and the cost study's full bed.
REFERENCE_DESIGN = "45-FJ"
FULL_BED_CASES = ("cal-matrix-anchor-first-45-FJ-buried-d4", "cost-full-45-FJ-closing-buried-d4",
                  "cost-mpi2-45-FJ-closing-buried-d4")
#: The full-bed run of the same foot whose free foot starts penetrating from 45 deg: its closing legs end near
#: 30 deg, so its "closed angle" is no closed foot's; shown apart, not in the range.
APART_CASE = "cal-matrix-penetrate-first-45-FJ-buried-d4"
ACTIVE_ZONE_COST_CASE, FULL_COST_CASE = "cost-active-45-FJ-closing-buried-d4", "cost-full-45-FJ-closing-buried-d4"
COUPLED = {100.0: "hybrid-45fj-100mm", 30.0: "hybrid-45fj-30mm"}
ANGLES_DEG = (45.0, 10.0)


def _backslip_mm(rt_pct: float, stroke_mm: float) -> float:
    """The slip back of each half-stroke that a periodic R_T (in %) stands for (analysis.backslip)."""
    return backslip_mm(rt_pct / 100.0, stroke_mm)


def _calibrated_rt(cal: dict) -> dict:
    """Per stroke of the paper's runs: each seed's R_T (%) of 45-FJ with the calibration's per-seed laws."""
    out = {}
    for s_mm in sorted(BURROWER_RUNS):
        _, u = predict(design("45-FJ"), s_mm * 1e-3, paper_period_s(s_mm), calibration=cal)
        out[s_mm] = [100.0 * x for x in u["translation_ratio_per_seed"]]
    return out


def _lowered(cal: dict, bias: dict) -> dict:
    """The calibration with each side's steady curve c0 lowered by the DEM check's mean E of that side."""
    c = copy.deepcopy(cal)
    for p in [c["parameters"]] + list(c["per_seed"].values()):
        p["anchor_N"][0] -= bias["anchor"]
        p["penetrate_N"][0] -= bias["penetrate"]
    return c


def _dem_check_bias(check: dict) -> dict | None:
    """The calibrated law's mean E of the force (law - DEM, N) over the windows after each reversal, per side."""
    a = check.get("analysis") or {}
    if a.get("status") != "done":
        return None
    legs = [r for r in a["legs"]["dem-calibrated"] if r["kind"] == "reversal"]
    return {mode: float(np.mean([r["force_N"]["mean_E_in_window"]["mean"] for r in legs if r["mode"] == mode]))
            for mode in ("anchor", "penetrate")}


def _coupled(runs: list[dict]) -> dict:
    out = {}
    for s_mm, scene in COUPLED.items():
        r = next((x for x in runs if x["scene"] == scene), None)
        if r is None:
            continue
        m = r["metrics"]
        row = {"scene": scene, "freshness": r["freshness"], "per_cycle_pct": [100 * x for x in m["translation_ratio_per_cycle"]],
               "last_pct": 100 * m["translation_ratio"]}
        slips = [s["slip_mm"] for s in m.get("slip_at_reversals", []) if s["anchoring_pair"].startswith("front")]
        row["front_slip_mm"] = float(np.mean(slips)) if slips else None
        table = HYBRID_ARCHIVE / scene / "hybrid.csv.gz"
        if table.exists():
            with gzip.open(table, "rt") as f:
                df = pd.read_csv(f)
            contracting = np.gradient(df.extension_m.to_numpy(), df.time_s.to_numpy()) < 0
            theta = 0.5 * (df.theta_dem_left_deg + df.theta_dem_right_deg).to_numpy()[contracting]
            row.update(front_theta_deg_5_95=[float(x) for x in np.percentile(theta, [5, 95])],
                       front_theta_deg_max=float(theta.max()),
                       front_force_N_contracting=float(np.mean(np.abs(df.force_dem_mean_N.to_numpy()[contracting]))))
        out[f"{s_mm:.0f}"] = row
    return out


def _theta_min(summary: dict) -> dict:
    cases = {c["name"]: c for c in summary["cases"]}

    def pours(name):
        c = cases.get(name)
        return [r["facts"]["theta_min_deg"] for r in (c or {}).get("runs", [])
                if (r.get("facts") or {}).get("theta_min_deg") is not None]
    ref = pours((reference_case(summary, REFERENCE_DESIGN) or {}).get("name"))
    return {"reference": ref, "reference_sd": float(np.std(ref, ddof=1)) if len(ref) > 1 else None,
            "full_bed": {n: pours(n) for n in FULL_BED_CASES if pours(n)}, "apart": {APART_CASE: pours(APART_CASE)}}


def _fit(cal: dict, summary: dict) -> dict:
    """The fit's notes and, per side, its mobilisation points and how many come from the reference reversal
    runs the calibration fits (rft_model.dem_fit.EXTRA_REVERSAL_CASES: the fit's own choice, which the plans'
    reference flag does not move), with those runs' grains and active grains."""
    diag = fit_diagnostics(cal)
    pts = (cal.get("fit_quality") or {}).get("mobilisation_points") or []
    sides = {s: {"points": sum(p["mode"] == s for p in pts),
                 "from_reference": sum(p["mode"] == s and p["case"] in EXTRA_REVERSAL_CASES for p in pts),
                 "levels": diag["sides"][s]["mobilisation_levels"],
                 "determination": diag["sides"][s]["mobilisation_determination"]} for s in ("anchor", "penetrate")}
    cases = {c["name"]: c for c in summary["cases"]}
    ref = cases.get(EXTRA_REVERSAL_CASES[0]) or {}
    force = {}
    for r in summary.get("cost_study", []):
        if r["name"] == ACTIVE_ZONE_COST_CASE and FULL_COST_CASE in cases:
            full = cases[FULL_COST_CASE]["facts"].get("force_x_total_end_N", {}).get("mean")
            err = r.get("force_x_total_end_N_error_vs_full")
            force = {"full_N": full, "active_minus_full_N": err, "active_N": None if err is None else full + err,
                     "over_seed_sd": (abs(err) / r["force_x_total_end_N_seed_sd"]
                                      if err is not None and r.get("force_x_total_end_N_seed_sd") else None)}
    return {"notes": diag["notes"], "sides": sides, "reference_active": ref.get("n_active"),
            "reference_spheres": ref.get("n_spheres"), "active_zone_force": force}


def facts() -> dict:
    """Every figure the corrected claims carry, from the archive (DEM reference set, calibration, DEM check,
    coupled runs) and rft_model; strict JSON."""
    summary = dem_archive.summarise(dem_archive.ARCHIVE_DIR)
    cal, status = dem_archive.calibration_status()
    out = {"calibration": status or "fitted"}
    if cal is not None:
        out["calibration_digest"] = cal.get("archive_digest")
        per_seed = _calibrated_rt(cal)
        rows = {}
        for s_mm, vals in per_seed.items():
            rid = BURROWER_RUNS[s_mm][0]
            ref = published(rid)
            d = seed_distribution(vals, cal["seeds"], reference=rid, D_pct=ref.value, u_D_pct=ref.tolerance)
            d["backslip_mm"] = [_backslip_mm(v, s_mm) for v in vals]
            d["backslip_D_mm"] = _backslip_mm(ref.value, s_mm)
            rows[f"{s_mm:.0f}"] = d
        out["calibrated_rt"] = rows
        bias = _dem_check_bias(dem_check.result())
        if bias is not None:
            lowered = _calibrated_rt(_lowered(cal, bias))
            out["lowered_by_dem_check_bias"] = {"bias_N": bias, **{
                f"{s:.0f}": {"before_pct": float(np.mean(per_seed[s])), "after_pct": float(np.mean(v))}
                for s, v in lowered.items()}}
        out["fit"] = _fit(cal, summary)
        p = cal["parameters"]
        out["calibrated_steady_N"] = {f"{a:g}": {side: p[f"{side}_N"][0] + p[f"{side}_N"][1] * math.sin(math.radians(a))
                                                for side in ("anchor", "penetrate")} for a in ANGLES_DEG}
    f = StageForces(design("45-FJ"))
    out["paper_law_N"] = {f"{a:g}": {"anchor": float(f.pair_anchor(math.radians(a))),
                                     "penetrate": float(f.pair_penetrate(math.radians(a)))} for a in ANGLES_DEG}
    out["theta_min"] = _theta_min(summary)
    out["coupled"] = _coupled(hybrid_archive.load())
    return json.loads(json.dumps(out, allow_nan=False))


def _l(vals, digits=1, sep=", "):
    return sep.join(f"{v:.{digits}f}" for v in vals)


def sentences(f: dict) -> list[tuple[str, str]]:
    """(the claim as it stood, its corrected sentence with the archive's figures) for each claim."""
    out = []
    rt = f.get("calibrated_rt") or {}
    if rt:
        a, b = rt["100"], rt["30"]
        split = (" and ".join(f"{c[0]:.1f}-{c[-1]:.1f} %" for c in a["clusters_pct"]) if a["seed_split"] else "")
        out.append(("The 100 mm gate passes (the DEM-calibrated law)", (
            f"Neither stroke is validated by the DEM-calibrated law. At 100 mm its {a['mean_pct']:.1f} % is the mean "
            f"of {a['n']} seeds, {_l(a['per_seed_pct'])} %"
            + (f": two clusters, {split}, both farther than u_val ({a['u_val_pct']:.1f} points) from the robot's "
               f"{a['D_pct']:.1f} %" if a["seed_split"] else f", E = {a['E_mean_pct']:+.1f} points, u_val {a['u_val_pct']:.1f}")
            + f" (a backslip of {_l(a['backslip_mm'])} mm per half-stroke against the experiment's "
            f"{a['backslip_D_mm']:.1f}). At 30 mm every seed is below the robot's {b['D_pct']:.1f} %: "
            f"{_l(b['per_seed_pct'])} % (mean {b['mean_pct']:.1f}, E = {b['E_mean_pct']:+.1f} points, u_val "
            f"{b['u_val_pct']:.1f}), {min(b['backslip_mm']):.1f}-{max(b['backslip_mm']):.1f} mm of backslip per "
            f"half-stroke against {b['backslip_D_mm']:.1f}.")))
    low = f.get("lowered_by_dem_check_bias")
    if low:
        out.append(("No DEM-consistent change found here raises the 30 mm prediction", (
            f"Lowering the calibrated steady curves by the DEM check's own measured bias (the calibrated force minus "
            f"the DEM's over the windows after each reversal: anchoring {low['bias_N']['anchor']:.2f} N, penetrating "
            f"{low['bias_N']['penetrate']:.2f} N) raises R_T at 30 mm from {low['30']['before_pct']:.1f} to "
            f"{low['30']['after_pct']:.1f} % and at 100 mm from {low['100']['before_pct']:.1f} to "
            f"{low['100']['after_pct']:.1f} % (means over the seeds): a DEM-consistent change that raises the 30 mm "
            "prediction, not to the robot's.")))
    c = f.get("coupled") or {}
    if "100" in c and "30" in c:
        h, s = c["100"], c["30"]
        D100 = published(BURROWER_RUNS[100.0][0]).value
        stroke = 30.0
        text = (f"The coupled run at 100 mm gives {h['last_pct']:.1f} % in the second of its {len(h['per_cycle_pct'])} "
                f"cycles ({_l(h['per_cycle_pct'])} % per cycle), one pour, {h['last_pct'] - D100:+.1f} points from the "
                f"robot's {D100:.1f} %: not validated and not yet periodic (archive: {h['freshness']}).")
        if s.get("front_theta_deg_5_95"):
            lo, hi = s["front_theta_deg_5_95"]
            text += (f" At 30 mm the DEM front pair does open while it should anchor: its plates sit at {lo:.1f}-{hi:.1f} "
                     f"deg (5-95 %, at most {s['front_theta_deg_max']:.1f}) over the contractions, but the grains hold it "
                     f"with {s['front_force_N_contracting']:.2f} N on average, less than it takes to push the RFT rear "
                     f"pair forward: it slips back {s['front_slip_mm']:.1f} of each {stroke:g} mm contraction "
                     f"(archive: {s['freshness']}).")
        out.append(("The coupled run comes within 17 points of the robot's at 100 mm; starting closed, the 30 mm "
                    "front pair never anchors", text))
    th = f["theta_min"]
    if th["reference"] and th["full_bed"]:
        allv = [v for vals in th["full_bed"].values() for v in vals]
        out.append(("theta_min 1.09 +- 0.50 deg (the DEM reference set, 45-FJ)", (
            f"The reference case's {len(th['reference'])} pours (active zone on) give theta_min "
            f"{np.mean(th['reference']):.2f} ± {th['reference_sd']:.2f} deg ({_l(th['reference'], 2)}); the full-bed "
            f"runs of the same foot, grains and depth give {min(allv):.1f}-{max(allv):.1f} deg ("
            + "; ".join(f"{n}: {_l(v)}" for n, v in th["full_bed"].items())
            + "; apart, " + "; ".join(f"{n}, which starts penetrating from 45 deg: {_l(v)}" for n, v in th["apart"].items() if v)
            + f"). The {th['reference_sd']:.2f} deg sd of four pours of one set-up is not the closed angle's "
              "uncertainty.")))
    pl, cs = f["paper_law_N"], f.get("calibrated_steady_N")
    out.append(("The paper's anisotropy of Eq. 2 against Eq. 4 is not there (in the DEM)", (
        "In this project's angle convention the paper's law has none at the same angle either: Eq. 2 against Eq. 4 "
        "for the 45-FJ pair, " + " and ".join(f"{v['anchor']:.2f} against {v['penetrate']:.2f} N at {a} deg"
                                                for a, v in pl.items())
        + (("; the DEM-calibrated steady curves " + " and ".join(
            f"{v['anchor']:.2f} against {v['penetrate']:.2f} N at {a} deg" for a, v in cs.items())) if cs else "")
        + ". What ratchets both laws is the angle difference of the two pairs (and, in the calibrated law, the "
          "mobilisation), not an anisotropy at one angle.")))
    fit = f.get("fit")
    if fit:
        az = fit["active_zone_force"]
        sides = "; ".join(f"{s}: {v['levels']} travel levels for 3 parameters ({v['determination']}), "
                          f"{v['from_reference']} of its {v['points']} points from the reference reversal runs"
                          for s, v in fit["sides"].items())
        text = (" ".join(n[0].upper() + n[1:] + "." for n in fit["notes"]) + f" Mobilisation fit per side: {sides}.")
        if az.get("active_minus_full_N") is not None:
            text += (f" Those runs integrate {fit['reference_active']} of {fit['reference_spheres']} grains (active zone); "
                     f"in the cost study the active zone makes the steady penetrating force of the closing drag "
                     f"{abs(az['active_N']):.2f} N against the full bed's {abs(az['full_N']):.2f} N "
                     f"({az['over_seed_sd']:.1f} seed sd apart), so their penetrating points carry that bias.")
        out.append(("The penetrating fit's d_inf and lambda quoted with uncertainties; the fits determined by their "
                    "levels; the mobilisation points", text))
    return out


def readme_text(f: dict | None = None) -> str:
    """README.md's block: each claim as it stood and its correction, generated."""
    f = facts() if f is None else f
    lines = ["Generated by `python -m validation readme` (validation/studies/claims.py) from the DEM archive, the "
             f"calibration ({f.get('calibration_digest') or f['calibration']}), the DEM check and the coupled runs; "
             "the report's section \"Claims held to the archive\" shows the same sentences.", ""]
    for claim, text in sentences(f):
        lines.append(f"* ~~{claim}~~: {text}")
    return "\n".join(lines)
