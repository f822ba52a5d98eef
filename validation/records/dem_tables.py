"""README.md's generated block of the DEM archive and the study tables the report shares with it, as text from
summary.json (validation.records.dem_archive.summarise): one formatting of each table for both."""
from __future__ import annotations

import math

def fmt_num(x, digits=3, unit=""):
    """x to digits significant figures with its unit; "" for a missing or non-finite value."""
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return ""
    return f"{x:.{digits}g}" + (f" {unit}" if unit else "")


def sentence(text: str) -> str:
    """text with its first letter capitalised and the rest as it is (str.capitalize lowers units: N, mm)."""
    return text[:1].upper() + text[1:]


def fmt_mean_sd(stats: dict | None, digits=3) -> str:
    """'mean ± sd' of a fact's statistics ("" when it has no mean)."""
    if not stats or stats.get("mean") is None:
        return ""
    return fmt_num(stats["mean"], digits) + (f" ± {fmt_num(stats['sd'], 2)}" if stats.get("sd") is not None else "")


def _md_table(head: list[str], rows: list[list[str]]) -> list[str]:
    return ["| " + " | ".join(head) + " |", "| " + " | ".join("---" for _ in head) + " |"] + \
        ["| " + " | ".join(r) + " |" for r in rows]


def readme_tables(summary: dict) -> str:
    """README.md's generated block: every case, the comparison with the experiment, the cost study and the
    calibration runs, as Markdown from summary.json (the one source; a test holds the README to it)."""
    out = ["Generated from `validation/reference-data/dem/summary.json` by `python -m validation "
           "readme`; mean ± sd over the pours; wall time per run on one core (two on 2 MPI ranks), with the "
           "machine's 1-minute load average at each run's end.", ""]
    cases = [c for c in summary["cases"] if c["study"] != "calibration"]
    rows = []
    for c in cases:
        f = c["facts"]
        loads = [round(r["provenance"].get("load_average_1min_start_end", [None, None])[1] or 0, 1)
                 for r in c["runs"]]
        rows.append([c["name"], f"{c['n_seeds']}/{c['n_seeds_planned']}",
                     fmt_mean_sd(f.get("opening_distance_mm")), fmt_mean_sd(f.get("closing_distance_mm")),
                     fmt_mean_sd(f.get("theta_min_deg")), fmt_mean_sd(f.get("opening_O1_deg_per_mm2"), 2),
                     fmt_mean_sd(f.get("packing_fraction")), f"{c['n_spheres']} ({c['n_active']})",
                     fmt_mean_sd(c["wall_s"], 4) + f" ({', '.join(f'{x:g}' for x in loads)})"])
    out += _md_table(["case", "pours", "opening distance, mm", "closing distance, mm", "theta_min, deg",
                      "O1, deg/mm²", "packing", "spheres (active)", "wall s per run (load)"], rows)
    out += ["", "The reference configuration against the experiment (E = S - D; u_num the standard error over "
            "the pours combined with the grain-size study's GCI / 1.25 where its trend is monotone, u_D the "
            "published point's tolerance; within when |E| <= sqrt(u_num² + u_D²); the `dem_reference` scene "
            "gates these):", ""]
    rows = []
    for r in summary.get("experiment_comparison", []):
        d = "" if r.get("D") is None else fmt_num(r["D"]) + (f" ± {fmt_num(r['u_D'])}" if r.get("u_D") else "")
        verdict = r["verdict"] + (f" by {fmt_num(r['missed_by'], 2)}" if r.get("missed_by") else "")
        rows.append([r["check"], fmt_num(r.get("S")), fmt_num(r.get("sd"), 2), str(r.get("n") or ""),
                     fmt_num(r.get("u_num"), 2) + (" (grid " + fmt_num(r["u_num_grid"], 2) + ")" if r.get("u_num_grid") else ""),
                     d, fmt_num(r.get("E")), verdict])
    out += _md_table(["check", "DEM S", "seed sd", "n", "u_num", "published D ± u_D", "E", "verdict"], rows)
    out += joint_table(summary.get("joint_change") or {})
    cost = summary.get("cost_study", [])
    if cost:
        out += ["", "Cost of each trick against the full bed (45-FJ closing 80 mm, buried, one seed; errors against "
                "the full bed beside the reference set's seed sd):", ""]
        rows = [[r["note"], f"{r['n_spheres']} ({r['n_active']})", str(r["ranks"]), fmt_num(r["wall_s"], 4),
                 fmt_num(r["wall_ratio_to_full"], 2), fmt_num(r.get("cpu_s"), 4), fmt_num(r.get("cpu_ratio_to_full"), 2),
                 fmt_num(r.get("theta_min_deg_error_vs_full"), 2), fmt_num(r.get("theta_min_deg_seed_sd"), 2),
                 fmt_num(r.get("closing_distance_mm_error_vs_full"), 2), fmt_num(r.get("closing_distance_mm_seed_sd"), 2),
                 fmt_num(r.get("force_x_total_end_N_error_vs_full"), 2), fmt_num(r.get("force_x_total_end_N_seed_sd"), 2)]
                for r in cost]
        out += _md_table(["run", "spheres (active)", "ranks", "wall s", "wall / full", "CPU s (all ranks)", "CPU / full",
                          "theta_min error, deg", "seed sd", "closing distance error, mm", "seed sd",
                          "end force error, N", "seed sd"], rows)
    out += fold_table(summary.get("fold_study") or {})
    out += sensitivity_table(summary.get("sensitivity_study") or {})
    out += domain_table(summary.get("domain_study") or {})
    out += causes_table(summary.get("closed_angle_causes") or {})
    cal = [c for c in summary["cases"] if c["study"] == "calibration"]
    if cal:
        out += ["", "Calibration runs (locked feet: steady resistance in fresh grains, N):", ""]
        rows = [[c["name"], f"{c['n_seeds']}/{c['n_seeds_planned']}", fmt_mean_sd(c["facts"].get("theta_locked_deg")),
                 fmt_mean_sd(c["facts"].get("force_anchoring_steady_N")),
                 fmt_mean_sd(c["facts"].get("force_penetrating_steady_N")), fmt_mean_sd(c["wall_s"], 4)]
                for c in cal]
        out += _md_table(["case", "pours", "theta, deg", "anchoring, N", "penetrating, N", "wall s per run"], rows)
    failed = summary.get("failed_runs") or []
    if failed:
        out += ["", "Runs that failed by themselves with today's decks (archived as `failed.json`, skipped by the build "
                "while their provenance matches; `--retry-failed` reruns them):", ""]
        out += _md_table(["case", "seed", "what the run said"], [[f["case"], str(f["seed"]), f["error"]] for f in failed])
    return "\n".join(out)


