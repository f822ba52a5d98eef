"""The bitwise check of rekey.json's step import-fold (docs/records.md): a tiny closed-fold case on a graded bed,
run with the flat layout of branch dem-foot (validation.dem) or with the layers, writing OUT_DIR/check.json (the
sha256 of the deck's table, the table, intruder.stl with its walls and in.fold's restart).

    cd CHECKOUT && PYTHONPATH=CHECKOUT .venv/bin/python tools/tiny_fold_check.py OUT_DIR   (its own bed cache)
"""
import hashlib, json, sys, time, os
from dataclasses import replace
from pathlib import Path
import validation
# decide by the checkout, not by a failed import: the venv's editable finder maps validation.* names to its own
# checkout when the imported package lacks them
if (Path(validation.__file__).parent / "spec").is_dir():
    from validation.spec.dem import TINY_BED, FootScene
    from validation.spec.plans import graded_bed
    from validation.run.liggghts import run_scene
    layout = "layers"
else:
    from validation.dem import TINY_BED, run_scene
    from validation.dem.scene import FootScene
    from validation.dem.reference import graded_bed
    layout = "flat"
out = Path(sys.argv[1]).resolve()
bed = replace(TINY_BED, box_y_m=0.09, n_spheres=2200)      # room for the 5 mm margin open at 45 deg
scene = FootScene(design_name="45-FJ", drive="closing", stroke_m=0.020, speed_m_s=0.040, gap_m=0.005, fold="closed")
gbed = graded_bed(bed, scene, 0.004, 0.004, 15.0)
t0 = time.time(); l0 = os.getloadavg()[0]
df = run_scene(scene, gbed, out / "run", timeout_s=3000, progress=False, cache_dir=out / "cache")
sha = lambda p: hashlib.sha256(Path(p).read_bytes()).hexdigest()
run = out / "run"
rec = {"layout": layout, "code": str(Path(validation.__file__).parent), "run_scene_module": run_scene.__module__,
       "run_scene_file": sys.modules[run_scene.__module__].__file__, "bed": gbed.as_dict(), "scene": scene.as_dict(),
       "foot_table_txt_sha256": sha(run / "foot_table.txt"), "table_csv_sha256": sha(run / "table.csv"),
       "intruder_stl_sha256": sha(run / "meshes" / "intruder.stl"), "fold_status": (run / "fold_status.txt").read_text(),
       "fold_restart_sha256": sha(run / "fold.restart"),
       "n_spheres": int(df.attrs["n_spheres"]), "n_spheres_table": sorted(set(int(x) for x in df["n_spheres"])),
       "wall_s": time.time() - t0, "load_1min_start_end": [l0, os.getloadavg()[0]],
       "theta_end_deg": [float(df["theta_left_deg"].iloc[-1]), float(df["theta_right_deg"].iloc[-1])]}
(out / "check.json").write_text(json.dumps(rec, indent=1))
print(json.dumps(rec, indent=1))
