"""The RFT model's headline predictions, pinned by a golden file (README, "Predictions beside the paper").

The derivation and the choices behind it: docs/locomotion.md, section rft_model.headlines.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from .calibrate import mobilisation_for_ratio
from .designs import design
from .locomotion import (
    COMPLIANCE_BAND_N_PER_M,
    burrow,
)
from .references import BURROWER_RUNS, paper_period_s, value
from .workmap import crossover_stroke_mm, optimum_at

GOLDEN = Path(__file__).resolve().parent / "golden" / "headlines.json"

#: Tolerances of the golden comparison, per unit: far below any change worth a decision (the work map's
#: grid resolves 0.1 deg and 0.1 mm; R_T is exact to the root finder's 1e-12), far above round-off.
TOLERANCES = {"deg": 0.05, "mm": 0.15, "fraction": 5e-4}

WORKMAP_STROKES_MM = (40.0, 50.0, 60.0, 70.0, 80.0)
RT_CASES = [(name, 100.0) for name in ("30-FJ", "30-noFJ", "45-FJ", "45-noFJ", "60-FJ", "60-noFJ")] + [("45-FJ", 30.0)]
MOBILISATION_MM = (0.0, 5.0, 10.0, 20.0)


#: Today's one DEM-fitted mobilisation length of the paper law, mm: the MOBILISATION_MM column nearest the
#: fit to the paper-scale DEM reversal (20.5 mm, README "DEM"; the 45FJ_reversal_paper scene's
#: comparison.reversal.dem_mobilisation_fit).  Fitted to DEM, never to a published R_T.  The one home of
#: this length: the effects below and the prediction table (rft_model.prediction) read it here.
DEM_REVERSAL_MOBILISATION_MM = 20.0
#: The paper's window is shown for the rigid-plastic paper law and with that mobilisation length; the
#: compliance band on the former.
EFFECTS_MOBILISATION_MM = (0.0, DEM_REVERSAL_MOBILISATION_MM)

GROUPS = ("work_map", "translation_ratio", "mobilisation_calibration", "effects")


def headline_figures(groups=GROUPS) -> dict:
    """The headline figures of the named groups (all by default), as {group: {name: {"value", "unit"}}}."""

    unknown = set(groups) - set(GROUPS)
    if unknown:
        raise ValueError(f"headline groups are {', '.join(GROUPS)}; unknown: {', '.join(sorted(unknown))}")
    out = {g: {} for g in groups}
    for s in WORKMAP_STROKES_MM if "work_map" in groups else ():
        out["work_map"][f"optimum_theta_max_at_{s:.0f}mm"] = {"value": optimum_at(s), "unit": "deg"}
    if "work_map" in groups:
        out["work_map"]["stroke_where_60_beats_45"] = {"value": crossover_stroke_mm(45.0, 60.0), "unit": "mm"}
    runs = {}                          # the rigid runs, shared by the two groups
    for name, s in RT_CASES if "translation_ratio" in groups else ():
        for dm in MOBILISATION_MM:
            runs[name, s, dm] = r = burrow(design(name), s * 1e-3, paper_period_s(s), mobilisation_m=dm * 1e-3,
                                           trajectory=False)
            out["translation_ratio"][f"{name}_{s:.0f}mm_dm{dm:g}mm"] = {"value": r.translation_ratio, "unit": "fraction"}
    for s in sorted(BURROWER_RUNS) if "effects" in groups else ():
        for dm in EFFECTS_MOBILISATION_MM:        # the paper's window, rigid
            r = runs.get(("45-FJ", s, dm)) or burrow(design("45-FJ"), s * 1e-3, paper_period_s(s),
                                                     mobilisation_m=dm * 1e-3, trajectory=False)
            out["effects"][f"45-FJ_{s:.0f}mm_dm{dm:g}mm_rigid_paper_window"] = {
                "value": r.translation_ratio_paper_window, "unit": "fraction"}
        for k in COMPLIANCE_BAND_N_PER_M:         # the compliance band, on the rigid-plastic paper law
            r = burrow(design("45-FJ"), s * 1e-3, paper_period_s(s), compliance_n_per_m=k, trajectory=False)
            tag = f"45-FJ_{s:.0f}mm_dm0mm_k{k:g}N_per_m"
            out["effects"][tag] = {"value": r.translation_ratio, "unit": "fraction"}
            out["effects"][tag + "_paper_window"] = {"value": r.translation_ratio_paper_window, "unit": "fraction"}
    for s, (rt_id, _) in sorted(BURROWER_RUNS.items()) if "mobilisation_calibration" in groups else ():
        dm = mobilisation_for_ratio(design("45-FJ"), s * 1e-3, value(rt_id), paper_period_s(s))
        out["mobilisation_calibration"][f"d_m_reproducing_{rt_id}"] = {
            "value": dm * 1e3 if dm is not None else None, "unit": "mm"}
    return out


def compare(now: dict, golden: dict) -> list[str]:
    """One line per figure outside its tolerance, missing or new; empty when the model matches."""
    bad = []
    for group in sorted(set(now) | set(golden)):
        a, b = now.get(group, {}), golden.get(group, {})
        for name in sorted(set(a) | set(b)):
            if name not in b:
                bad.append(f"{group}.{name}: new figure {a[name]['value']!r} (not in the golden file)")
                continue
            if name not in a:
                bad.append(f"{group}.{name}: in the golden file, no longer computed")
                continue
            v, g, unit = a[name]["value"], b[name]["value"], b[name]["unit"]
            tol = TOLERANCES[unit]
            if v is None or g is None:
                if (v is None) != (g is None):
                    bad.append(f"{group}.{name}: {v!r} against golden {g!r}")
            elif not (math.isfinite(v) and abs(v - g) <= tol):
                bad.append(f"{group}.{name}: {v:.6g} {unit} against golden {g:.6g} (tolerance {tol:g} {unit})")
    return bad


def read_golden(path: Path = GOLDEN) -> dict:
    return json.loads(path.read_text())["figures"]


def write_golden(path: Path = GOLDEN) -> dict:
    figs = headline_figures()
    doc = {"about": "Headline predictions of rft_model (README, 'Predictions beside the paper'). Regenerate only "
                    "deliberately: python -m rft_model.headlines --write (make golden-rft).",
           "tolerances": TOLERANCES, "figures": figs}
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(doc, indent=1, default=float) + "\n")
    tmp.replace(path)
    return figs


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m rft_model.headlines", description=__doc__.splitlines()[0])
    p.add_argument("--write", action="store_true", help=f"rewrite the golden file {GOLDEN.name} (deliberate)")
    a = p.parse_args(argv)
    if a.write:
        figs = write_golden()
        print(f"wrote {GOLDEN} ({sum(len(g) for g in figs.values())} figures)")
        return 0
    bad = compare(headline_figures(), read_golden())
    for line in bad:
        print(line)
    print("headline figures match the golden file" if not bad else f"{len(bad)} figure(s) differ from the golden file")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())