def fold_rows(study: dict) -> list[list[str]]:
    """The fold study's rows as text (README and report): zone grain (g/d), fold, spheres, theta_min, closing
    distance, the steady penetrating force at the end, wall time, particle-steps/s of the drive, the load at start and end, the spheres lost."""
    rows = []
    for r in study.get("rows", []):
        load = r.get("load_average_1min_start_end") or [None, None]
        rows.append([f"{fmt_num(r['zone_grain_d_mm'])} mm ({r['g_over_d']:.2f})", r["fold"] or "",
                     str(r["seed"]) + ("" if r["status"] == "fresh" else f" ({r['status']})"),
                     f"{r['n_spheres']:,}" if r.get("n_spheres") else "", fmt_num(r.get("theta_min_deg")),
                     fmt_num(r.get("closing_distance_mm")), fmt_num(r.get("force_x_total_end_N")),
                     fmt_num(r.get("wall_s"), 4),
                     fmt_num(r.get("drive_particle_steps_per_s"), 3),
                     " / ".join(fmt_num(x, 2) for x in load), "" if r.get("spheres_lost") is None else str(r["spheres_lost"])])
    return rows


FOLD_HEAD = ["zone grain (g/d)", "fold", "seed", "spheres", "theta_min, deg", "closing distance, mm", "end force, N",
             "wall s",
             "particle-steps/s (drive)", "load 1 min, start / end", "spheres lost"]


def fold_table(study: dict) -> list[str]:
    """README.md's fold-study block (empty when no fold run is archived)."""
    if not study.get("rows"):
        return []
    out = ["", "The fold study (45-FJ closing from 45 deg over 80 mm at the surface, the margin g = 5 mm closed at "
           "its fold end beside its open-slot control on the same graded bed and pour; theta_min is the archive's "
           "fact; wall time on one core with the machine's 1-minute load at the run's start and end, shared with "
           "other runs; spheres lost over the drive's table, and in.finish refuses a run that lost any):", ""]
    out += _md_table(FOLD_HEAD, fold_rows(study))
    out += ["", fold_summary_text(study)]
    return out


def closed_minus_open_text(study: dict) -> str:
    """theta_min closed minus open per zone grain, on each pour both are archived on (the seed named when a
    grain has more than one such pour)."""
    diffs = study.get("closed_minus_open", [])
    many = {d["zone_grain_d_mm"] for d in diffs if sum(e["zone_grain_d_mm"] == d["zone_grain_d_mm"] for e in diffs) > 1}
    return ", ".join(f"{fmt_num(d['zone_grain_d_mm'])} mm (g/d {d['g_over_d']:.2f})"
                     + (f" seed {d['seed']}" if d["zone_grain_d_mm"] in many else "")
                     + f" {d['theta_min_closed_minus_open_deg']:+.2f} deg" for d in diffs)


