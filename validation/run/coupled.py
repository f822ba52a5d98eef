"""The coupled burrower: LIGGGHTS foot pairs co-simulated with the FMU's dynamic burrower, the
harness acting as FMI master through fmpy.  Motion goes to the granular side, force comes back, every
communication step (the way DEM is coupled to multibody codes).

The derivation and the choices behind it: docs/coupling.md, section validation.run.coupled.
"""
from __future__ import annotations

import json
import math
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd

from fmu.harness import Slave, fmu_design_params
from rft_model.calibrate import PAPER_RT_45FJ
from rft_model.designs import design
from rft_model.locomotion import burrow
from validation.paths import DECK_DIR, REPO
from validation.run.lifecycle import Child
from validation.run.liggghts import (
    LiggghtsError,
    _fmt,
    ensure_bed,
    first_error_line,
    packing_fraction,
)
from validation.run.meshes import write_foot_meshes
from validation.spec.hybrid import (
    POSITION_TOL_M,
    SPEED_LIMIT_FACTOR,
    HybridSpec,
    comm_step_s,
    spec_of_scene,
)


class Diverged(RuntimeError):
    """The coupled run left its bounds (speed, path, position consistency): the step is too long."""


class _DemPair:
    """The LIGGGHTS child of validation.run.hybrid_child, spoken to line by line."""

    def __init__(self, spec: HybridSpec, out_dir: Path, progress: bool):
        foot, bed = spec.foot_scene(), spec.bed
        cached = ensure_bed(bed, ranks=1, timeout_s=spec.timeout_s, progress=progress)
        out_dir.mkdir(parents=True, exist_ok=True)
        d = foot.foot
        write_foot_meshes(out_dir / "meshes", d.l_m, d.h_m, d.t_m, d.w_c_m)
        self.log, self.screen = out_dir / "log.foot", out_dir / "screen.txt"
        top_z = cached.surface_z_m - foot.foot_top_depth_m
        variables = foot.deck_vars(bed, top_z)
        paths = {"bed_restart": cached.restart, "mesh_dir": out_dir / "meshes", "out_dir": out_dir,
                 "deck_dir": DECK_DIR}
        self.packing = packing_fraction(cached.folder / "bed_atoms.txt", bed.box_x_m, bed.box_y_m, cached.surface_z_m)
        (out_dir / "scene.json").write_text(json.dumps({"hybrid": spec.as_dict(), "scene": foot.as_dict(),
                                                        "bed_key": cached.folder.name, "foot_top_z_m": top_z,
                                                        "bed_packing_fraction": self.packing,
                                                        "variables": variables}, indent=1, default=str))
        self.timing_file = out_dir / "hybrid_timing.json"
        job = {"deck": str(DECK_DIR / "in.foot"), "finish": str(DECK_DIR / "in.finish"), "log": str(self.log),
               "screen": str(self.screen), "variables": {k: _fmt(v) for k, v in variables.items()},
               "paths": {k: str(v) for k, v in paths.items()}, "steps_per_exchange": spec.steps_per_exchange,
               "timing_file": str(self.timing_file)}
        (out_dir / "hybrid_job.json").write_text(json.dumps(job, indent=1))
        self.err = open(out_dir / "child_stderr.txt", "wb")
        self.proc = Child([sys.executable, "-m", "validation.run.hybrid_child", str(out_dir / "hybrid_job.json")],
                          cwd=REPO, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self.err)
        first = self._read()
        self.dt_s, n = first[0], int(first[1])
        assert n == spec.steps_per_exchange
        self.start = first[2:]

    def _fail(self, what: str):
        self.proc.kill()
        self.err.close()
        err = first_error_line(self.log, self.screen)
        if err is None:
            tail = (self.log.parent / "child_stderr.txt").read_text(errors="replace").strip().splitlines()[-1:]
            err = f"the LIGGGHTS child {what}" + (f": {tail[0]}" if tail else "")
        raise LiggghtsError(err, self.log)

    def _read(self) -> list[float]:
        line = self.proc.proc.stdout.readline()
        if not line:
            self._fail("stopped")
        return [float(w) for w in line.split()]

    def step(self, vx: float) -> list[float]:
        """Move the foot at vx for one communication step: (mean force, end force, x, theta_L, theta_R)."""
        try:
            self.proc.proc.stdin.write(f"step {vx!r}\n".encode())
            self.proc.proc.stdin.flush()
        except BrokenPipeError:
            self._fail("stopped")
        return self._read()

    def finish(self) -> dict:
        try:
            self.proc.proc.stdin.write(b"end\n")
            self.proc.proc.stdin.flush()
        except BrokenPipeError:
            self._fail("stopped")
        line = self.proc.proc.stdout.readline()
        if line.strip() != b"done":
            self._fail("did not finish (in.finish)")
        self.proc.wait(60)
        self.err.close()
        timing = json.loads(self.timing_file.read_text())
        timing.update(child_cpu_s=getattr(self.proc, "cpu_s", None), child_peak_rss_mb=getattr(self.proc, "peak_rss_mb", None))
        return timing

    def kill(self):
        self.proc.kill()
        if not self.err.closed:
            self.err.close()


