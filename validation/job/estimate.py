"""A rough wall time of a scene on one core, for ``list`` and the progress line's time left."""
from __future__ import annotations

from validation.spec.dem import dem_specs
from validation.spec.hybrid import spec_of_scene
from validation.spec.scenes import Scene


def rough_cost_s(sc: Scene) -> float:
    """A rough wall time of a scene on one core, for ``list`` and the progress line's time left."""
    if sc.kind == "rft-predictions":
        return 20.0
    if sc.kind == "dem-reference":
        return 2.0
    if sc.kind == "cost":                  # fresh RFT / FMU points in child processes, archived DEM read
        return 15.0
    if sc.kind == "burrow":
        return 1.0 + 0.1 * sc.n_cycles
    if sc.kind == "hybrid-burrow":
        spec = spec_of_scene(sc)
        steps = sc.n_cycles * sc.period_s / spec.bed.dt_s
        return 10.0 + spec.bed.n_spheres * steps / 2.0e6 + spec.bed.n_spheres / 200.0
    cost = 1.0
    if "dem" in sc.fidelities:
        foot, bed = dem_specs(sc)
        steps = foot.path_m / foot.speed_m_s / bed.dt_s
        n = bed.n_spheres
        cost += n * steps / 2.0e6 + n / 200.0           # about 2e6 particle-steps/s (README), and the start
    return cost
