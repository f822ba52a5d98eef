"""Every input a planned DEM run gets, for comparing two checkouts (the also_equal of rekey.json's step
sphere-loss-fix): for every case of every plan (validation/plans/*.json and the whole burrower's plans), each
seed's -var values of bed, zone and foot (repr: the digits in.foot and in.bed read), the bed's cache key inputs,
a closed fold's walls, foot_top_depth_m, ranks, the hinge coupling and Case.as_dict, as JSON on stdout.

    cd CHECKOUT && PYTHONPATH=CHECKOUT .venv/bin/python tools/plan_inputs_probe.py > inputs.json
"""
import json, sys
from pathlib import Path

import validation
from validation.spec import burrower_plans, plans

out = {"code": str(Path(validation.__file__).parent), "dem": {}, "burrower": {}}
for name in plans.plan_names():
    for case in plans.load_plan(name):
        sc = case.scene
        for seed in case.seeds:
            bed = case.bed_for(seed)
            out["dem"][f"{name}/{case.name}/{seed}"] = {
                "bed": {k: repr(v) for k, v in bed.deck_vars().items()},
                "zone": {k: repr(v) for k, v in bed.zone_deck_vars().items()} if bed.graded else None,
                "foot": {k: repr(v) for k, v in sc.deck_vars(bed, 0.0).items()},
                "foot_at_surface_0.05": {k: repr(v) for k, v in sc.deck_vars(bed, 0.05).items()},
                "fold_walls_m": repr(sc.fold_walls_m()) if sc.fold != "open-slot" else None,
                "foot_top_depth_m": repr(sc.foot_top_depth_m), "ranks": case.ranks,
                "hinge": [sc.hinge, sc.steps_per_call], "case": case.as_dict()}
for name in burrower_plans.plan_names():
    _, cases = burrower_plans.load_plan(burrower_plans.plan_path(name))
    for case in cases:
        for seed in case.seeds:
            bed = case.bed_for(seed)
            out["burrower"][f"{name}/{case.name}/{seed}"] = {
                "bed": {k: repr(v) for k, v in bed.deck_vars().items()},
                "zone": {k: repr(v) for k, v in bed.zone_deck_vars().items()} if bed.graded else None,
                "foot": {k: repr(v) for k, v in case.scene.deck_vars(bed, 0.0).items()}, "case": case.as_dict()}
json.dump(out, sys.stdout, indent=1, sort_keys=True, default=repr)
