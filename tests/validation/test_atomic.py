"""records.atomic.write_folder: an archive folder is written whole or not at all (the DEM reference set's and
the whole burrower's archive_one both write through it)."""
from __future__ import annotations

import pytest

from validation.records.atomic import json_bytes, write_folder, write_json


def test_a_folder_is_replaced_whole_and_no_temporary_is_left(tmp_path):
    dest = tmp_path / "runs" / "case" / "15485863"
    write_folder(dest, {"table.csv.gz": b"old", "extra.txt": b"gone next time"})
    write_folder(dest, {"table.csv.gz": b"new", "run.json": json_bytes({"x": float("nan")})})
    assert sorted(p.name for p in dest.iterdir()) == ["run.json", "table.csv.gz"]
    assert (dest / "table.csv.gz").read_bytes() == b"new" and (dest / "run.json").read_text() == '{\n "x": null\n}\n'
    assert sorted(p.name for p in dest.parent.iterdir()) == ["15485863"]          # no .tmp- or .old- folder
    write_json(tmp_path / "same.json", {"a": [1, 2.5]})
    assert (tmp_path / "same.json").read_bytes() == json_bytes({"a": [1, 2.5]})


def test_a_failed_write_leaves_the_old_folder_as_it_was(tmp_path):
    dest = tmp_path / "runs" / "15485863"
    write_folder(dest, {"run.json": b"{}\n"})
    with pytest.raises(TypeError):
        write_folder(dest, {"table.csv.gz": b"new", "run.json": "not bytes"})
    assert sorted(p.name for p in dest.iterdir()) == ["run.json"] and (dest / "run.json").read_bytes() == b"{}\n"
    assert sorted(p.name for p in dest.parent.iterdir()) == ["15485863"]