def _fmu(spec: HybridSpec, depth_m: float, front_external: bool):
    """The FMU in the dynamic mode (fmu.harness.Slave: fmpy's FMU2Slave / FMU3Slave), initialised."""
    d = design(spec.design_name).with_(depth_m=depth_m)
    s = Slave(spec.fmi_version, name="burrower")
    s.init(**fmu_design_params(d), coupling_mode="dynamic", stroke_m=spec.stroke_m, period_s=spec.period_s,
           front_force_external=front_external, pair_mass_kg=spec.pair_mass_kg,
           actuator_stiffness_N_per_m=spec.stiffness_N_per_m, actuator_damping_N_s_per_m=spec.damping_N_s_per_m)
    return s


FMU_READ = ("x_front_m", "x_rear_m", "v_front_m_per_s", "v_rear_m_per_s", "actuator_force_N",
            "medium_force_front_N", "medium_force_rear_N", "kinetic_energy_J", "medium_work_J", "lost_travel_m",
            "actuator_work_J", "extension_m", "theta_rear_rad")


def _read_fmu(s) -> dict:
    vrs = [s.vars[n].valueReference for n in FMU_READ]
    vals = s._call(s.fmu.getReal if s.version == 2 else s.fmu.getFloat64, vrs)
    return dict(zip(FMU_READ, vals))


def _period_on_grid(spec: HybridSpec) -> HybridSpec:
    """The period rounded so that its half is a whole number of communication steps (the drive's turning
    points fall on communication points)."""
    H = comm_step_s(spec)
    n_half = max(1, round(spec.period_s / 2 / H))
    return replace(spec, period_s=2 * n_half * H)


def run_rft_dynamic(spec: HybridSpec) -> dict:
    """The same FMU, same step, both pairs internal RFT at the DEM foot's depth: the coupled run without DEM."""
    spec = _period_on_grid(spec)
    depth = design(spec.design_name).h_m / 2
    s = _fmu(spec, depth, front_external=False)
    H = comm_step_s(spec)
    for _ in range(round(spec.n_cycles * spec.period_s / H)):
        s.step(H)
    rt = s.get("translation_ratio")
    s.free()
    return {"translation_ratio": rt}


