"""The closed fold's studies read off the DEM archive's summary: the fold study (theta_min against the
margin-to-grain ratio g/d, each closed fold beside its open-slot control), the sensitivity study (the hinge law
and the grain-foot friction) and the domain study (the bed's floor depth, side and end clearances).

Every row of these studies is one pour; what a row's difference from the baseline means is set against the
baseline's own pour-to-pour scatter (``pour_scatter``): the baseline case (the fold study's 2.5 mm closed fold)
is the one case of the three studies run on several pours.  A row's change is the difference of two pours (the
row's and the baseline's on the same seed, but a new box is a new pour even with the same seed), so it carries
about sqrt(2) baseline sd of scatter of its own; the issue's criterion for the domain study ("each fact moves by
less than one seed sd") is read as |change| < 1 sd, and the rows say it beside the change.
"""
from __future__ import annotations

import math

from validation.analysis.dem_facts import _stats

#: The facts the three studies read (all three drags only close: the opening facts are not among them).
STUDY_FACTS = ("theta_min_deg", "closing_distance_mm", "force_x_total_end_N")
#: The case every sensitivity and domain row changes one setting of, and the fold study's case run on several
#: pours (validation/plans/sensitivity-study.json and domain-study.json say why).
BASELINE = "fold-closed-45-FJ-closing-surface-zone-d2.5"
#: What one pour per case cannot tell, until the baseline has more than one pour.
ONE_POUR_NOTE = ("one pour each (seed 15485863): a difference between two rows cannot be told from the "
                 "pour-to-pour scatter, which these runs do not measure")


def _fresh_runs(case: dict | None) -> list[dict]:
    return [r for r in (case or {}).get("runs", []) if r["status"] == "fresh"]


def pour_scatter(case: dict | None) -> dict:
    """The pour-to-pour statistics (mean, sd, n over the case's fresh runs) of each study fact of ``case``."""
    runs = _fresh_runs(case)
    return {"n_pours": len(runs), "seeds": [r["seed"] for r in runs],
            **{k: _stats([r["facts"].get(k) for r in runs]) for k in STUDY_FACTS}}


def scatter_note(scatter: dict, against_mean: bool = False) -> str:
    """The sentence the studies' tables give beside their changes: the baseline's pour-to-pour sd, or the
    one-pour caveat while it has a single pour.  A row's change from one baseline pour carries about sqrt(2) sd
    of scatter of its own; from the baseline's mean over n pours (against_mean) about sqrt(1 + 1/n) sd."""
    if scatter["n_pours"] < 2:
        return ONE_POUR_NOTE
    own = math.sqrt(1.0 + 1.0 / scatter["n_pours"]) if against_mean else math.sqrt(2.0)
    what = "mean" if against_mean else "pour"

    def sd(k, unit):
        v = scatter[k]["sd"]
        return "n/a" if v is None else f"{v:.2g} {unit}"
    return (f"the baseline's pour-to-pour sd over {scatter['n_pours']} pours: theta_min {sd('theta_min_deg', 'deg')}, "
            f"closing distance {sd('closing_distance_mm', 'mm')}, end force {sd('force_x_total_end_N', 'N')}; each "
            f"row is one pour, so its change from the baseline's {what} carries about {own:.1f} sd of scatter of its "
            "own")


def _changes(row: dict, facts: dict, base_facts: dict | None, scatter: dict):
    """row[k], row[k_change] (from the baseline's run on the same seed) and row[k_change_sd] for each fact."""
    for k in STUDY_FACTS:
        row[k] = facts.get(k)
        b = None if base_facts is None else base_facts.get(k)
        row[f"{k}_change"] = None if row[k] is None or b is None else row[k] - b
        sd = scatter[k]["sd"]
        row[f"{k}_change_sd"] = (None if row[f"{k}_change"] is None or not sd else row[f"{k}_change"] / sd)


def _cost(r: dict) -> dict:
    p = r["provenance"]
    return {"n_spheres": p.get("n_spheres"), "wall_s": p.get("wall_s"),
            "drive_particle_steps_per_s": p.get("drive_particle_steps_per_s"),
            "load_average_1min_start_end": p.get("load_average_1min_start_end"), "spheres_lost": r.get("spheres_lost")}


