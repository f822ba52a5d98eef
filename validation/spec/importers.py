"""Importers for a lab's own measurements, so that they can stand as the reference D of a scene.

A *data set* is a JSON file (data, never code) naming its CSV files and how their columns map:

* ``"kind": "video-tracking"``: a Tracker-style export (time and the x, y of probe points on the intruder
  and on each plate tip, as the paper's Sec. 3.1 records them) -> theta(x) per plate and their mean;
* ``"kind": "force-sensor"``: an F/T sensor log (time, Fx, ... at the paper's 150 Hz) with the arm's
  position or speed, and the intruder-only run -> F(x) of the feet alone, normalised by F_c, the mean
  force in the fully closed position (Sec. 3.1, Sec. 4.2 / Fig. 10 B).

Both return a DataFrame with the harness's foot-drag columns: ``displacement_mm`` (path travelled),
``leg`` (0, 1, ... between reversals) and ``theta_deg`` or ``resistance_N`` / ``force_over_Fc``.

Bad files are a DataError: one line naming the file, the row (1-based, as a spreadsheet counts it) and
the column, what is wrong and what is allowed.  ``python -m validation import DATASET.json`` turns it
into exit status 2 and writes nothing.
"""
from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from rft_model.references import published

KINDS = ("video-tracking", "force-sensor")
LENGTH_UNITS = {"mm": 1.0, "cm": 10.0, "m": 1000.0}           # -> mm
TIME_UNITS = {"s": 1.0, "ms": 1e-3}                            # -> s
FORCE_UNITS = {"N": 1.0, "mN": 1e-3, "kN": 1e3}               # -> N
SPEED_UNITS = {"mm/s": 1.0, "cm/s": 10.0, "m/s": 1000.0}      # -> mm/s
#: A change of direction counts as a reversal once the new direction has lasted this far (mm): tracking
#: jitter does not start a leg (choice of this project).
REVERSAL_MIN_MM = 1.0
_TOP = {"name", "kind", "description", "synthetic", "files", "columns", "units", "uncertainty",
        "penetrating_direction", "skip_comment_lines"}
_VIDEO = _TOP | {"hinge_offset"}
_FORCE = _TOP | {"F_c_window_mm", "force_sign", "sample_rate_Hz"}


class DataError(ValueError):
    """A data set or file that cannot be imported; the message names file, row and column."""


@dataclass(frozen=True)
class Dataset:
    """A checked data-set description (the JSON file), paths resolved against its folder."""

    path: Path
    name: str
    kind: str
    description: str
    synthetic: bool
    files: dict
    columns: dict
    units: dict
    uncertainty: dict
    penetrating_direction: float
    extra: dict = field(default_factory=dict)

    @property
    def quantity(self) -> str:
        """What the data set is compared on."""
        return "theta_deg" if self.kind == "video-tracking" else "force_over_Fc"

    @property
    def u_D(self) -> float:
        """The stated standard uncertainty of the compared quantity (V&V 20's u_D)."""
        return float(self.uncertainty[self.quantity])


def _fail(where: str, msg: str):
    raise DataError(f"{where}: {msg}")


def _header_row(path: Path) -> int:
    try:
        for i, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            if line.strip() and not line.lstrip().startswith("#"):
                return i
    except OSError:
        pass
    return 1


def _unit(ds_path, units: dict, key: str, table: dict, data_file: Path | None = None, columns=()) -> float:
    u = units.get(key)
    if u not in table:
        where = ""
        if data_file is not None:
            where = (f" (it is the unit of {data_file}: row {_header_row(data_file)}, column"
                     f"{'s' if len(columns) > 1 else ''} {', '.join(repr(c) for c in columns)})")
        _fail(str(ds_path), f"units.{key} must be one of {', '.join(table)}, got {u!r}{where}")
    return table[u]