def run_hybrid(spec: HybridSpec, out_dir: Path, progress: bool = True) -> tuple[pd.DataFrame, dict]:
    """Run the coupled burrower; returns the per-step table and the metrics (the checks, R_T, slips, cost)."""
    spec = _period_on_grid(spec.validate())
    out_dir = Path(out_dir)
    t0 = time.perf_counter()
    d = design(spec.design_name)
    depth = d.h_m / 2                    # the DEM foot's centroid depth (top edges level with the surface)
    H = comm_step_s(spec)
    n_steps = round(spec.n_cycles * spec.period_s / H)
    fwd, back = spec.planned_path_m
    m = spec.pair_mass_kg
    v_limit = SPEED_LIMIT_FACTOR * spec.drive_speed_m_s
    dem = _DemPair(spec, out_dir / "dem", progress)
    fmu = None
    rows = []
    diverged = ""
    try:
        if abs(dem.dt_s * spec.steps_per_exchange - H) > 1e-12 * H:
            raise RuntimeError(f"the deck's time step {dem.dt_s} s differs from the bed's {spec.bed.dt_s} s")
        fmu = _fmu(spec, depth, front_external=True)
        stable = fmu.get("stable_step_s")
        F_in = dem.start[0]
        fmu.set(front_force_input_N=F_in)
        prev = _read_fmu(fmu)
        W_front_used = 0.0
        last_print = time.perf_counter()
        for k in range(n_steps):
            fmu.step(H)
            o = _read_fmu(fmu)
            fxm, fx_end, x_dem, thL, thR = dem.step(o["v_front_m_per_s"])
            x_dem -= dem.start[2]            # the foot's displacement since the coupling began
            dx_f = o["x_front_m"] - prev["x_front_m"]
            W_front_used -= F_in * dx_f
            res_f = m * (o["v_front_m_per_s"] - prev["v_front_m_per_s"]) / H - (o["actuator_force_N"] + fxm)
            res_r = m * (o["v_rear_m_per_s"] - prev["v_rear_m_per_s"]) / H - (-o["actuator_force_N"]
                                                                            + o["medium_force_rear_N"])
            rows.append({"time_s": (k + 1) * H, "extension_m": o["extension_m"], "x_front_m": o["x_front_m"],
                         "x_rear_m": o["x_rear_m"], "v_front_m_s": o["v_front_m_per_s"],
                         "v_rear_m_s": o["v_rear_m_per_s"], "x_dem_m": x_dem,
                         "force_dem_used_N": F_in, "force_dem_mean_N": fxm, "force_dem_end_N": fx_end,
                         "force_rear_N": o["medium_force_rear_N"], "actuator_force_N": o["actuator_force_N"],
                         "lost_travel_m": o["lost_travel_m"], "kinetic_energy_J": o["kinetic_energy_J"],
                         "actuator_work_J": o["actuator_work_J"], "medium_work_fmu_J": o["medium_work_J"],
                         "front_work_used_J": W_front_used, "theta_dem_left_deg": math.degrees(thL),
                         "theta_dem_right_deg": math.degrees(thR), "theta_rear_deg": math.degrees(o["theta_rear_rad"]),
                         "residual_front_N": res_f, "residual_rear_N": res_r})
            if max(abs(o["v_front_m_per_s"]), abs(o["v_rear_m_per_s"])) > v_limit:
                diverged = f"a pair's speed passed {SPEED_LIMIT_FACTOR:g} x the drive speed at t = {(k + 1) * H:.4g} s"
            elif abs(x_dem - o["x_front_m"]) > POSITION_TOL_M + 1e-9 * abs(x_dem):
                diverged = f"the DEM foot and the FMU's front pair parted at t = {(k + 1) * H:.4g} s"
            elif not -back <= x_dem <= fwd:
                diverged = f"the DEM foot left its planned path [{-back * 1e3:g}, {fwd * 1e3:g}] mm"
            elif not all(math.isfinite(x) for x in (fxm, x_dem, *o.values())):
                diverged = f"a value stopped being finite at t = {(k + 1) * H:.4g} s"
            if diverged:
                break
            F_in = fxm
            fmu.set(front_force_input_N=F_in)
            prev = o
            if progress and time.perf_counter() - last_print > 5.0:
                last_print = time.perf_counter()
                print(f"hybrid {spec.design_name}: t = {(k + 1) * H:.3f} / {n_steps * H:.3f} s, "
                      f"{time.perf_counter() - t0:.0f} s", file=sys.stderr, flush=True)
        rt = fmu.get("translation_ratio")
        cycles = fmu.get("cycle_count")
        timing = dem.finish() if not diverged else {}
    except BaseException:
        dem.kill()
        raise
    finally:
        if fmu is not None:
            fmu.free()
    if diverged:
        dem.kill()
    df = pd.DataFrame(rows)
    wall = time.perf_counter() - t0
    metrics = hybrid_metrics(spec, df, stable, H)
    metrics.update(translation_ratio=rt if not diverged else None, cycle_count=int(cycles), diverged=diverged,
                   comm_step_s=H, stable_step_s=stable, comm_step_over_stable=H / stable, period_s_used=spec.period_s,
                   steps_per_exchange=spec.steps_per_exchange, dem_dt_s=dem.dt_s, depth_m=depth,
                   bed_packing_fraction=dem.packing,
                   cost={"wall_s": wall, "dem_steps": len(df) * spec.steps_per_exchange,
                         "n_spheres": spec.bed.n_spheres, "exchanges": len(df), **timing})
    return df, metrics