def fold_study(summary: dict) -> dict:
    """theta_min against the margin-to-grain ratio g/d with the fold closed, each closed fold beside its
    open-slot control on the same graded bed and pour (study "fold"): per run its facts, cost (wall time,
    spheres, particle-steps/s of the drive, the machine's load) and the spheres it lost; the closed-minus-open
    difference of theta_min per zone grain on each pour both are archived on; per case run on several pours its
    mean and sd."""
    rows, per_case = [], []
    for c in (c for c in summary["cases"] if c["study"] == "fold"):
        d = c.get("d_min_mm") or c["grain_d_mm"]
        for r in c["runs"]:
            f = r["facts"]
            rows.append({"name": c["name"], "fold": c.get("fold"), "zone_grain_d_mm": d, "gap_mm": c["gap_mm"],
                         "g_over_d": c["gap_mm"] / d, "seed": r["seed"], "status": r["status"],
                         **{k: f.get(k) for k in STUDY_FACTS}, "steps": r["provenance"].get("steps"), **_cost(r)})
        s = pour_scatter(c)
        if s["n_pours"] >= 2:
            per_case.append({"name": c["name"], "fold": c.get("fold"), "zone_grain_d_mm": d, **s})
    rows.sort(key=lambda r: (-r["zone_grain_d_mm"], r["fold"] != "closed", r["seed"]))
    diffs = []
    for d in sorted({r["zone_grain_d_mm"] for r in rows}, reverse=True):
        for seed in sorted({r["seed"] for r in rows if r["zone_grain_d_mm"] == d}):
            pair = {r["fold"]: r["theta_min_deg"] for r in rows if r["zone_grain_d_mm"] == d and r["seed"] == seed}
            if pair.get("closed") is not None and pair.get("open-slot") is not None:
                diffs.append({"zone_grain_d_mm": d, "g_over_d": rows[0]["gap_mm"] / d, "seed": seed,
                              "theta_min_closed_minus_open_deg": pair["closed"] - pair["open-slot"]})
    scatter = pour_scatter(next((c for c in summary["cases"] if c["name"] == BASELINE), None))
    return {"rows": rows, "closed_minus_open": diffs, "per_case": per_case,
            "scatter": scatter_note(scatter) if rows else None}


#: The sensitivity study's settings: the summary case's key, its name in the tables, its unit, and whether its
#: range is read in decades (the damping and the rate cap span a decade: the change per decade is their slope).
SENSITIVITY_SETTINGS = (("hinge_damping_Nms", "hinge damping", "N m s/rad", True),
                        ("omega_cap_rad_s", "hinge rate cap", "rad/s", True),
                        ("friction_foot", "grain-foot friction", "", False))
SENSITIVITY_FACTS = STUDY_FACTS
SENSITIVITY_BASELINE = BASELINE


def _baseline(summary: dict) -> tuple[dict | None, dict, dict]:
    """(the baseline case, its fresh runs' facts by seed, its pour scatter)."""
    base = next((c for c in summary["cases"] if c["name"] == BASELINE), None)
    return base, {r["seed"]: r["facts"] for r in _fresh_runs(base)}, pour_scatter(base)


def sensitivity_study(summary: dict) -> dict:
    """The closed fold's facts against the hinge's damping and rate cap and the grain-foot friction (study
    "sensitivity"): each row one setting of the baseline case changed, on the same bed and
    pour; its facts, their change from the baseline's run on that pour (and in baseline pour sd), and per
    setting the change per decade (damping, cap) or per 0.1 of friction between the two ends of its range
    where both are archived."""
    base, base_by_seed, scatter = _baseline(summary)
    rows = []
    for c in (c for c in summary["cases"] if c["study"] == "sensitivity"):
        changed = [(k, label, unit, log) for k, label, unit, log in SENSITIVITY_SETTINGS
                   if base is not None and c.get(k) != base.get(k)]
        if len(changed) != 1:
            continue            # a row must change exactly one setting of the baseline
        key, label, unit, log = changed[0]
        for r in c["runs"]:
            row = {"name": c["name"], "setting": key, "label": label, "unit": unit, "value": c[key],
                   "baseline_value": base[key], "seed": r["seed"], "status": r["status"], **_cost(r)}
            _changes(row, r["facts"], base_by_seed.get(r["seed"]), scatter)
            rows.append(row)
    order = {k: i for i, (k, *_rest) in enumerate(SENSITIVITY_SETTINGS)}
    rows.sort(key=lambda r: (order[r["setting"]], r["value"]))
    slopes = []
    for key, label, unit, log in SENSITIVITY_SETTINGS:
        ends = [r for r in rows if r["setting"] == key and r["status"] == "fresh"]
        if len(ends) < 2:
            continue
        lo, hi = ends[0], ends[-1]
        span = math.log10(hi["value"] / lo["value"]) if log else (hi["value"] - lo["value"]) / 0.1
        b = base_by_seed.get(lo["seed"], {}) if lo["seed"] == hi["seed"] else {}
        slopes.append({"setting": key, "label": label, "per": "decade" if log else "0.1",
                       "from": lo["value"], "to": hi["value"],
                       **{f"{k}_per": (None if hi[k] is None or lo[k] is None else (hi[k] - lo[k]) / span)
                          for k in SENSITIVITY_FACTS},
                       # the baseline lies between the ends (else the ends' slope hides a turn between them)
                       **{f"{k}_monotone": (None if None in (hi[k], lo[k], b.get(k)) else
                                            bool(min(lo[k], hi[k]) <= b[k] <= max(lo[k], hi[k])))
                          for k in SENSITIVITY_FACTS}})
    first = base_by_seed.get(rows[0]["seed"], {}) if rows else next(iter(base_by_seed.values()), {})
    return {"baseline": BASELINE if base is not None else None,
            "baseline_facts": {k: first.get(k) for k in SENSITIVITY_FACTS},
            "baseline_settings": {k: (base or {}).get(k) for k, *_rest in SENSITIVITY_SETTINGS},
            "baseline_scatter": scatter, "rows": rows, "slopes": slopes,
            "scatter": scatter_note(scatter) if rows else None}


