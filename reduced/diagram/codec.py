"""The one ``diagram.csv`` codec: how both sides write a diagram and how it is read back.

A ``diagram.csv`` is tidy, one row per trial. Its first columns are :data:`COMMON_COLUMNS`,
the same name and format on both sides: leg length [cm], amplitude A [rad], ξ, the trial
index k in its cell (``trial``), the trial's seed, its signed rolls per cycle and the cell's
P_sr (repeated on each of its rows; NaN when no trial of the cell is valid). A side may add
columns after them: the predicted one the :data:`TRIAL_MEASURES` when it computed them, the
simulated one the trial's health, effort and timing (``validation.store``). Fields are
written by :func:`reduced.run.files.csv_field` (floats by ``repr``, so they read back bit for
bit) and the file atomically (:func:`reduced.run.files.write_atomic`).

Reading (:func:`read_cells`) needs only ``leg_cm, A_rad, xi, P_sr`` (:data:`REQUIRED`); it
also reads the :data:`TRIAL_MEASURES` present and ``valid`` (0/1; a file without it counts
every trial valid), and checks the trial index, named ``trial`` or, in files written before
0.3.0 by ``landscape diagram``, ``replica``. Every column is declared once in
:data:`COLUMN_SPECS` (:mod:`reduced.schema`); a bad field is one error naming the file, the line
and the column.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from pathlib import Path

from reduced.errors import InvalidField
from reduced.run.files import csv_line, write_atomic
from reduced.schema import Flag, Integer, Number, csv_flag, csv_number, read_csv

DIAGRAM_CSV = "diagram.csv"
COMMON_COLUMNS = ("leg_cm", "A_rad", "xi", "trial", "seed", "rolls_per_cycle", "P_sr")
LEGACY_TRIAL = "replica"  # the trial index's column in predicted files before 0.3.0
REQUIRED = ("leg_cm", "A_rad", "xi", "P_sr")
MATCH_DIGITS = 9  # A and ξ of two files are matched after rounding to this many decimals
TRIAL_MEASURES = (  # optional per-trial columns of a diagram.csv
    "time_to_right_s",
    "work_J",
    "work_to_right_J",
    "peak_torque_Nm",
    "work_per_righting_J",
)
_MEASURE_UNITS = ("s", "J", "J", "N·m", "J")
COLUMN_SPECS = {  # the columns a diagram is read from: name → (text parser, spec)
    "leg_cm": (csv_number, Number(ge=0.0, unit="cm")),
    "A_rad": (csv_number, Number(unit="rad")),
    "xi": (csv_number, Number()),
    "trial": (csv_number, Integer(ge=0)),
    LEGACY_TRIAL: (csv_number, Integer(ge=0)),
    "P_sr": (csv_number, Number(ge=0.0, le=1.0, nan=True)),
    "valid": (csv_flag, Flag()),
    **{
        name: (csv_number, Number(unit=unit, nan=True))
        for name, unit in zip(TRIAL_MEASURES, _MEASURE_UNITS, strict=True)
    },
}

Key = tuple[float, float, float]  # (leg [cm], A [rad], ξ), A and ξ rounded to MATCH_DIGITS


def write_diagram_csv(
    path: str | Path, columns: Sequence[str], rows: Iterable[Sequence[object]]
) -> None:
    """Write a diagram's trials atomically: the header ``columns`` (starting with
    :data:`COMMON_COLUMNS`), then one line per row of values in the columns' order.

    Raises:
        InvalidField: ``columns`` do not start with :data:`COMMON_COLUMNS`, or a row has
            another number of values.
    """
    columns = tuple(columns)
    if columns[: len(COMMON_COLUMNS)] != COMMON_COLUMNS:
        raise InvalidField("columns", columns, f"must start with {COMMON_COLUMNS}")
    lines = [csv_line(columns)]
    for row in rows:
        if len(row) != len(columns):
            raise InvalidField("row", row, f"must have {len(columns)} values, one per column")
        lines.append(csv_line(row))
    write_atomic(path, "".join(lines))


def read_cells(path: str | Path) -> tuple[dict[Key, float], dict[str, dict[Key, list[float]]]]:
    """P_sr per cell of a ``diagram.csv`` (or of the ``diagram.csv`` in a directory), and per
    :data:`TRIAL_MEASURES` column present its values per cell, one per trial (NaN for an
    invalid trial); a cell on several rows takes its last row's P_sr.

    Raises:
        InvalidField: The file cannot be read, lacks a :data:`REQUIRED` column, holds a bad
            field (naming the file, the line and the column) or holds no row.
    """
    path = Path(path)
    if path.is_dir():
        path = path / DIAGRAM_CSV
    values: dict[Key, float] = {}
    measures: dict[str, dict[Key, list[float]]] = {}
    for _, row in read_csv(path, COLUMN_SPECS, required=REQUIRED):
        key = (row["leg_cm"], round(row["A_rad"], MATCH_DIGITS), round(row["xi"], MATCH_DIGITS))
        values[key] = row["P_sr"]
        valid = row.get("valid", True)
        for name in TRIAL_MEASURES:
            if name in row:
                trials = measures.setdefault(name, {}).setdefault(key, [])
                trials.append(row[name] if valid else math.nan)
    if not values:
        raise InvalidField("file", str(path), "holds no cell")
    return values, measures
