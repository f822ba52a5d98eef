"""The facts of the DEM archive: one run's facts off its table, their statistics over the pours, and the studies
read off the summary (the experiment comparison, the gap, grain-size and cost studies; the fold, sensitivity
and domain studies of the closed fold are validation.analysis.dem_studies)."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from rft_model.references import published
from validation.analysis import compare as analysis
from validation.analysis.convergence import SAFETY_FACTOR, convergence
from validation.spec.dem import FootScene


def _fit_o1(x_mm: np.ndarray, theta_deg: np.ndarray) -> float:
    """O1 of the paper's quadratic opening fit theta = O1 x^2 + O2 x + O3 (Sec. 3.3.1), per mm^2."""
    if len(x_mm) < 5:
        return float("nan")
    return float(np.polyfit(x_mm, theta_deg, 2)[0])


def run_facts(df: pd.DataFrame, scene: FootScene) -> dict:
    """The single-foot facts of one run (Sec. 4.1, 4.2): opening distance (both plates within 1 deg of
    theta_max), closing distance (the mean plate angle within 1 deg of its steady closed angle), theta_min (the
    steady closed angle), the sign of the opening fit's O1, the force change of sign at the reversal."""
    theta_max = scene.foot.theta_max_deg
    out: dict = {}
    legs = sorted(df["leg"].unique())
    if scene.hinge_locked:
        return locked_facts(df, scene)
    open_leg = close_leg = None
    if scene.drive == "closing":
        close_leg = df[df["leg"] == legs[0]]
    else:
        open_leg = df[df["leg"] == legs[0]]
        if len(legs) > 1:
            close_leg = df[df["leg"] == legs[1]]
    if open_leg is not None:
        x0 = float(open_leg["displacement_mm"].iloc[0])
        leg = open_leg.assign(displacement_mm=open_leg["displacement_mm"] - x0)
        d_open = analysis.opening_distance_mm(leg, theta_max)
        out["opening_distance_mm"] = d_open
        out["theta_end_of_opening_deg"] = float(analysis.mean_theta_deg(leg).iloc[-max(1, len(leg) // 10):].mean())
        upto = leg[leg["displacement_mm"] <= (d_open if math.isfinite(d_open) else leg["displacement_mm"].max())]
        o1 = _fit_o1(upto["displacement_mm"].to_numpy(), analysis.mean_theta_deg(upto).to_numpy())
        out["opening_O1_deg_per_mm2"] = o1
        out["opening_O1_sign"] = float(np.sign(o1)) if math.isfinite(o1) else float("nan")
    if close_leg is not None:
        x0 = float(close_leg["displacement_mm"].iloc[0])
        leg = close_leg.assign(displacement_mm=close_leg["displacement_mm"] - x0)
        out["theta_min_deg"] = analysis.closed_angle_deg(leg)
        out["closing_distance_mm"] = analysis.closing_distance_mm(leg)
        out["theta_start_of_closing_deg"] = float(analysis.mean_theta_deg(leg).iloc[0])
    if open_leg is not None and close_leg is not None:
        rev = analysis.reversal_figures(df)
        out["force_sign_change_at_reversal"] = float(rev["force_sign_change_at_reversal"])
        out["force_before_reversal_N"] = rev["force_before_reversal_N"]
        out["force_steady_after_reversal_N"] = rev["force_steady_after_reversal_N"]
    out.update(reopening_facts(df, scene))
    out["force_x_total_end_N"] = analysis.end_force(df)
    return out


#: How far into the anchoring leg after a close the reopening is read, mm (the angle the foot reaches after
#: 20 mm of anchoring that follows a full close, choice of this project; the paper's opening takes 47 +- 5 mm, Sec. 4.1).
REOPENING_AFTER_MM = 20.0


#: A close counts as full when the mean plate angle moved less than this over the last FULL_CLOSE_OVER_MM of
#: the penetrating leg: about half the experiment's mean closing rate (45-FJ closes from theta_max to its
#: closed angle over its closing distance, Sec. 4.1, rft_model.references: about 4 deg per 10 mm), so the foot
#: has all but stopped closing (choices of this project).
FULL_CLOSE_SETTLED_DEG, FULL_CLOSE_OVER_MM = 2.0, 10.0


def _closed_fully(leg: pd.DataFrame) -> bool:
    s = (leg["displacement_mm"] - float(leg["displacement_mm"].iloc[0])).to_numpy()
    if s[-1] < 2 * FULL_CLOSE_OVER_MM:
        return False
    theta = analysis.mean_theta_deg(leg).to_numpy()
    tail = theta[s >= s[-1] - FULL_CLOSE_OVER_MM]
    return float(tail.max() - tail.min()) < FULL_CLOSE_SETTLED_DEG


def reopening_facts(df: pd.DataFrame, scene: FootScene, after_mm: float = REOPENING_AFTER_MM) -> dict:
    """The first anchoring leg (-x) that follows a full close (a penetrating leg, +x, at whose end the foot
    has stopped closing: _closed_fully): the mean plate angle at the end of the close
    (theta_before_reopening_deg) and ``after_mm`` into the anchoring leg (reopening_deg_20mm, linear between
    the table's rows); nothing when the run has no such pair of legs or the anchoring leg is shorter than
    ``after_mm``."""
    for k in range(1, len(scene.legs)):
        d_prev = scene.first_dir * (1 if (k - 1) % 2 == 0 else -1)
        if d_prev != +1 or scene.legs[k] < after_mm * 1e-3:
            continue
        prev, leg = df[df["leg"] == k - 1], df[df["leg"] == k]
        if not len(prev) or not len(leg):
            return {}
        if not _closed_fully(prev):
            continue
        s = (leg["displacement_mm"] - float(leg["displacement_mm"].iloc[0])).to_numpy()
        if s[-1] < after_mm:
            return {}
        theta = analysis.mean_theta_deg(leg).to_numpy()
        return {"theta_before_reopening_deg": float(analysis.mean_theta_deg(prev).iloc[-1]),
                "reopening_deg_20mm": float(np.interp(after_mm, s, theta))}
    return {}


#: Where a locked foot's branch counts as steady: past this much travel into fresh grains, mm (the paper's
#: forces converge within about 20 mm of the start of a drag, Sec. 4.2; choice of this project).
STEADY_AFTER_MM = 20.0


def locked_facts(df: pd.DataFrame, scene: FootScene, steady_after_mm: float = STEADY_AFTER_MM) -> dict:
    """A locked foot's steady resistance (N, opposing the motion, so positive) in fresh grains: anchoring over
    the legs in -x, penetrating over those in +x, each counted only where the hinge is more than
    ``steady_after_mm`` beyond every point the foot reached before in that direction (behind it lies its own
    wake)."""
    out: dict = {"theta_locked_deg": float(analysis.mean_theta_deg(df).mean())}
    reach = {-1: 0.0, +1: 0.0}                   # furthest hinge travel so far in each direction, mm
    picked: dict = {-1: [], +1: []}
    for k, leg in enumerate(scene.legs):
        d = scene.first_dir * (1 if k % 2 == 0 else -1)
        rows = df[df["leg"] == k]
        ahead = d * rows["x_mm"] - reach[d]
        picked[d].append(-d * rows.loc[ahead >= steady_after_mm, "force_x_total_N"])
        if len(rows):
            reach[d] = max(reach[d], float((d * rows["x_mm"]).max()))
            reach[-d] = max(reach[-d], float((-d * rows["x_mm"]).max()))
    for d, key in ((-1, "force_anchoring_steady_N"), (+1, "force_penetrating_steady_N")):
        vals = pd.concat(picked[d]) if picked[d] else pd.Series(dtype=float)
        out[key] = float(vals.mean()) if len(vals) else float("nan")
    return out


def _stats(values: list[float]) -> dict:
    v = np.array([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    n = int(len(v))
    if n == 0:
        return {"mean": None, "sd": None, "se": None, "n": 0, "values": [None if x is None else x for x in values]}
    sd = float(np.std(v, ddof=1)) if n > 1 else None
    return {"mean": float(v.mean()), "sd": sd, "se": sd / math.sqrt(n) if sd is not None else None, "n": n,
            "values": [None if (x is None or not math.isfinite(x)) else float(x) for x in values]}


FACT_KEYS = ("opening_distance_mm", "closing_distance_mm", "theta_min_deg", "opening_O1_deg_per_mm2",
             "opening_O1_sign", "packing_fraction", "force_sign_change_at_reversal", "theta_end_of_opening_deg",
             "force_before_reversal_N", "force_steady_after_reversal_N", "force_x_total_end_N",
             "theta_locked_deg", "force_anchoring_steady_N", "force_penetrating_steady_N",
             "theta_before_reopening_deg", "reopening_deg_20mm")


def _case(summary: dict, name: str) -> dict | None:
    return next((c for c in summary["cases"] if c["name"] == name), None)


def reference_case(summary: dict, design: str) -> dict | None:
    """The summary's reference case of a design: the one case its plan flags as the reference (the plans say
    which; a rebuilt reference takes over by its flag), None when none is archived."""
    cases = [c for c in summary["cases"] if c.get("reference") and c["design"] == design]
    if len(cases) > 1:
        raise ValueError(f"two reference cases of {design}: {', '.join(c['name'] for c in cases)}; the plans may "
                         "flag one per design")
    return cases[0] if cases else None


def _row(check: str, fact: dict | None, ref_id: str | None, published: float | None, tol: float | None,
         kind: str = "band", unit: str = "", u_grid: float | None = None) -> dict:
    """One comparison: E = S - D (ASME V&V 20) with u_num the DEM's numerical uncertainty, the seed scatter
    of its mean (its standard error) combined with the resolution's (u_grid, from the grain-size study's GCI
    where its trend is monotone), and u_D the published point's tolerance; "within" when
    |E| <= sqrt(u_num^2 + u_D^2)."""
    row = {"check": check, "reference_id": ref_id, "D": published, "u_D": tol, "unit": unit, "kind": kind}
    if not fact or fact.get("mean") is None:
        row.update(S=None, verdict="no data", reason="no finished run of this case (or the fact was not reached)")
        return row
    S, se, sd = fact["mean"], fact.get("se"), fact.get("sd")
    u_num = math.hypot(se or 0.0, u_grid or 0.0) if (se is not None or u_grid is not None) else None
    row.update(S=S, sd=sd, u_num=u_num, u_num_seed=se, u_num_grid=u_grid, n=fact.get("n"))
    if kind == "band":
        E = S - published
        u_val = math.hypot(u_num or 0.0, tol or 0.0)
        row.update(E=E, u_val=u_val, verdict="within" if abs(E) <= u_val else "missed",
                   missed_by=max(0.0, abs(E) - u_val))
    elif kind == "at-least":
        row.update(E=S - published, verdict="within" if S >= published else "missed",
                   missed_by=max(0.0, published - S))
    elif kind == "negative":
        row.update(verdict="within" if S < 0 else "missed", missed_by=None)
    return row


def grid_uncertainty(summary: dict, key: str) -> float | None:
    """The resolution's standard uncertainty of a 45-FJ reference fact: the grain-size study's GCI_fine over
    its safety factor (ASME V&V 20 turns the GCI, a 95 % band, into a standard uncertainty so), None where
    the study has no monotone trend."""
    cv = (((summary.get("grain_study") or {}).get("facts") or {}).get(key) or {}).get("convergence") or {}
    return cv["gci_fine_abs"] / SAFETY_FACTOR if cv.get("gci_fine_abs") is not None else None


def experiment_comparison(summary: dict) -> list[dict]:
    """The acceptance facts of the reference configuration beside the experiment: 45-FJ opening distance,
    closing distance, theta_min and the sign of O1; 45-noFJ theta_min at 20 deg or more (the smallest no-FJ
    closed angle the paper reports, theta_max 30) and above the joint's by more than the seed scatter."""
    fj, nofj = reference_case(summary, "45-FJ"), reference_case(summary, "45-noFJ")
    ff = fj["facts"] if fj else {}
    nf = nofj["facts"] if nofj else {}
    rows = []
    for key_id, check, key, rid in (
            ("opening_distance_45FJ", "45-FJ opening distance", "opening_distance_mm", "open_distance_45FJ_mm"),
            ("closing_distance_45FJ", "45-FJ closing distance", "closing_distance_mm", "close_distance_45FJ_mm"),
            ("theta_min_45FJ", "45-FJ theta_min", "theta_min_deg", "theta_min_FJ_deg"),
            ("theta_min_45noFJ", "45-noFJ theta_min", "theta_min_deg", "theta_min_45noFJ_deg")):
        ref = published(rid)
        facts = nf if "noFJ" in check else ff
        rows.append({"id": key_id, **_row(check, facts.get(key), rid, ref.value, ref.tolerance, unit=ref.unit,
                                          u_grid=None if "noFJ" in check else grid_uncertainty(summary, key))})
    floor = published("theta_min_30noFJ_deg")
    rows.append({"id": "theta_min_45noFJ_floor", **_row("45-noFJ theta_min at least the smallest no-FJ closed "
                 "angle", nf.get("theta_min_deg"), floor.id, floor.value, None, kind="at-least", unit="deg")})
    rows.append({"id": "opening_O1_45FJ", **_row("45-FJ opening fit O1 < 0 (rapid start)",
                 ff.get("opening_O1_deg_per_mm2"), "shape_opening_rapid_start", None, None, kind="negative",
                 unit="deg/mm2")})
    a, b = ff.get("theta_min_deg"), nf.get("theta_min_deg")
    row = {"id": "theta_min_joint_effect",
           "check": "theta_min without the joint above with it by more than the seed scatter",
           "reference_id": "theta_min_45noFJ_deg", "unit": "deg", "kind": "difference"}
    if a and b and (a.get("sd") is None or b.get("sd") is None) and a.get("mean") is not None \
            and b.get("mean") is not None:
        row.update(S=b["mean"] - a["mean"], verdict="no data",
                   reason="one pour of a case: no seed scatter to hold the difference against yet")
    elif a and b and a.get("mean") is not None and b.get("mean") is not None:
        diff = b["mean"] - a["mean"]
        scatter = math.hypot(a.get("sd") or 0.0, b.get("sd") or 0.0)
        row.update(S=diff, u_num=scatter, verdict="within" if diff > scatter else "missed",
                   missed_by=max(0.0, scatter - diff))
    else:
        row.update(S=None, verdict="no data", reason="both reference cases are needed")
    rows.append(row)
    return rows


def gap_study(summary: dict) -> list[dict]:
    """theta_min and the closing distance against the ratio of joint gap to grain size (one pour each)."""
    rows = [c for c in summary["cases"] if c["study"] == "gap"]
    return sorted(({"gap_mm": c["gap_mm"], "grain_d_mm": c["grain_d_mm"], "gap_to_grain": c["gap_to_grain"],
                    "n_seeds": c["n_seeds"],
                    **{k: c["facts"].get(k, {}).get("mean") for k in ("theta_min_deg", "closing_distance_mm")}}
                   for c in rows), key=lambda r: r["gap_to_grain"])


def grain_study(summary: dict) -> dict:
    """The reference 45-FJ drag at three or more grain sizes: the angle facts and the steady forces of both
    branches (the anchoring force before the reversal, the penetrating force at the end); observed order and
    GCI where the trend is monotone (validation.analysis.convergence).  Its cases are the open-slot foot's on
    one grain size each (the grain study and the open-slot reference): a closed-fold reference on a graded bed
    is another foot and another bed, whichever the plans flag."""
    cases = [c for c in summary["cases"] if c["design"] == "45-FJ" and c["drag"] == "reversal"
             and c["depth"] == "buried" and c["study"] in ("grain", "reference")
             and c.get("fold", "open-slot") == "open-slot" and (c.get("d_min_mm") or c["grain_d_mm"]) == c["grain_d_mm"]]
    cases.sort(key=lambda c: c["grain_d_mm"])
    out = {"sizes_mm": [c["grain_d_mm"] for c in cases], "facts": {}}
    for key in ("opening_distance_mm", "closing_distance_mm", "theta_min_deg", "force_before_reversal_N",
                "force_x_total_end_N"):
        vals = [c["facts"].get(key, {}).get("mean") for c in cases]
        entry = {"values": vals, "sd": [c["facts"].get(key, {}).get("sd") for c in cases]}
        if len(cases) >= 3 and all(v is not None for v in vals[:3]):
            entry["convergence"] = convergence(tuple(out["sizes_mm"][:3]), tuple(vals[:3]))
        out["facts"][key] = entry
    return out


def _mean_prov(case: dict, key: str) -> float | None:
    vals = [r["provenance"].get(key) for r in case["runs"]]
    return float(np.mean(vals)) if vals and all(v is not None for v in vals) else None


def cost_study(summary: dict) -> list[dict]:
    """Each cost-cutting effect beside the full bed, on one seed, in one build: wall time and CPU time (the
    LIGGGHTS child's, all ranks; the machine's load shares the cores, so CPU time is the figure that does not
    depend on it) as ratios to the full bed, and its theta_min / closing-distance error against the full bed beside the reference set's
    seed scatter (the sd over its pours; the end force is the steady penetrating force after the closing in
    both)."""
    full = _case(summary, "cost-full-45-FJ-closing-buried-d4")
    ref = _case(summary, "ref-45-FJ-reversal-buried-d4")
    if not full:
        return []
    rows = []
    for c in summary["cases"]:
        if c["study"] != "cost":
            continue
        cpu, cpu_full = _mean_prov(c, "cpu_s"), _mean_prov(full, "cpu_s")
        row = {"name": c["name"], "note": c["note"], "ranks": c["ranks"], "n_spheres": c["n_spheres"],
               "n_active": c["n_active"], "wall_s": c["wall_s"]["mean"],
               "wall_ratio_to_full": c["wall_s"]["mean"] / full["wall_s"]["mean"],
               "core_s_ratio_to_full": c["wall_s"]["mean"] * c["ranks"] / full["wall_s"]["mean"],
               "cpu_s": cpu, "cpu_ratio_to_full": cpu / cpu_full if cpu and cpu_full else None,
               "load_average_1min_start_end": [r["provenance"].get("load_average_1min_start_end") for r in c["runs"]]}
        for key in ("theta_min_deg", "closing_distance_mm", "force_x_total_end_N"):
            a, b = c["facts"].get(key, {}).get("mean"), full["facts"].get(key, {}).get("mean")
            row[f"{key}_error_vs_full"] = (a - b) if a is not None and b is not None else None
            row[f"{key}_seed_sd"] = ref["facts"].get(key, {}).get("sd") if ref else None
        rows.append(row)
    return rows


def harness_metrics(summary: dict) -> dict:
    """What the harness's dem-reference scene reads (no rerun): run counts, stale runs, each case's fact
    means, and the comparison with the experiment by check id (its S, E, verdict)."""
    cases = {c["name"]: {"n_seeds": c["n_seeds"], "stale_runs": c["stale_runs"],
                         **{k: v.get("mean") for k, v in c["facts"].items()}} for c in summary["cases"]}
    within = {r["id"]: (1.0 if r["verdict"] == "within" else 0.0 if r["verdict"] == "missed" else None)
              for r in summary.get("experiment_comparison", [])}
    return {"n_runs": sum(c["n_seeds"] for c in summary["cases"]),
            "stale_runs": sum(c["stale_runs"] for c in summary["cases"]), "cases": cases,
            "experiment": {r["id"]: {k: r.get(k) for k in ("S", "E", "u_num", "u_D", "D", "n", "missed_by")}
                           for r in summary.get("experiment_comparison", [])},
            "within_band": within, "cost_within_scatter": cost_within_scatter(summary)}


#: A cost-cutting effect's error against the full bed counts as inside the seed scatter when it is at most
#: this many seed standard deviations (the full bed is one run of its own: about a 95 % band of one run
#: about the mean; choice of this project).
COST_SCATTER_FACTOR = 2.0


_COST_TRICKS = {"cost-active-45-FJ-closing-buried-d4": "active_zone", "cost-cut-45-FJ-closing-buried-d4": "domain_cut",
                "cost-mpi2-45-FJ-closing-buried-d4": "mpi2"}


def cost_within_scatter(summary: dict) -> dict:
    """Per cost-cutting effect: 1 when each fact's error against the full bed is inside COST_SCATTER_FACTOR
    seed sd, else 0, with the worst ratio |error| / sd (None until its run is archived)."""
    out = {}
    for r in summary.get("cost_study", []):
        trick = _COST_TRICKS.get(r["name"])
        if trick is None:
            continue
        ratios = {k: abs(r[f"{k}_error_vs_full"]) / r[f"{k}_seed_sd"]
                  for k in ("theta_min_deg", "closing_distance_mm", "force_x_total_end_N")
                  if r.get(f"{k}_error_vs_full") is not None and r.get(f"{k}_seed_sd")}
        if ratios:
            worst = max(ratios, key=ratios.get)
            out[trick] = {"within": 1.0 if ratios[worst] <= COST_SCATTER_FACTOR else 0.0,
                          "worst_fact": worst, "worst_error_over_sd": ratios[worst], "error_over_sd": ratios}
    return out