def load_dataset(path) -> Dataset:
    """Read and check a data-set JSON file (DataError on the first thing wrong)."""
    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except OSError as e:
        raise DataError(f"{path}: cannot read: {e.strerror}") from None
    except json.JSONDecodeError as e:
        raise DataError(f"{path}: row {e.lineno}, column {e.colno}: not valid JSON ({e.msg})") from None
    if not isinstance(data, dict):
        _fail(str(path), "a data set must be a JSON object")
    kind = data.get("kind")
    if kind not in KINDS:
        _fail(str(path), f"kind must be one of {', '.join(KINDS)}, got {kind!r}")
    allowed = _VIDEO if kind == "video-tracking" else _FORCE
    extra = sorted(set(data) - allowed)
    if extra:
        _fail(str(path), f"unknown key {extra[0]!r}; allowed: {', '.join(sorted(allowed))}")
    for key in ("name", "files", "columns", "units", "uncertainty"):
        if key not in data:
            _fail(str(path), f"missing key {key!r}")
    if not isinstance(data["synthetic"] if "synthetic" in data else False, bool):
        _fail(str(path), "synthetic must be true or false")
    d = data.get("penetrating_direction", "+x")
    if d not in ("+x", "-x"):
        _fail(str(path), f"penetrating_direction must be +x or -x, got {d!r}")
    files = data["files"]
    need = ("run",) if kind == "video-tracking" else ("run", "intruder_only")
    if not isinstance(files, dict) or any(k not in files for k in need) or set(files) - set(need):
        _fail(str(path), f"files must name exactly {', '.join(need)}")
    resolved = {}
    for k, f in files.items():
        p = (path.parent / str(f)).resolve()
        if not p.is_file():
            _fail(str(path), f"files.{k}: no such file {str(f)!r} (paths are relative to the data set)")
        resolved[k] = p
    quantity = "theta_deg" if kind == "video-tracking" else "force_over_Fc"
    u = data["uncertainty"]
    if not isinstance(u, dict) or not isinstance(u.get(quantity), (int, float)) or isinstance(u.get(quantity), bool) \
            or not math.isfinite(u[quantity]) or u[quantity] < 0:
        _fail(str(path), f"uncertainty.{quantity} must be a number >= 0 (the reference's standard uncertainty u_D)")
    units = data["units"]
    if not isinstance(units, dict):
        _fail(str(path), "units must be a JSON object")
    cols = data["columns"]
    if not isinstance(cols, dict):
        _fail(str(path), "columns must be a JSON object")
    run = resolved["run"]
    _unit(path, units, "time", TIME_UNITS, run, [cols.get("time")])
    extra_fields = {}
    if kind == "video-tracking":
        for k in ("time", "intruder", "plates"):
            if k not in cols:
                _fail(str(path), f"columns.{k} is missing (time, intruder [x, y], plates {{name: [x, y]}})")
        plates = cols["plates"]
        if not isinstance(plates, dict) or not plates:
            _fail(str(path), "columns.plates must name at least one plate: {name: [x column, y column]}")
        off = data.get("hinge_offset", {})
        for name in plates:
            o = off.get(name) if isinstance(off, dict) else None
            if not (isinstance(o, list) and len(o) == 2 and all(isinstance(v, (int, float)) for v in o)):
                _fail(str(path), f"hinge_offset.{name} must be [dx, dy]: the hinge from the intruder probe, "
                                 "in units.length")
        extra_fields["hinge_offset"] = off
        lengths = [*cols["intruder"]] + [n for xy in plates.values() for n in xy]
        _unit(path, units, "length", LENGTH_UNITS, run, lengths)
    else:
        for k in ("time", "force_x"):
            if k not in cols:
                _fail(str(path), f"columns.{k} is missing")
        _unit(path, units, "force", FORCE_UNITS, run, [cols["force_x"]])
        if ("position" in cols) == ("speed" in cols):
            _fail(str(path), "columns must give exactly one of position or speed (the arm's)")
        if "position" in cols:
            _unit(path, units, "position", LENGTH_UNITS, run, [cols["position"]])
        else:
            _unit(path, units, "speed", SPEED_UNITS, run, [cols["speed"]])
        w = data.get("F_c_window_mm")
        if not (isinstance(w, list) and len(w) == 2 and all(isinstance(v, (int, float)) for v in w) and w[0] < w[1]):
            _fail(str(path), "F_c_window_mm must be [from, to] in mm of path travelled: where the foot is fully "
                             "closed (F_c is the mean force there, Sec. 4.2)")
        sign = data.get("force_sign", 1)
        if sign not in (1, -1):
            _fail(str(path), f"force_sign must be 1 (force_x is the medium's force on the foot) or -1, got {sign!r}")
        rate = data.get("sample_rate_Hz", published("force_sensor_rate_Hz").value)
        if isinstance(rate, bool) or not isinstance(rate, (int, float)) or not 0 < rate <= 1e5:
            _fail(str(path), f"sample_rate_Hz must be a number in (0, 100000], got {rate!r}")
        extra_fields.update(F_c_window_mm=tuple(float(v) for v in w), force_sign=sign, sample_rate_Hz=float(rate))
    return Dataset(path=path, name=str(data["name"]), kind=kind, description=str(data.get("description", "")),
                   synthetic=bool(data.get("synthetic", False)), files=resolved, columns=cols, units=units,
                   uncertainty=dict(u), penetrating_direction=1.0 if d == "+x" else -1.0, extra=extra_fields)


