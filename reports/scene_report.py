"""Figures and the HTML section of the cross-fidelity scenes; plots what validation.pipeline computed."""
from __future__ import annotations

import html
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

STYLE = {"rft": dict(color="C0", ls="--", label="RFT"), "dem": dict(color="C3", ls="-", label="DEM (LIGGGHTS)"),
         "fmu": dict(color="C2", ls=":", lw=2.5, label="FMU (fmpy co-simulation)")}


def _fig_drag(folder: Path, dfs: dict, summary: dict):
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4))
    for fid, df in dfs.items():
        a.plot(df.displacement_mm, df.theta_deg, **STYLE[fid])
        b.plot(df.displacement_mm, df.resistance_N, **STYLE[fid])
    rev = summary.get("comparison", {}).get("reversal")
    if rev is not None:
        for ax in (a, b):
            ax.axvline(summary["stroke_mm"], color="k", lw=0.8)
        b.axvspan(summary["stroke_mm"], summary["stroke_mm"] + rev["window"], color="0.9", label="reversal window")
    a.set_ylabel("foot angle theta, deg"); b.set_ylabel("resistance of the pair + intruder, N")
    for ax in (a, b):
        ax.set_xlabel("displacement travelled, mm"); ax.grid(alpha=0.3); ax.legend(fontsize=8)
    fig.suptitle(summary["scene"]); fig.tight_layout(); fig.savefig(folder / "figure.png", dpi=100); plt.close(fig)


def _fig_burrow(folder: Path, dfs: dict, summary: dict):
    fig, (a, b) = plt.subplots(2, 1, figsize=(10, 5.5), sharex=True)
    for fid, df in dfs.items():
        a.plot(df.time_s, df.x_body_mm, **STYLE[fid])
        b.plot(df.time_s, df.theta_front_deg, **STYLE[fid])
    a.set_ylabel("body position, mm"); b.set_ylabel("front foot angle, deg"); b.set_xlabel("time, s")
    for ax in (a, b):
        ax.grid(alpha=0.3); ax.legend(fontsize=8)
    fig.suptitle(summary["scene"]); fig.tight_layout(); fig.savefig(folder / "figure.png", dpi=100); plt.close(fig)


def scene_section(root: Path, summaries: list[dict]) -> str:
    """Figures for each scene folder under root, and the HTML section that shows them."""
    parts = ["<h2>Scenes across the fidelities</h2>",
             "<p>E = S - D (ASME V&amp;V 20): S the lower fidelity, D the higher (DEM for foot drags, rft_model for "
             "the FMU). Wall time ratios against RFT show what accuracy costs.</p>"]
    for s in summaries:
        folder = root / "scenes" / s["scene"]
        dfs = {f: pd.read_csv(folder / f"{f}.csv") for f in s["fidelities"]}
        (_fig_drag if s["kind"] == "foot-drag" else _fig_burrow)(folder, dfs, s)
        walls = ", ".join(f"{f}: {v.get('wall_s', float('nan')):.3g} s" for f, v in s["fidelities"].items())
        parts.append(f"<h3>{html.escape(s['scene'])}</h3><p>{html.escape(s.get('description', ''))}</p>"
                     f"<p>wall time: {walls}</p><img src=\"scenes/{html.escape(s['scene'])}/figure.png\">"
                     f"<pre>{html.escape(json.dumps(s.get('comparison', {}), indent=1, default=float))}</pre>")
    return "\n".join(parts)


def drift_section(rows: list[dict]) -> str:
    """The newest run's figures beside the run before (validation.history)."""
    if not rows:
        return "<h2>History</h2><p>First recorded run: no earlier run to compare with.</p>"
    body = "".join(f"<tr><td>{html.escape(r['scene'])}</td><td>{html.escape(r['figure'])}</td><td>{r['now']:.6g}</td>"
                   f"<td>{r['before']:.6g}</td><td>{r['change']:+.3g}</td></tr>" for r in rows)
    return ("<h2>History: this run against the one before</h2><table><tr><th>scene</th><th>figure</th><th>now</th>"
            f"<th>before</th><th>change</th></tr>{body}</table>")
