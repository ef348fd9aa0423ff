"""The one atomic writer and the one CSV field format."""

from __future__ import annotations

import csv
import math
import os
from pathlib import Path

import numpy as np
import pytest

from reduced.run import files
from reduced.run.files import csv_field, csv_line, write_atomic


@pytest.mark.parametrize(
    ("value", "text"),
    [
        (0.1 + 0.2, "0.30000000000000004"),
        (np.float64(math.pi), repr(math.pi)),
        (math.nan, "nan"),
        (True, "1"),
        (np.bool_(False), "0"),
        (np.uint64(2**64 - 1), "18446744073709551615"),
        (-3, "-3"),
        ("ok", "ok"),
    ],
)
def test_fields_are_exact_text(value: object, text: str) -> None:
    """Floats by repr (NumPy's too), booleans 1/0, integers without a float detour."""
    assert csv_field(value) == text


def test_a_line_quotes_what_needs_it_and_reads_back() -> None:
    """A field with commas, quotes or a float reads back as written, on one line."""
    values = ['KilledWorker: "a", b', 0.1, 7]
    line = csv_line(values)
    assert line.endswith("\n") and line.count("\n") == 1
    assert next(csv.reader([line])) == [values[0], "0.1", "7"]


def test_write_replaces_the_file_through_a_synced_temporary(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The text is synced to a temporary file before the rename that replaces the old file:
    at the rename the temporary file holds the whole text and the old file is untouched."""
    path = tmp_path / "meta.json"
    path.write_text("old")
    seen, synced = [], []
    fsync, rename = os.fsync, os.replace
    monkeypatch.setattr(files.os, "fsync", lambda fd: synced.append(fd) or fsync(fd))

    def replace(src: str, dst: str) -> None:
        seen.append((Path(src).read_text(), Path(dst).read_text(), len(synced)))
        rename(src, dst)

    monkeypatch.setattr(files.os, "replace", replace)
    write_atomic(path, "new text\n")
    assert seen == [("new text\n", "old", 1)]
    assert path.read_text() == "new text\n"
    assert [p.name for p in tmp_path.iterdir()] == ["meta.json"]