def read_columns(path: Path, names: list[str]) -> tuple[dict, list[int]]:
    """The named columns of a CSV file as float arrays, and each sample's row number in the file.

    Lines starting with '#' are comments.  The first other line is the header.  Every cell must be a finite
    number: an empty cell, NaN or text is a DataError naming the file, row and column.
    """
    try:
        lines = path.read_text(errors="replace").splitlines()
    except OSError as e:
        raise DataError(f"{path}: cannot read: {e.strerror}") from None
    rows = [(i + 1, line) for i, line in enumerate(lines) if line.strip() and not line.lstrip().startswith("#")]
    if not rows:
        raise DataError(f"{path}: no header row (the file is empty or only comments)")
    head_no, head = rows[0]
    header = [h.strip() for h in next(csv.reader([head]))]
    idx = {}
    for n in names:
        if n not in header:
            raise DataError(f"{path}: row {head_no}, column {n!r}: missing; the header has {', '.join(header)}")
        idx[n] = header.index(n)
    out = {n: [] for n in names}
    numbers = []
    for row_no, line in rows[1:]:
        cells = next(csv.reader([line]))
        for n in names:
            j = idx[n]
            cell = cells[j].strip() if j < len(cells) else ""
            try:
                v = float(cell)
            except ValueError:
                raise DataError(f"{path}: row {row_no}, column {n!r}: {cell!r} is not a number") from None
            if not math.isfinite(v):
                raise DataError(f"{path}: row {row_no}, column {n!r}: {cell!r} (every value must be a finite number)")
            out[n].append(v)
        numbers.append(row_no)
    if len(numbers) < 2:
        raise DataError(f"{path}: needs at least two data rows, has {len(numbers)}")
    return {n: np.asarray(v) for n, v in out.items()}, numbers


def _check_time(path: Path, t: np.ndarray, rows: list[int], col: str):
    bad = np.flatnonzero(np.diff(t) <= 0)
    if bad.size:
        i = int(bad[0]) + 1
        raise DataError(f"{path}: row {rows[i]}, column {col!r}: time {t[i]:g} does not increase "
                        f"(previous {t[i - 1]:g}); time must increase strictly")


def path_and_legs(x_mm: np.ndarray, min_mm: float = REVERSAL_MIN_MM):
    """Path travelled (mm) and the leg of each sample, from a position along the travel axis.

    A leg ends at a turning point (an extreme of the position) after which the motion has gone back by at
    least min_mm, so that tracking jitter does not start a leg.  The path is the distance from the start
    of the leg plus the legs before it (not the sum of |dx|, which noise would inflate).
    """
    x = np.asarray(x_mm, dtype=float)
    turns, direction, ext_i = [], 0.0, 0
    for i in range(1, x.size):
        if direction == 0.0:
            if abs(x[i] - x[0]) >= min_mm:
                direction, ext_i = math.copysign(1.0, x[i] - x[0]), i
        elif (x[i] - x[ext_i]) * direction > 0:
            ext_i = i
        elif abs(x[i] - x[ext_i]) >= min_mm:
            turns.append(ext_i)
            direction, ext_i = -direction, i
    leg = np.zeros(x.size, dtype=int)
    travelled = np.abs(x - x[0])
    start, done = 0, 0.0
    for k, ti in enumerate(turns):
        done += abs(x[ti] - x[start])
        leg[ti + 1:] = k + 1
        travelled[ti + 1:] = done + np.abs(x[ti + 1:] - x[ti])
        start = ti
    return travelled, leg


def import_video(ds: Dataset) -> pd.DataFrame:
    """theta(x) per plate from a Tracker-style export (Sec. 3.1): theta is the angle between the plate
    (its hinge to its tip probe) and the intruder's axis; x is the intruder's path travelled."""
    c = ds.columns
    path = ds.files["run"]
    names = [c["time"], *c["intruder"]] + [n for xy in c["plates"].values() for n in xy]
    cols, rows = read_columns(path, names)
    t = cols[c["time"]] * TIME_UNITS[ds.units["time"]]
    _check_time(path, t, rows, c["time"])
    k = LENGTH_UNITS[ds.units["length"]]
    xi, yi = cols[c["intruder"][0]] * k, cols[c["intruder"][1]] * k
    travelled, leg = path_and_legs(xi)
    out = {"time_s": t, "displacement_mm": travelled, "leg": leg}
    thetas = []
    for name, (cx, cy) in c["plates"].items():
        ox, oy = (v * k for v in ds.extra["hinge_offset"][name])
        vx, vy = cols[cx] * k - (xi + ox), cols[cy] * k - (yi + oy)
        th = np.degrees(np.arctan2(np.abs(vy), -ds.penetrating_direction * vx))
        out[f"theta_{name}_deg"] = th
        thetas.append(th)
    out["theta_deg"] = np.mean(thetas, axis=0)
    df = pd.DataFrame(out)
    df.attrs.update(dataset=ds.name, kind=ds.kind, synthetic=ds.synthetic, u_D=ds.u_D, quantity=ds.quantity)
    return df


