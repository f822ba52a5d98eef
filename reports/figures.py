"""The figures of the report, drawn from the scene folders' CSVs and JSON files as PNGs beside them: theta(x)
and F(x) of every fidelity against every reference, the loading reversal zoomed, the burrower, the coupled
burrower, the DEM check's histories."""
from __future__ import annotations

import json
from pathlib import Path

import matplotlib
import numpy as np

from . import cost_report
from . import rft_report as R
from .cells import STYLE, num, ref_label
from .layout import legend_below, legend_outside

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

RFT_TABLES = ("workmap_grid", "workmap_optimum", "stage_forces", "translation_ratios", "mobilisation_calibration",
              "trajectory_45FJ_100mm", "designs")


# --- figures ----------------------------------------------------------------------------------------------
def _lab_frames(folder: Path, m: dict) -> dict:
    out = {}
    for name, block in (m.get("lab_references") or {}).items():
        f = folder / f"reference_{name}.csv"
        if f.exists():
            out[name] = (block, pd.read_csv(f))
    return out


def _fig_drag(folder: Path, dfs: dict, m: dict):
    labs = _lab_frames(folder, m)
    force_labs = {n: (b, d) for n, (b, d) in labs.items() if b["quantity"] == "force_over_Fc"}
    rev = (m.get("comparison") or {}).get("reversal")
    x_rev = m.get("stroke_mm")
    reversal = "reversal" in m.get("scene", "") or rev is not None or any(df.leg.max() > 0 for df in dfs.values())
    n = 2 + bool(force_labs) + bool(reversal)
    if n == 4:
        fig, grid = plt.subplots(2, 2, figsize=(12, 12))
        axs = list(grid.ravel())
    else:
        fig, axs = plt.subplots(1, n, figsize=(5.4 * n, 6.2))
        axs = list(axs)
    a, b = axs[0], axs[1]
    for fid, df in dfs.items():
        a.plot(df.displacement_mm, df.theta_deg, **STYLE[fid])
        b.plot(df.displacement_mm, df.resistance_N, **STYLE[fid])
    for name, (block, d) in labs.items():
        if block["quantity"] == "theta_deg":
            a.plot(d.displacement_mm, d.theta_deg, color="k", lw=0.9, label=f"lab: {name}" + (" (synthetic)" if block["synthetic"] else ""))
            a.fill_between(d.displacement_mm, d.theta_deg - block["u_D"], d.theta_deg + block["u_D"], color="k", alpha=0.12, lw=0)
    pp = m.get("published_points") or {}
    stroke = m.get("stroke_mm") or 0.0
    for rid, p in pp.items():
        if not any(v is not None for v in p["S"].values()) and "not comparable" in p.get("note", ""):
            continue
        if p["unit"] == "mm" and rid.startswith("open"):
            a.errorbar([p["D"]], [max(df.theta_deg.max() for df in dfs.values())],          # fully open
                       xerr=[p["u_D"]], fmt="o" if p["kind"] == "experiment" else "s", color="k" if p["kind"] == "experiment" else "0.45",
                       capsize=3, label=f"published: open after {ref_label(p)}")
        if p["unit"] == "deg" and rid.startswith("theta_min"):
            lo = stroke if m.get("comparison", {}).get("reversal") is not None or reversal else 0.0
            xs = [lo, max(df.displacement_mm.max() for df in dfs.values())]
            a.fill_between(xs, p["D"] - p["u_D"], p["D"] + p["u_D"], color="0.6", alpha=0.25, lw=0,
                           label=f"published closed angle {ref_label(p)}")
    if x_rev and reversal:
        for ax in (a, b):
            ax.axvline(x_rev, color="k", lw=0.8)
    a.set_ylabel("foot angle theta, deg"); b.set_ylabel("resistance of the pair + intruder, N")
    a.set_title("theta(x)"); b.set_title("F(x)")
    col = 2
    if force_labs:
        c = axs[col]; col += 1
        for name, (block, d) in force_labs.items():
            c.plot(d.displacement_mm, d.force_over_Fc, color="k", lw=0.8, label=f"lab: {name}" + (" (synthetic)" if block["synthetic"] else ""))
            for fid in dfs:
                ef = folder / f"E_{name}_{fid}.csv"
                if ef.exists():
                    e = pd.read_csv(ef)
                    c.plot(e.x, e.S, **STYLE[fid])
        c.set_ylabel("force of the feet / F_c, 1 (intruder removed, Sec. 3.1)"); c.set_title("F(x) / F_c against the lab data")
    notes = _zoom(axs[col], folder, dfs, m, x_rev, force_labs) if reversal and x_rev else []
    for ax in axs:
        ax.set_xlabel("path travelled, mm"); ax.grid(alpha=0.3)
        legend_below(ax, drop=0.17, notes=notes if ax is axs[-1] and notes else None)
    fig.suptitle(m.get("scene", "")); fig.tight_layout(); fig.savefig(folder / "figure.png", dpi=90); plt.close(fig)