def pours_text(study: dict) -> str:
    """Each fold case run on several pours: its mean ± sd over them."""
    return "; ".join(f"{c['name']} over {c['n_pours']} pours ({', '.join(str(s) for s in c['seeds'])}): theta_min "
                     f"{fmt_mean_sd(c['theta_min_deg'])} deg, closing distance {fmt_mean_sd(c['closing_distance_mm'])} mm, "
                     f"end force {fmt_mean_sd(c['force_x_total_end_N'])} N" for c in study.get("per_case", []))


def fold_summary_text(study: dict) -> str:
    """The sentences under the fold table (README and report)."""
    diffs, pours = closed_minus_open_text(study), pours_text(study)
    return ((f"theta_min closed minus open: {diffs}. " if diffs else "") + (f"{pours}. " if pours else "")
            + sentence(study["scatter"]) + ".")


SENS_HEAD = ["setting", "value (baseline)", "seed", "theta_min, deg", "change, deg", "closing distance, mm",
             "change, mm", "end force, N", "change, N", "wall s", "load 1 min, start / end", "spheres lost"]


def sensitivity_rows(study: dict) -> list[list[str]]:
    """The sensitivity study's rows as text (README and report): the setting changed, its value and the
    baseline's, each fact and its change from the baseline on the same pour, the cost and the spheres lost."""
    rows = []
    for r in study.get("rows", []):
        load = r.get("load_average_1min_start_end") or [None, None]
        unit = f" {r['unit']}" if r["unit"] else ""
        rows.append([r["label"], f"{fmt_num(r['value'])}{unit} ({fmt_num(r['baseline_value'])})",
                     str(r["seed"]) + ("" if r["status"] == "fresh" else f" ({r['status']})"),
                     *_fact_cells(r), fmt_num(r.get("wall_s"), 4), " / ".join(fmt_num(x, 2) for x in load),
                     "" if r.get("spheres_lost") is None else str(r["spheres_lost"])])
    return rows


def _signed(x) -> str:
    return "" if x is None else f"{x:+.3g}"


STUDY_FACT_KEYS = ("theta_min_deg", "closing_distance_mm", "force_x_total_end_N")


def _fact_cells(r: dict, mark_within: bool = False) -> list[str]:
    """Each study fact and its change from the baseline's pour, with the change in baseline pour sd where the
    baseline has several pours (and, for the domain study, whether it is within one sd)."""
    cells = []
    for k in STUDY_FACT_KEYS:
        z, within = r.get(f"{k}_change_sd"), r.get(f"{k}_within_one_sd")
        change = _signed(r.get(f"{k}_change")) + ("" if z is None else f" ({z:+.1f} sd)")
        if mark_within and within is not None:
            change += " within" if within else " MOVES"
        cells += [fmt_num(r.get(k)), change]
    return cells


def sensitivity_slopes_text(study: dict) -> str:
    """One sentence per setting archived at both ends of its range: each fact's change per decade (damping,
    rate cap) or per 0.1 of friction."""
    parts = []
    for s in study.get("slopes", []):
        def fig(k, unit):
            turn = "" if s.get(f"{k}_monotone") is not False else " (not monotone: the baseline lies outside)"
            return f"{_signed(s.get(f'{k}_per'))} {unit}{turn}"
        parts.append(f"{s['label']} {fmt_num(s['from'])} to {fmt_num(s['to'])}, per {s['per']}: theta_min "
                     f"{fig('theta_min_deg', 'deg')}, closing distance {fig('closing_distance_mm', 'mm')}, "
                     f"end force {fig('force_x_total_end_N', 'N')}")
    return "; ".join(parts)


def sensitivity_table(study: dict) -> list[str]:
    """README.md's sensitivity-study block (empty when no sensitivity run is archived)."""
    if not study.get("rows"):
        return []
    b = study.get("baseline_facts") or {}
    out = ["", f"The sensitivity study (one setting of the baseline {study['baseline']} changed per "
           f"row, on the same graded bed and pour; the baseline on that pour: theta_min {fmt_num(b.get('theta_min_deg'))} deg, "
           f"closing distance {fmt_num(b.get('closing_distance_mm'))} mm, end force {fmt_num(b.get('force_x_total_end_N'))} N; "
           "ranges fixed in validation/plans/sensitivity-study.json before the runs):", ""]
    out += _md_table(SENS_HEAD, sensitivity_rows(study))
    slopes = sensitivity_slopes_text(study)
    out += ["", (f"Per setting: {slopes}. " if slopes else "") + sentence(study["scatter"]) + "."]
    return out