#: The domain study's settings: the summary case's key, the boundary it moves, and how much the clearance to
#: that boundary changes per unit of the key's change (the box's width and length grow on both sides).
DOMAIN_SETTINGS = (("floor_estimate_mm", "floor", 1.0), ("box_y_mm", "side", 0.5), ("box_x_mm", "end", 0.5))


def domain_study(summary: dict) -> dict:
    """The closed fold's facts against the bed's extent (study "domain"): each row one of the
    floor depth (the bed under the foot's bottom edge as the plan estimates it), the box's width (both side
    clearances) or its length (both end clearances) changed from the baseline; its facts, their change from the
    baseline's mean over its pours (a new box is a new pour even with the same seed; its one pour while it has
    one) and in baseline pour sd, and whether each moved by less than one sd."""
    base, base_by_seed, scatter = _baseline(summary)
    rows = []
    for c in (c for c in summary["cases"] if c["study"] == "domain"):
        changed = [(k, b, per) for k, b, per in DOMAIN_SETTINGS if base is not None and c.get(k) != base.get(k)]
        if len(changed) != 1:
            continue            # a row must change exactly one extent of the baseline
        key, boundary, per = changed[0]
        for r in c["runs"]:
            row = {"name": c["name"], "setting": key, "boundary": boundary, "value": c[key],
                   "baseline_value": base[key], "clearance_change_mm": per * (c[key] - base[key]),
                   "seed": r["seed"], "status": r["status"], **_cost(r)}
            # a new box is a new pour even with the same seed: the row is read against the baseline's mean
            # over its pours (its one pour while it has one)
            mean = {k: scatter[k]["mean"] for k in STUDY_FACTS} if scatter["n_pours"] >= 2 else None
            _changes(row, r["facts"], mean or base_by_seed.get(r["seed"]), scatter)
            row["against"] = "the baseline's mean over its pours" if mean else "the baseline's pour"
            for k in STUDY_FACTS:
                z = row[f"{k}_change_sd"]
                row[f"{k}_within_one_sd"] = None if z is None or scatter["n_pours"] < 2 else abs(z) < 1.0
            rows.append(row)
    order = {k: i for i, (k, *_rest) in enumerate(DOMAIN_SETTINGS)}
    rows.sort(key=lambda r: (order[r["setting"]], r["value"]))
    return {"baseline": BASELINE if base is not None else None,
            "baseline_extent": {k: (base or {}).get(k) for k, *_rest in DOMAIN_SETTINGS},
            "baseline_scatter": scatter, "rows": rows, "per_setting": _domain_means(rows, scatter),
            "scatter": scatter_note(scatter, against_mean=True) if rows else None}