def _zoom(z, folder: Path, dfs: dict, m: dict, x_rev: float, force_labs: dict):
    """The loading reversal: S and D of the resistance over the window after it, E shaded; returns the
    numbers it judges (written beside the legend, outside the axes)."""
    rev = (m.get("comparison") or {}).get("reversal")
    window = (rev or {}).get("window") or 20.0
    lo, hi = x_rev - 0.25 * window, x_rev + 1.75 * window
    notes = []
    if rev is not None and {"rft", "dem"} <= set(dfs):
        r, d = dfs["rft"], dfs["dem"]
        r1 = r[(r.displacement_mm >= lo) & (r.displacement_mm <= hi)]
        d1 = d[(d.displacement_mm >= lo) & (d.displacement_mm <= hi)]
        z.plot(r1.displacement_mm, r1.resistance_N, **STYLE["rft"])
        z.plot(d1.displacement_mm, d1.resistance_N, **STYLE["dem"])
        after_r = r1[r1.displacement_mm >= x_rev]
        dem_on_r = np.interp(after_r.displacement_mm, d1.displacement_mm, d1.resistance_N)
        z.fill_between(after_r.displacement_mm, dem_on_r, after_r.resistance_N, color="C1", alpha=0.3,
                       label="E = S - D (RFT - DEM)")
        ml = rev.get("mobilisation_length_mm") or {}
        notes.append(f"E at the reversal: {num(rev.get('E_at_reversal'), 3, 'N')}")
        notes.append(f"mean |E| over {num(window, 3)} mm: {num(rev.get('mean_abs_E_in_window'), 3, 'N')}")
        for fid in ("rft", "dem"):
            v = (ml.get(fid) or {}).get("95pct")
            notes.append(f"{fid.upper()} 95 % mobilised after {num(v, 3, 'mm') or 'never'}")
        conv = ((m.get("published_points") or {}).get("reversal_convergence_mm") or {}).get("S", {}).get("rft")
        notes.append(f"RFT within 10 % of DEM from {num(conv, 3, 'mm')} after the reversal" if conv is not None
                     else "RFT never within 10 % of DEM after the reversal (in this leg)")
        z.set_ylabel("resistance, N")
    elif force_labs:
        for name, (block, d) in force_labs.items():
            d1 = d[(d.displacement_mm >= lo) & (d.displacement_mm <= hi)]
            z.plot(d1.displacement_mm, d1.force_over_Fc, color="k", lw=0.8, label=f"lab: {name}")
            for fid in dfs:
                ef = folder / f"E_{name}_{fid}.csv"
                if not ef.exists():
                    continue
                e = pd.read_csv(ef)
                e = e[(e.x >= lo) & (e.x <= hi)]
                z.plot(e.x, e.S, **STYLE[fid])
                after = e[e.x >= x_rev]
                z.fill_between(after.x, after.D, after.S, color="C1", alpha=0.3, label=f"E ({fid} - lab)")
                pf = block["per_fidelity"].get(fid, {})
                notes.append(f"{fid.upper()}: E at the reversal {num(pf.get('E_at_reversal'), 3)}, mean |E| over "
                             f"{num(window, 3)} mm {num(pf.get('mean_abs_E_in_window'), 3)}, converged after "
                             f"{num(pf.get('convergence_mm'), 3, 'mm') or 'never'}")
        z.set_ylabel("force / F_c, 1")
    z.axvspan(x_rev, x_rev + window, color="0.9", zorder=0, label=f"{num(window, 3)} mm after the reversal")
    conv_ref = (m.get("published_points") or {}).get("reversal_convergence_mm")
    if conv_ref:
        z.axvline(x_rev + conv_ref["D"], color="k", ls=":", lw=1,
                  label=f"published convergence {ref_label(conv_ref)}")
    z.set_xlim(lo, hi)
    z.set_title("the loading reversal")
    return notes


def _fig_burrow(folder: Path, dfs: dict, m: dict):
    fig, (a, b) = plt.subplots(2, 1, figsize=(10, 5.5), sharex=True)
    for fid, df in dfs.items():
        a.plot(df.time_s, df.x_body_mm, **STYLE[fid])
        b.plot(df.time_s, df.theta_front_deg, **STYLE[fid])
    t_end = max(df.time_s.max() for df in dfs.values())
    for rid, p in (m.get("published_points") or {}).items():
        if "D_body_travel_mm" in p:
            a.errorbar([t_end], [p["D_body_travel_mm"]], yerr=[p["u_D_body_travel_mm"]], fmt="k*", ms=11, capsize=4,
                       label=f"published R_T {ref_label(p)} as body travel")
    a.set_ylabel("body position, mm"); b.set_ylabel("front foot angle, deg"); b.set_xlabel("time, s")
    for ax in (a, b):
        ax.grid(alpha=0.3); legend_outside(ax, fontsize=8)
    fig.suptitle(m.get("scene", "")); fig.tight_layout(); fig.savefig(folder / "figure.png", dpi=90); plt.close(fig)


