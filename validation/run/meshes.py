"""STL meshes of the foot (Kim et al. 2023, Sec. 2.1 and 3.3.2), written into a run folder.

A mesh is data: each part is a closed box in its own frame, and in.foot places it with the mesh/surface
keywords ``rotate`` and ``move``.  Frames (x = travel, z = up, metres):
  plate_left.stl   hinge line on the z axis, plate along -x (length l), thickness t towards +y, z in [-h, 0]
  plate_right.stl  the mirror image: thickness towards -y
  intruder.stl     x in [-l, 0], y in [-w_c/2, w_c/2], z in [-h, 0]: its +x face carries the hinges

The closed fold of a joint (Sec. 2.1): the flexible joint is a 25 um Kapton film across a margin g = 5 mm
between intruder and plate (Fig. 2B); it closes the fold end of the pocket between them, so grains stay in the
pocket even when the foot is closed.  Here each fold end is a fixed rigid box (FootScene.fold_walls_m), written
as extra solids of intruder.stl (LIGGGHTS reads every solid of one STL file into one mesh), so the walls move
with the intruder; in.fold clears the grains they overlap before in.foot runs.  The open-slot meshes are the
three boxes alone.
"""
from __future__ import annotations

from pathlib import Path

#: The 12 triangles of a box, as corner indices (corner i has bits x = i&1, y = i&2, z = i&4), outward normals.
_BOX_FACES = (
    (0, 2, 3), (0, 3, 1),  # z-
    (4, 5, 7), (4, 7, 6),  # z+
    (0, 1, 5), (0, 5, 4),  # y-
    (2, 6, 7), (2, 7, 3),  # y+
    (0, 4, 6), (0, 6, 2),  # x-
    (1, 3, 7), (1, 7, 5),  # x+
)


def _box_stl(name: str, lo: tuple, hi: tuple) -> str:
    corners = [(hi[0] if i & 1 else lo[0], hi[1] if i & 2 else lo[1], hi[2] if i & 4 else lo[2]) for i in range(8)]
    lines = [f"solid {name}"]
    for a, b, c in _BOX_FACES:
        pa, pb, pc = corners[a], corners[b], corners[c]
        u = [pb[k] - pa[k] for k in range(3)]
        v = [pc[k] - pa[k] for k in range(3)]
        n = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
        norm = sum(x * x for x in n) ** 0.5
        lines.append("  facet normal {:.9g} {:.9g} {:.9g}".format(*(x / norm for x in n)))
        lines.append("    outer loop")
        for p in (pa, pb, pc):
            lines.append("      vertex {:.9g} {:.9g} {:.9g}".format(*p))
        lines.append("    endloop")
        lines.append("  endfacet")
    lines.append(f"endsolid {name}")
    return "\n".join(lines) + "\n"


def write_foot_meshes(folder: Path, l_m: float, h_m: float, t_m: float, w_c_m: float) -> dict:
    """Write the three STL files of the foot into ``folder``; return their paths by part name."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    parts = {
        "plate_left": ((-l_m, 0.0, -h_m), (0.0, t_m, 0.0)),
        "plate_right": ((-l_m, -t_m, -h_m), (0.0, 0.0, 0.0)),
        "intruder": ((-l_m, -0.5 * w_c_m, -h_m), (0.0, 0.5 * w_c_m, 0.0)),
    }
    paths = {}
    for name, (lo, hi) in parts.items():
        path = folder / f"{name}.stl"
        path.write_text(_box_stl(name, lo, hi))
        paths[name] = path
    return paths


def write_closed_intruder(folder: Path, l_m: float, h_m: float, w_c_m: float, walls: list) -> Path:
    """Overwrite ``folder``/intruder.stl with the intruder box and the fold walls (boxes in its frame)."""
    path = Path(folder) / "intruder.stl"
    text = _box_stl("intruder", (-l_m, -0.5 * w_c_m, -h_m), (0.0, 0.5 * w_c_m, 0.0))
    for k, (lo, hi) in enumerate(walls):
        text += _box_stl(f"fold_wall_{k}", lo, hi)
    path.write_text(text)
    return path


def world_boxes(walls: list, x_hinge_m: float, foot_top_z_m: float) -> list:
    """The walls' boxes in the bed's frame, the intruder placed as in.foot places it (move x_h0 0 foot_top_z)."""
    return [((lo[0] + x_hinge_m, lo[1], lo[2] + foot_top_z_m), (hi[0] + x_hinge_m, hi[1], hi[2] + foot_top_z_m))
            for lo, hi in walls]


def read_stl_solids(path: Path) -> dict:
    """Vertices of each solid of an ASCII STL file, by solid name (for the tests and checks)."""
    out, name = {}, None
    for line in Path(path).read_text().splitlines():
        w = line.split()
        if not w:
            continue
        if w[0] == "solid":
            name = w[1]
            out[name] = []
        elif w[0] == "vertex":
            out[name].append(tuple(float(x) for x in w[1:4]))
    return out