def hybrid_metrics(spec: HybridSpec, df: pd.DataFrame, stable: float, H: float) -> dict:
    """The per-step checks over the whole run, each beside its tolerance; the slip at each reversal."""
    if df.empty:
        return {}
    f_scale = max(float(df.force_dem_mean_N.abs().max()), 1e-12)
    res = np.maximum(df.residual_front_N.abs(), df.residual_rear_N.abs())
    k = int(res.idxmax())
    W = float(df.actuator_work_J.iloc[-1])
    W_rear = float(df.medium_work_fmu_J.iloc[-1] - df.front_work_used_J.iloc[-1])
    dx = np.diff(np.concatenate([[0.0], df.x_front_m.to_numpy()]))
    W_dem = float(-np.sum(df.force_dem_mean_N.to_numpy() * dx))
    KE = float(df.kinetic_energy_J.iloc[-1])
    energy_res = (W - KE - W_rear - W_dem) / W if W > 0 else math.nan
    # half-strokes: the commanded extension rises then falls; the anchoring pair's slip in each
    half = round(spec.period_s / 2 / H)
    x_f = np.concatenate([[0.0], df.x_front_m.to_numpy()])
    x_r = np.concatenate([[0.0], df.x_rear_m.to_numpy()])
    slips = []
    for j in range(len(df) // half):
        a, b = j * half, (j + 1) * half
        if j % 2 == 0:        # extension: the rear pair anchors; slip = its travel backwards (-x)
            slips.append({"half_stroke": j, "anchoring_pair": "rear (RFT)", "slip_mm": float(x_r[a] - x_r[b]) * 1e3})
        else:                 # contraction: the front pair (DEM) anchors; slip = its travel backwards
            slips.append({"half_stroke": j, "anchoring_pair": "front (DEM)", "slip_mm": float(x_f[a] - x_f[b]) * 1e3})
    body = 0.5 * (x_f + x_r)
    per_cycle = [float(body[(c + 1) * 2 * half] - body[c * 2 * half]) / spec.stroke_m
                 for c in range(len(df) // (2 * half))]
    return {
        "force_balance": {"residual_max_N": float(res.max()), "residual_max_rel": float(res.max()) / f_scale,
                          "residual_median_rel": float(res.median()) / f_scale,
                          "at_time_s": float(df.time_s.iloc[k]), "dem_force_max_N": f_scale,
                          "rear_residual_max_N": float(df.residual_rear_N.abs().max())},
        "lost_travel": {"max_m": float(df.lost_travel_m.abs().max()),
                        "max_fraction_of_stroke": float(df.lost_travel_m.abs().max()) / spec.stroke_m},
        "divergence": {"max_speed_over_drive": float(max(df.v_front_m_s.abs().max(), df.v_rear_m_s.abs().max()))
                       / spec.drive_speed_m_s,
                       "dem_fmu_position_mismatch_m": float((df.x_dem_m - df.x_front_m).abs().max()),
                       "speed_limit_factor": SPEED_LIMIT_FACTOR, "position_tolerance_m": POSITION_TOL_M},
        "energy": {"actuator_work_J": W, "dem_dissipated_J": W_dem, "rft_dissipated_J": W_rear,
                   "kinetic_end_J": KE, "residual": energy_res, "abs_residual": abs(energy_res)},
        "slip_at_reversals": slips,
        "translation_ratio_per_cycle": per_cycle,
    }


def scene_metrics(scene, out_dir: Path, progress: bool = True) -> dict:
    """Run a hybrid-burrow scene into out_dir (hybrid.csv, dem/); its metrics, with the RFT-only burrowers
    beside: the same FMU with both pairs RFT (dynamic), and rft_model's quasi-static burrower, at the DEM
    foot's depth; and the paper's R_T where the stroke has one (Sec. 4.3)."""
    spec = spec_of_scene(scene)
    df, m = run_hybrid(spec, out_dir, progress=progress)
    df.to_csv(out_dir / "hybrid.csv", index=False)
    t0 = time.perf_counter()
    rft_dyn = run_rft_dynamic(spec)
    d = design(spec.design_name).with_(depth_m=m["depth_m"])
    qs = burrow(d, spec.stroke_m, m["period_s_used"], n_cycles=spec.n_cycles).translation_ratio
    paper = PAPER_RT_45FJ.get(round(spec.stroke_m, 6)) if spec.design_name == "45-FJ" else None
    m.update(scene=scene.name, kind=scene.kind, design=scene.design, stroke_mm=scene.stroke_mm,
             description=scene.description,
             beside={"rft_dynamic_translation_ratio": rft_dyn["translation_ratio"],
                     "rft_quasi_static_translation_ratio": qs, "paper_translation_ratio": paper,
                     "wall_s": time.perf_counter() - t0},
             per_fidelity={"hybrid": {"wall_s": m["cost"]["wall_s"], "cached": 0}})
    return m