DOMAIN_HEAD = ["boundary", "box or floor, mm (baseline)", "clearance change, mm", "seed", "spheres",
               "theta_min, deg", "change, deg", "closing distance, mm", "change, mm", "end force, N", "change, N",
               "wall s", "load 1 min, start / end", "spheres lost"]
#: what each domain setting's value is
DOMAIN_WHAT = {"floor_estimate_mm": "floor under the foot (estimated)", "box_y_mm": "box width",
               "box_x_mm": "box length"}


def domain_rows(study: dict) -> list[list[str]]:
    """The domain study's rows as text (README and report): the boundary moved, the box's width or length or the
    floor's estimated depth and the baseline's, each fact, its change from the baseline's pour (in baseline pour
    sd, and within one sd or not), the cost and the spheres lost."""
    rows = []
    for r in study.get("rows", []):
        load = r.get("load_average_1min_start_end") or [None, None]
        rows.append([r["boundary"], f"{DOMAIN_WHAT[r['setting']]} {fmt_num(r['value'])} ({fmt_num(r['baseline_value'])})",
                     _signed(r["clearance_change_mm"]),
                     str(r["seed"]) + ("" if r["status"] == "fresh" else f" ({r['status']})"),
                     f"{r['n_spheres']:,}" if r.get("n_spheres") else "", *_fact_cells(r, mark_within=True),
                     fmt_num(r.get("wall_s"), 4), " / ".join(fmt_num(x, 2) for x in load),
                     "" if r.get("spheres_lost") is None else str(r["spheres_lost"])])
    return rows


def domain_table(study: dict) -> list[str]:
    """README.md's domain-study block (empty when no domain run is archived)."""
    if not study.get("rows"):
        return []
    out = ["", f"The domain study (the floor depth, the box's width or its length changed from the "
           f"baseline {study['baseline']}, one per row, on the same seed; ranges fixed in "
           "validation/plans/domain-study.json before the runs (the plan says which rows were added after the first "
           "three and why); a new box is a new pour, so each change is from the "
           "baseline's mean over its pours; a fact is bounded by the bed when it moves by more than one baseline "
           "pour sd: 'within' or 'MOVES' beside each change):", ""]
    out += _md_table(DOMAIN_HEAD, domain_rows(study))
    means = domain_means_text(study)
    out += ["", sentence(study["scatter"]) + "." + (f" {means}." if means else "")]
    return out


def domain_means_text(study: dict) -> str:
    """One sentence per domain setting run on several pours: each fact's mean +- sd over its pours and the
    change of that mean from the baseline's, in its standard errors."""
    parts = []
    for m in study.get("per_setting", []):
        def fig(k, unit):
            st, z = m[k], m.get(f"{k}_change_se")
            return (f"{fmt_num(st['mean'])} +- {fmt_num(st['sd'])} {unit} ({_signed(m.get(f'{k}_change'))}"
                    + ("" if z is None else f", {z:+.1f} se") + ")")
        parts.append(f"{DOMAIN_WHAT[m['setting']]} {fmt_num(m['value'])} mm over {m['n_pours']} pours: theta_min "
                     f"{fig('theta_min_deg', 'deg')}, closing distance {fig('closing_distance_mm', 'mm')}, end force "
                     f"{fig('force_x_total_end_N', 'N')}")
    if not parts:
        return ""
    return ("Per setting run on several pours, the mean +- sd and its change from the baseline's mean in standard "
            "errors (the baseline's pour sd times sqrt(1/n + 1/N)): " + "; ".join(parts))


JOINT_HEAD = ["design", "fact", "experiment", "open-slot reference: pours", "open-slot mean ± sd (n)",
              "closed-fold reference: pours", "closed-fold mean ± sd (n)", "closed − open"]


def _pour(p: dict, key: str) -> str:
    v = p["value"]
    if key == "opening_O1_sign":
        text = "" if v is None else ("−" if v < 0 else "+" if v > 0 else "0")
    else:
        text = fmt_num(v)
    return (text or "not reached") + ("" if p["status"] == "fresh" else f" ({p['status']})")