def _domain_means(rows: list[dict], scatter: dict) -> list[dict]:
    """Per domain setting run on several pours: each fact's mean over its fresh pours, its change from the
    baseline's mean, and that change in units of its standard error sd * sqrt(1/n + 1/N) (sd the baseline's
    pour-to-pour sd, the one scatter measured on four or more pours; n the row's pours, N the baseline's)."""
    out = []
    for key in dict.fromkeys((r["setting"], r["value"]) for r in rows):
        runs = [r for r in rows if (r["setting"], r["value"]) == key and r["status"] == "fresh"]
        if len(runs) < 2 or scatter["n_pours"] < 2:
            continue
        m = {"setting": key[0], "boundary": runs[0]["boundary"], "value": key[1], "n_pours": len(runs),
             "seeds": [r["seed"] for r in runs]}
        for k in STUDY_FACTS:
            st, base_mean, sd = _stats([r[k] for r in runs]), scatter[k]["mean"], scatter[k]["sd"]
            m[k] = st
            change = None if st["mean"] is None or base_mean is None else st["mean"] - base_mean
            se = None if not sd else sd * math.sqrt(1.0 / len(runs) + 1.0 / scatter["n_pours"])
            m[f"{k}_change"] = change
            m[f"{k}_change_se"] = None if change is None or not se else change / se
        out.append(m)
    return out


#: The candidate causes of the closed fold's missed closed angle that no run here tests, each with what is
#: known of it (the report says which study rules out each candidate cause).
UNTESTED_CAUSES = (
    ("the film's bending stiffness", "estimated, not run: its torque over a full close is 25-100 times below the "
     "grains' mean torque on a plate (liggghts_inputs/README.md, the closed fold)", "ruled out by that estimate"),
    ("the plates' own bending (100 um paperboard, Sec. 2.1)", "not modelled, not estimated", "not ruled out"),
    ("the experiment's 1:2 mixture of 1 and 2 mm beads (Sec. 3.1)", "not run: the zone is monodisperse",
     "not ruled out"),
    ("grains finer than g/d 2.5", "not run: the 1 mm beads give g/d 5, a zone of them about 8 times the 2 mm "
     "zone's spheres", "not ruled out"),
)


def _theta_runs(summary: dict, pick) -> list[float]:
    return [r["facts"]["theta_min_deg"] for c in summary["cases"] if pick(c)
            for r in c["runs"] if r["status"] == "fresh" and r["facts"].get("theta_min_deg") is not None]


def closed_angle_causes(summary: dict, band_lo_deg: float) -> list[dict]:
    """Each candidate cause of the closed fold's low closed angle (the experiment's 45-FJ theta_min band
    starts at band_lo_deg) beside the study that varies it: the runs, their theta_min range and whether any
    reaches the band; the causes no run varies, with what is known of them (UNTESTED_CAUSES)."""
    base = next((c for c in summary["cases"] if c["name"] == BASELINE), None)
    rows = []

    def row(cause, study, values, what):
        n = len(values)
        verdict = ("not run" if n == 0 else
                   (f"reaches the band in {sum(v >= band_lo_deg for v in values)} of {n} runs"
                    if any(v >= band_lo_deg for v in values)
                    else f"no run reaches the band ({n} run{'s' if n > 1 else ''})"))
        rows.append({"cause": cause, "study": study, "what": what, "n_runs": n,
                     "theta_min_lo_deg": min(values) if values else None,
                     "theta_min_hi_deg": max(values) if values else None, "verdict": verdict})

    row("the grains too coarse for the margin", "fold (closed folds, g/d 1.25-2.5)",
        _theta_runs(summary, lambda c: c["study"] == "fold" and c.get("fold") == "closed"),
        "the zone's grain from 4 to 2 mm around the closed fold")
    row("the open slot (nothing closing the fold end)", "fold (open-slot controls)",
        _theta_runs(summary, lambda c: c["study"] == "fold" and c.get("fold") == "open-slot"),
        "the same beds with the slot open: closing it is the change under test")
    for key, label, unit, _log in SENSITIVITY_SETTINGS:
        row(f"the {label}", "sensitivity",
            _theta_runs(summary, lambda c, k=key: c["study"] == "sensitivity" and base is not None
                        and c.get(k) != base.get(k)), f"the {label} over its stated range")
    row("the bed bounding the foot", "domain", _theta_runs(summary, lambda c: c["study"] == "domain"),
        "the floor depth, the side and the end clearances, one at a time")
    row("a lucky or unlucky pour", "the baseline's pours", _theta_runs(summary, lambda c: c["name"] == BASELINE),
        "the same case on several pours")
    for cause, what, verdict in UNTESTED_CAUSES:
        rows.append({"cause": cause, "study": None, "what": what, "n_runs": 0, "theta_min_lo_deg": None,
                     "theta_min_hi_deg": None, "verdict": verdict})
    return rows