def _fig_hybrid(folder: Path, df: pd.DataFrame, m: dict):
    """The coupled burrower: the pairs' positions and the forces on them through the cycles."""
    fig, (a, b) = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    a.plot(df.time_s, df.x_front_m * 1e3, color="C3", label="front pair (DEM foot)")
    a.plot(df.time_s, df.x_rear_m * 1e3, color="C0", ls="--", label="rear pair (RFT)")
    a.plot(df.time_s, 0.5 * (df.x_front_m + df.x_rear_m) * 1e3, color="k", lw=1.5, label="body")
    a.set_ylabel("position, mm")
    b.plot(df.time_s, df.force_dem_mean_N, color="C3", lw=0.8, label="grains on the front pair (step mean)")
    b.plot(df.time_s, df.force_rear_N, color="C0", ls="--", lw=0.8, label="RFT on the rear pair")
    b.plot(df.time_s, df.actuator_force_N, color="0.4", lw=0.8, label="actuator (on the front pair)")
    b.set_ylabel("force along +x, N"); b.set_xlabel("time, s")
    for ax in (a, b):
        ax.grid(alpha=0.3); legend_outside(ax, fontsize=8)
    fig.suptitle(f"{m.get('scene', '')}: R_T = {num(m.get('translation_ratio'), 3)}")
    fig.tight_layout(); fig.savefig(folder / "figure.png", dpi=90); plt.close(fig)



def write_figures(root: Path, summary: dict):
    """The figures of every scene that ran (from its CSVs), as PNGs in scenes/<name>/."""
    for name, e in summary["scenes"].items():
        folder = root / "scenes" / name
        if e["status"] == "error":
            continue
        m = e["metrics"]
        if e["kind"] == "dem-reference":          # the reference set's figures are drawn in its section
            check = json.loads((folder / "dem_check.json").read_text()) if (folder / "dem_check.json").exists() else {}
            if check.get("histories"):
                fig_dem_check(folder / "dem_check.png", check["histories"])
            continue
        if e["kind"] == "cost":
            cost_report.figure(folder, m)
            continue
        if e["kind"] == "rft-predictions":
            t = {k: pd.read_csv(folder / f"{k}.csv") for k in RFT_TABLES}
            R._fig_workmap(folder, t["workmap_grid"], t["workmap_optimum"], m["work_map"])
            R._fig_stage(folder, t["stage_forces"])
            R._fig_rt(folder, t["translation_ratios"])
            R._fig_traj(folder, t["trajectory_45FJ_100mm"])
            continue
        if e["kind"] == "hybrid-burrow":
            _fig_hybrid(folder, pd.read_csv(folder / "hybrid.csv"), m)
            continue
        dfs = {f: pd.read_csv(folder / f"{f}.csv") for f in e["fidelities"]}
        (_fig_drag if e["kind"] == "foot-drag" else _fig_burrow)(folder, dfs, m)


def fig_dem_check(path: Path, hist: dict):
    """The DEM check's histories along the travelled path (validation.studies.dem_check.histories): every
    seed's DEM foot pair against both laws on the same legs; a dotted line at each reversal, its mode above."""
    fig, (a, b) = plt.subplots(2, 1, figsize=(9, 6.2), sharex=True)
    for j, (seed, rows) in enumerate(hist["dem"].items()):
        for k, r in enumerate(rows):
            lab = "DEM, each seed" if (j == 0 and k == 0) else None
            path_mm = np.asarray(r["path_m"]) * 1e3
            a.plot(path_mm, r["r_N"], color="C3", lw=0.7, alpha=0.6, label=lab)
            b.plot(path_mm, np.degrees(r["theta_rad"]), color="C3", lw=0.7, alpha=0.6, label=lab)
    for law, style in (("dem-calibrated", dict(color="C0", lw=1.8)), ("paper", dict(color="k", lw=1.2, ls="--"))):
        for k, r in enumerate(hist["laws"][law]):
            lab = f"law {law}" if k == 0 else None
            path_mm = np.asarray(r["path_m"]) * 1e3
            a.plot(path_mm, r["r_N"], label=lab, **style)
            b.plot(path_mm, np.degrees(r["theta_rad"]), label=lab, **style)
    modes = [r["mode"] for r in hist["laws"]["dem-calibrated"]]
    for x0, mode in zip(hist["travel_m"], modes):
        for ax in (a, b):
            ax.axvline(x0 * 1e3, color="0.5", ls=":", lw=0.8)
        a.annotate(mode, (x0 * 1e3, 1.0), xycoords=("data", "axes fraction"), xytext=(3, 2),
                   textcoords="offset points", fontsize=8, color="0.3", va="bottom")      # above the axes
    a.set_ylabel("resistance against the motion, N"); b.set_ylabel("foot angle theta, deg")
    b.set_xlabel("path travelled by the pair since rest, mm (dotted: a reversal)")
    for ax in (a, b):
        ax.grid(alpha=0.3); legend_outside(ax, fontsize=8)
    fig.suptitle(f"DEM check: {hist['case']}, {len(hist['dem'])} seeds")
    fig.tight_layout(); fig.savefig(path, dpi=90); plt.close(fig)