def _joint_pours(col: dict, key: str) -> str:
    """Each archived pour's value (and its status when not fresh); the pours not archived counted, "not
    archived" when none is."""
    if not col["in_drag"]:
        return "not in this drag (no anchoring leg after the close)"
    done = [p for p in col["pours"] if p["status"] in ("fresh", "stale")]
    missing = [p for p in col["pours"] if p["status"] not in ("fresh", "stale")]
    if not done:
        return f"not archived (0 of {col['n_planned']} pours)"
    text = ", ".join(_pour(p, key) for p in done)
    if missing:
        states = sorted({p["status"] for p in missing})
        text += f"; {len(missing)} of {col['n_planned']} " + " or ".join(states)
    return text


def _joint_stats(col: dict, key: str) -> str:
    st = col["stats"]
    if not col["in_drag"] or not st["n"]:
        return ""
    if key == "opening_O1_sign":
        neg = sum(v < 0 for v in st["values"] if v is not None)
        text = f"{neg} of {st['n']} negative"
    else:
        text = fmt_mean_sd(st) + f" (n {st['n']})"
    if col["meets_band"] is None:
        return text
    if key == "opening_O1_sign":
        return text + (": the experiment's sign" if col["meets_band"] else ": not the experiment's sign")
    return text + (" in band" if col["meets_band"] else " out of band")


def _joint_band(band: dict | None) -> str:
    if band is None:
        return "none published"
    if band["kind"] == "negative":
        return band["text"]
    return f"{fmt_num(band['D'])} ± {fmt_num(band['u_D'])} {band['unit']}"


def _joint_diff(diff, unit: str, over_sd) -> str:
    if diff is None:
        return ""
    return f"{diff:+.3g}{unit}" + ("" if over_sd is None else f" ({over_sd:+.1f} open-slot sd)")


def joint_rows(block: dict) -> list[list[str]]:
    """The closed joint's change as text (README and report): per design and fact, the experiment's band, each
    fold's pours and mean ± sd (whether it meets the band), and the closed-minus-open difference of the means."""
    rows = []
    for d in block.get("designs", []):
        for r in d["rows"]:
            unit = f" {r['unit']}" if r["unit"] else ""
            diff = r.get("closed_minus_open")
            rows.append([d["design"], r["label"] + (f", {r['unit']}" if r["unit"] else ""), _joint_band(r["band"]),
                         _joint_pours(r["open"], r["fact"]), _joint_stats(r["open"], r["fact"]),
                         _joint_pours(r["closed"], r["fact"]), _joint_stats(r["closed"], r["fact"]),
                         _joint_diff(diff, unit, r.get("closed_minus_open_sd"))])
    return rows


def joint_intro(block: dict) -> str:
    """The sentence over the closed joint's table (README and report): which cases, which one the plans flag."""
    parts = []
    for d in block.get("designs", []):
        flagged = next((r[c]["case"] for r in d["rows"][:1] for c in ("open", "closed") if r[c]["flagged"]), None)
        parts.append(f"{d['design']}: {d['open_case']} beside {d['closed_case']}"
                     + (f" ({flagged} is the flagged reference)" if flagged else ""))
    return ("The reference drag (opening, then closing through the loading reversal, "
            "buried at the single-foot experiments' depth) on the open-slot foot beside the same drag on the "
            "closed-fold foot, each fact per pour with its mean ± sd over the pours and the experiment's band "
            "(rft_model.references; 'in band' when the mean is within it, for O1 the sign on every pour), and "
            "the difference of the means in the open-slot pours' sd; "
            + "; ".join(parts) + ".")


def joint_table(block: dict) -> list[str]:
    """README.md's block of the closed joint's change (empty before the summary has it)."""
    if not block.get("designs"):
        return []
    return ["", "What the closed joint changes. " + joint_intro(block), ""] + _md_table(JOINT_HEAD, joint_rows(block))


CAUSES_HEAD = ["candidate cause", "study", "what it varies", "runs", "theta_min range, deg", "verdict"]


def causes_rows(block: dict) -> list[list[str]]:
    """The closed angle's candidate causes as text (README and report)."""
    out = []
    for r in block.get("rows", []):
        lo, hi = r.get("theta_min_lo_deg"), r.get("theta_min_hi_deg")
        out.append([r["cause"], r["study"] or "none", r["what"], str(r["n_runs"]),
                    "" if lo is None else f"{lo:.2f} to {hi:.2f}", r["verdict"]])
    return out


def causes_table(block: dict) -> list[str]:
    """README.md's block of the closed angle's candidate causes (empty before the summary has it)."""
    if not block.get("rows"):
        return []
    out = ["", f"The closed fold's closed angle against each candidate cause of its miss (the experiment's "
           f"45-FJ theta_min band starts at {fmt_num(block['band_lo_deg'])} deg; fresh runs of each study, one "
           "pour each unless the study is the pours'):", ""]
    return out + _md_table(CAUSES_HEAD, causes_rows(block))
