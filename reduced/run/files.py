"""How every run writes its files: whole files atomically, CSV fields that read back exactly.

- :func:`write_atomic` writes a whole file through a synced temporary file beside it and a
  rename, so a reader (or a run killed mid-write) sees the old file or the new one, never
  half of one. Every result file of a run (``diagram.csv``, ``meta.json``, a margin map, a
  journal rewritten after a torn line) goes through it.
- :func:`csv_field` is the one format of a CSV field: floats by ``repr`` (they read back bit
  for bit, NaN as ``nan``), booleans as ``1``/``0``, integers and text as they are; NumPy
  scalars like their Python kind. :func:`csv_line` is one quoted, newline-terminated line of
  them (the diagram codec and the journals write with it).
"""

from __future__ import annotations

import csv
import io
import os
from collections.abc import Iterable
from pathlib import Path

import numpy as np


def write_atomic(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` through a synced temporary file and a rename."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w", encoding="utf-8", newline="") as fh:
        fh.write(text)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def csv_field(value: object) -> str:
    """One CSV field's text: floats by ``repr``, booleans ``1``/``0``, the rest by ``str``."""
    if isinstance(value, bool | np.bool_):
        return "1" if value else "0"
    if isinstance(value, float | np.floating):
        return repr(float(value))
    if isinstance(value, np.integer):
        return str(int(value))
    return str(value)


def csv_line(values: Iterable[object]) -> str:
    """One CSV line of ``values`` (:func:`csv_field`, quoted where needed, ending in ``\\n``)."""
    out = io.StringIO()
    csv.writer(out, lineterminator="\n").writerow([csv_field(v) for v in values])
    return out.getvalue()
