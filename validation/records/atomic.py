"""Every byte the suite persists is written here: whole or not at all (a temporary file beside the target,
then one rename), and JSON strict (NaN and infinities as null, numpy scalars as numbers)."""
from __future__ import annotations

import gzip
import json
import math
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np


def json_safe(obj):
    """obj with NaN and infinities as null (the summaries and the archive are strict JSON), numpy scalars as
    numbers, tuples as lists and keys as strings."""
    if isinstance(obj, dict):
        return {str(k): json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return float(obj) if math.isfinite(obj) else None
    return obj


def write_bytes(path: Path, data: bytes) -> Path:
    """path with data, written whole or not at all (a reader never sees half a file)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        tmp.write_bytes(data)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def write_text(path: Path, text: str) -> Path:
    return write_bytes(path, text.encode())


def dumps(obj, indent: int | None = 1) -> str:
    """Strict JSON of obj (json_safe first; a NaN that slipped through is refused, never written)."""
    return json.dumps(json_safe(obj), indent=indent, allow_nan=False)


def json_bytes(obj, indent: int | None = 1) -> bytes:
    """The bytes write_json writes: strict JSON of obj and a newline."""
    return (dumps(obj, indent) + "\n").encode()


def write_json(path: Path, obj, indent: int | None = 1) -> Path:
    return write_bytes(path, json_bytes(obj, indent))


def write_gzip(path: Path, data: bytes) -> Path:
    """gzip of data with no name and mtime 0 in its header, so the same data gives the same bytes."""
    return write_bytes(path, gzip.compress(data, mtime=0))


def write_folder(dest: Path, files: dict[str, bytes]) -> Path:
    """dest as a folder of these files (name: bytes), whole or not at all: written into a temporary folder beside
    it, the old folder (if any) moved aside and removed, then one rename; on any error the temporary folder is
    removed and the error raised."""
    dest = Path(dest)
    dest.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".tmp-{dest.name}-", dir=dest.parent))
    try:
        for name, data in files.items():
            write_bytes(tmp / name, data)
        if dest.exists():
            old = Path(tempfile.mkdtemp(prefix=".old-", dir=dest.parent))
            os.replace(dest, old / "entry")
            shutil.rmtree(old, ignore_errors=True)
        os.replace(tmp, dest)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return dest
