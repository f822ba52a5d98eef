"""The bitwise check of rekey.json's step sphere-loss-fix (docs/records.md): the tiny DEM case (plan tiny) and
a tiny active-zone case (the same scene with active_margin_m = 2 grains: its frozen strips 2 grains at the x ends
and 1.2 at the y sides, as the 6 mm cases'; W = active_wall_strip 0, the path in.foot's wall-strip edit
touches), each run with run_scene and a bed cache of its own, writing OUT_DIR/check.json: the sha256 of the deck's
table (foot_table.txt), the table (table.csv), the archive's table bytes (the CSV studies.dem_reference gzips),
every mesh file, the bed's restart, the -var values and the active zone's region line as LIGGGHTS read it.

    cd CHECKOUT && PYTHONPATH=CHECKOUT nice -n 19 .venv/bin/python tools/tiny_active_check.py OUT_DIR
"""
import hashlib, io, json, os, resource, sys, time
from dataclasses import replace
from pathlib import Path

import validation
from validation.run.liggghts import run_scene
from validation.spec.plans import plan

out = Path(sys.argv[1]).resolve()
sha = lambda p: hashlib.sha256(Path(p).read_bytes()).hexdigest()
(tiny,) = plan("tiny")
bed = tiny.bed_for(tiny.seeds[0])
cases = {"tiny": tiny.scene, "tiny-active": replace(tiny.scene, active_margin_m=2 * bed.grain_d_m)}
rec = {"code": str(Path(validation.__file__).parent), "run_scene_file": sys.modules[run_scene.__module__].__file__,
       "case": tiny.name, "seed": tiny.seeds[0], "bed": bed.as_dict(), "runs": {}}
for name, scene in cases.items():
    run = out / name
    t0, l0 = time.time(), os.getloadavg()[0]
    c0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    df = run_scene(scene, bed, run, timeout_s=3000, progress=False, cache_dir=out / "cache")
    c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    buf = io.StringIO()
    df.to_csv(buf, index=False, float_format="%.6g")      # the bytes studies.dem_reference.run_one gzips
    info = json.loads((run / "scene.json").read_text())
    cache = out / "cache" / info["bed_key"]
    rec["runs"][name] = {
        "scene": scene.as_dict(), "variables": info["variables"],
        "foot_table_txt_sha256": sha(run / "foot_table.txt"), "table_csv_sha256": sha(run / "table.csv"),
        "archive_table_csv_sha256": hashlib.sha256(buf.getvalue().encode()).hexdigest(),
        "meshes_sha256": {p.name: sha(p) for p in sorted((run / "meshes").iterdir())},
        "bed_key": info["bed_key"],
        "bed_restart_sha256": {p.name: sha(p) for p in sorted(cache.iterdir()) if p.suffix == ".restart"},
        "region_lines": [ln for ln in (run / "log.foot").read_text().splitlines() if ln.startswith("region")],
        "n_spheres": int(df.attrs["n_spheres"]), "n_active": int(df.attrs["n_active"]), "rows": len(df),
        "wall_s": round(time.time() - t0, 1), "liggghts_cpu_s": round(c1.ru_utime + c1.ru_stime
                                                                      - c0.ru_utime - c0.ru_stime, 1),
        "run_cpu_s": df.attrs.get("cpu_s"), "load_1min_start_end": [l0, os.getloadavg()[0]]}
(out / "check.json").write_text(json.dumps(rec, indent=1))
print(json.dumps(rec, indent=1))