def _force_run(ds: Dataset, key: str) -> pd.DataFrame:
    c = ds.columns
    path = ds.files[key]
    motion = c.get("position") or c.get("speed")
    cols, rows = read_columns(path, [c["time"], c["force_x"], motion])
    t = cols[c["time"]] * TIME_UNITS[ds.units["time"]]
    _check_time(path, t, rows, c["time"])
    if "position" in c:
        x = cols[motion] * LENGTH_UNITS[ds.units["position"]]
    else:
        v = cols[motion] * SPEED_UNITS[ds.units["speed"]]
        x = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])
    travelled, leg = path_and_legs(x)
    # the direction of motion of each leg (its net displacement), so that the turning sample, where the
    # speed passes through zero, keeps its leg's sign
    moving = np.zeros_like(x)
    for k in np.unique(leg):
        on = leg == k
        idx = np.flatnonzero(on)
        start = x[idx[0] - 1] if idx[0] > 0 else x[idx[0]]
        moving[on] = 1.0 if x[idx[-1]] >= start else -1.0
    fx = cols[c["force_x"]] * FORCE_UNITS[ds.units["force"]] * ds.extra["force_sign"]
    return pd.DataFrame({"time_s": t, "displacement_mm": travelled, "leg": leg, "resistance_N": -fx * moving})


def import_force(ds: Dataset) -> pd.DataFrame:
    """F(x) of the feet alone from an F/T log (Sec. 3.1): the intruder-only run, aligned on the path
    travelled, is subtracted, and the result normalised by F_c, its mean over F_c_window_mm (the fully
    closed position, Sec. 4.2)."""
    run, bar = _force_run(ds, "run"), _force_run(ds, "intruder_only")
    if bar.displacement_mm.iloc[-1] < run.displacement_mm.iloc[-1] - REVERSAL_MIN_MM:
        raise DataError(f"{ds.files['intruder_only']}: the intruder-only run covers "
                        f"{bar.displacement_mm.iloc[-1]:.1f} mm of path, the run {run.displacement_mm.iloc[-1]:.1f} mm: "
                        "it must cover the whole run")
    feet = run.resistance_N.to_numpy() - np.interp(run.displacement_mm, bar.displacement_mm, bar.resistance_N)
    lo, hi = ds.extra["F_c_window_mm"]
    win = (run.displacement_mm >= lo) & (run.displacement_mm <= hi)
    if win.sum() < 2:
        raise DataError(f"{ds.path}: F_c_window_mm [{lo:g}, {hi:g}] holds {int(win.sum())} samples of the run "
                        f"(path 0-{run.displacement_mm.iloc[-1]:.1f} mm); it needs at least two")
    F_c = float(np.mean(feet[win]))
    if not F_c > 0:
        raise DataError(f"{ds.path}: F_c over F_c_window_mm is {F_c:.3g} N; the closed foot's mean force must be > 0 "
                        "(check force_sign and the window)")
    dt = float(np.median(np.diff(run.time_s)))
    df = pd.DataFrame({"time_s": run.time_s, "displacement_mm": run.displacement_mm, "leg": run.leg,
                       "resistance_N": feet, "force_over_Fc": feet / F_c})
    df.attrs.update(dataset=ds.name, kind=ds.kind, synthetic=ds.synthetic, u_D=ds.u_D, quantity=ds.quantity,
                    F_c_N=F_c, sample_rate_Hz=1.0 / dt, stated_sample_rate_Hz=ds.extra["sample_rate_Hz"])
    return df


def import_dataset(ds_or_path) -> pd.DataFrame:
    """Load (if given a path) and import a data set of either kind."""
    ds = ds_or_path if isinstance(ds_or_path, Dataset) else load_dataset(ds_or_path)
    return import_video(ds) if ds.kind == "video-tracking" else import_force(ds)
