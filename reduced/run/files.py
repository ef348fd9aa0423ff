"""How every run writes its files: whole files atomically, CSV fields that read back exactly.

- :func:`write_atomic` writes a whole file through a synced temporary file beside it and a
  rename, so a reader (or a run killed mid-write) sees the old file or the new one, never
  half of one. Every result file of a run (``diagram.csv``, ``meta.json``, a margin map, a
  journal rewritten after a torn line) goes through it.
- :func:`json_safe` turns results into strict JSON data (NaN and ±inf → ``null``), and
  :func:`write_json` writes them as an indented JSON file, atomically (``meta.json``, a study's
  JSON, ``agreement.json``, …); the command lines print results through the same conversion
  (:mod:`reduced.cli.emit`).
- :func:`csv_field` is the one format of a CSV field: floats by ``repr`` (they read back bit
  for bit, NaN as ``nan``), booleans as ``1``/``0``, integers and text as they are; NumPy
  scalars like their Python kind. :func:`csv_line` is one quoted, newline-terminated line of
  them (the diagram codec and the journals write with it).
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from collections.abc import Iterable, Mapping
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


def json_safe(value: object) -> object:
    """``value`` as strict JSON data: non-finite floats → ``None``, NumPy scalars and arrays
    → Python numbers and lists, tuples → lists, mappings' keys → strings."""
    if isinstance(value, np.ndarray):
        return json_safe(value.tolist())
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, Mapping):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_safe(v) for v in value]
    return value


def write_json(path: str | Path, data: object) -> None:
    """Write ``data`` (:func:`json_safe`) as indented JSON to ``path``, atomically."""
    write_atomic(path, json.dumps(json_safe(data), indent=2, allow_nan=False) + "\n")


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
