"""The sweep's files: a resumable journal of finished trials, the tidy diagram, the metadata.

- ``trials.csv`` — the journal. One row per finished trial, appended as one line and flushed
  to disk (``fsync``) the moment the trial ends, in completion order. A rerun reads it and
  skips the trials it holds, keyed by (leg_cm, A_rad, xi, trial, seed). Every line is checked
  on reading (field count, types): a bad last line is a write torn by a kill and is dropped,
  and the file is rewritten without it (temporary file + rename) before anything is appended;
  a bad line elsewhere is refused. A key is appended at most once per run, one run at a time
  holds the folder (reduced.run.lock), and on reading the first complete row of a key wins (a
  journal of an older version, written by two runs at once, may hold a trial twice; the
  rewrite leaves each trial once), so no trial is ever counted twice.
- A trial the engine could not run (its function raised, or its worker died on every retry)
  is stored as *failed-to-run*: ``health = failed-to-run``, ``valid = 0``, ``error`` = the
  one-line error, measures NaN and ``steps = 0``. It is not counted in P_sr (which uses the
  valid trials) and a rerun runs it again (its new row replaces the failed one, and moves to
  the end).
- The effort columns (:data:`MEASURES`: time to right [s], work [J], work to right [J], peak
  torque [N·m], work per righting [J]; validation.effort) came after 0.1.0's: a journal
  without them (its header is :data:`LEGACY_COLUMNS`) still reads, its rows' measures NaN,
  and is rewritten with the full header when a sweep resumes into it.
- ``diagram.csv`` — the tidy result, rows sorted by (leg_cm, A_rad, xi, trial), with the
  cell's P_sr repeated on each of its rows (reduced.protocol.p_sr over the cell's valid
  trials; NaN when none is valid). Written to a temporary file, then renamed. Its measure
  columns give :class:`reduced.diagram.table.Diagram` the cells' medians (:func:`cell_medians`).
- ``meta.json`` — robot description hashes, package versions, protocol and settings.

Floats are written with ``repr`` so that they read back bit for bit.
"""

from __future__ import annotations

import csv
import json
import math
import os
from collections.abc import Iterable
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any

from reduced.cli.runner import json_safe as json_safe  # re-exported: validation reads it here
from reduced.diagram.codec import TRIAL_MEASURES, write_diagram_csv
from reduced.diagram.table import cell_median
from reduced.errors import InvalidValue
from reduced.protocol import p_sr
from reduced.run.files import csv_line, write_atomic

JOURNAL = "trials.csv"
DIAGRAM = "diagram.csv"
META = "meta.json"
FAILED = "failed-to-run"  # health of a trial the engine could not run


@dataclass
class TrialRow:
    """One finished trial, as stored (angles [rad], times [s], displacements [body lengths],
    work [J], torque [N·m]); the measures are those of :class:`validation.state.Trial`."""

    leg_cm: float
    A_rad: float
    xi: float
    trial: int
    seed: int
    rolls_per_cycle: float
    rightings: int
    valid: bool
    health: str
    lateral_bl_per_cycle: float
    displacement_bl_per_cycle: float
    tracking_error_rad: float
    settle_s: float
    steps: int
    wall_s: float
    error: str = ""
    time_to_right_s: float = math.nan
    work_J: float = math.nan  # noqa: N815
    work_to_right_J: float = math.nan  # noqa: N815
    peak_torque_Nm: float = math.nan  # noqa: N815
    work_per_righting_J: float = math.nan  # noqa: N815

    def __eq__(self, other: object) -> bool:
        """Field by field, NaN equal to NaN (a measure undefined in both rows)."""
        if not isinstance(other, TrialRow):
            return NotImplemented
        return all(_same(getattr(self, f.name), getattr(other, f.name)) for f in fields(TrialRow))

    @property
    def failed(self) -> bool:
        """True when the engine could not run the trial (see the module docstring)."""
        return self.health == FAILED

    def key(self) -> tuple[float, float, float, int, int]:
        """The identity of the trial in the sweep (rounded like reduced.protocol.trial_seed)."""
        return trial_key(self.leg_cm, self.A_rad, self.xi, self.trial, self.seed)


def _same(a: object, b: object) -> bool:
    """``a == b``, or both are NaN."""
    both_nan = isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b)
    return a == b or both_nan


def trial_key(leg_cm: float, A: float, xi: float, trial: int, seed: int) -> tuple:
    """Key of a trial: leg to 1 µm, angle and ξ to 1e-9, trial index and seed."""
    return (round(leg_cm, 4), round(A, 9), round(xi, 9), int(trial), int(seed))


COLUMNS = [f.name for f in fields(TrialRow)]
MEASURES = TRIAL_MEASURES  # the rows' last fields
LEGACY_COLUMNS = COLUMNS[: -len(MEASURES)]  # a journal written before the measures
DIAGRAM_COLUMNS = [*COLUMNS[:6], "P_sr", *COLUMNS[6:]]
_TYPES = {f.name: f.type for f in fields(TrialRow)}


def _parse(name: str, text: str) -> object:
    kind = _TYPES[name]
    if kind == "bool":
        if text not in ("0", "1"):
            raise ValueError(f"{name} = {text!r} is not 0 or 1")
        return text == "1"
    if kind == "int":
        return int(text)
    if kind == "float":
        return float(text)
    return text


def _line(data: dict[str, object], columns: list[str] = COLUMNS) -> str:
    """One CSV line of a row's values (reduced.run.files.csv_line)."""
    return csv_line(data[c] for c in columns)


def _row(fields_: list[str], columns: list[str] = COLUMNS) -> TrialRow:
    if len(fields_) != len(columns):
        raise ValueError(f"{len(fields_)} fields, expected {len(columns)}")
    return TrialRow(**{k: _parse(k, v) for k, v in zip(columns, fields_, strict=True)})


def read_rows(path: Path) -> list[TrialRow]:
    """Rows of a journal, one per key: its first complete row, else its last failed-to-run row.

    A bad last line is dropped (see the module docstring); a journal with the
    :data:`LEGACY_COLUMNS` reads with the measures NaN.
    """
    if not path.exists():
        return []
    parts = path.read_text().split("\n")
    lines = [p + "\n" for p in parts[:-1]] + ([parts[-1]] if parts[-1] else [])
    if not lines:
        return []
    header = next(csv.reader(lines[:1]))
    if header not in (COLUMNS, LEGACY_COLUMNS):
        raise InvalidValue(str(path), header, f"journal columns must be {COLUMNS}")
    rows: dict[tuple, TrialRow] = {}
    for number, text in enumerate(lines[1:], start=2):
        try:
            if not text.endswith("\n"):
                raise ValueError("no end of line")
            row = _row(next(csv.reader([text])), header)
        except (ValueError, TypeError, StopIteration) as err:
            if number == len(lines):
                break
            raise InvalidValue(
                f"{path}:{number}", text.strip(), f"is not a trial row ({err})"
            ) from err
        held = rows.get(row.key())
        if held is None or held.failed:
            rows.pop(row.key(), None)
            rows[row.key()] = row
    return list(rows.values())


class Journal:
    """Append-only, crash-safe journal of finished trials (see the module docstring)."""

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        self._rows = {row.key(): row for row in read_rows(self.path)}
        self.done = {key for key, row in self._rows.items() if not row.failed}
        text = _header() + "".join(_line(asdict(r)) for r in self.rows)
        # rewrite when torn or superseded, so the next append starts a fresh, unique line
        if not self.path.exists() or self.path.read_text() != text:
            write_atomic(self.path, text)

    @property
    def rows(self) -> list[TrialRow]:
        """The stored rows, one per trial, in the order they were stored."""
        return list(self._rows.values())

    def append(self, row: TrialRow) -> bool:
        """Store one finished trial now (flushed and fsynced); False if it is already stored."""
        if row.key() in self.done:
            return False
        with open(self.path, "a") as fh:
            fh.write(_line(asdict(row)))
            fh.flush()
            os.fsync(fh.fileno())
        self._rows.pop(row.key(), None)
        self._rows[row.key()] = row
        if not row.failed:
            self.done.add(row.key())
        return True


def _header(columns: list[str] = COLUMNS) -> str:
    """The header line of a journal (or of the diagram, with its columns)."""
    return ",".join(columns) + "\n"


def cell_p_sr(rows: Iterable[TrialRow]) -> float:
    """P_sr of one cell from its valid trials (reduced.protocol.p_sr); NaN if none is valid."""
    return p_sr([r.rolls_per_cycle for r in rows if r.valid])


def cell_medians(rows: Iterable[TrialRow]) -> dict[str, float]:
    """The cell's median of each measure, ``{median_<measure>: value}``, over its valid trials
    where the measure is defined (reduced.diagram.table.cell_median): for the time and work to
    right and the work per righting that is over the valid trials that righted; NaN when no
    trial has a value."""
    valid = [r for r in rows if r.valid]
    return {f"median_{name}": cell_median([getattr(r, name) for r in valid]) for name in MEASURES}


def write_diagram(path: Path, rows: list[TrialRow]) -> None:
    """Write the tidy diagram (sorted, P_sr per cell repeated) atomically, through the one
    codec (:func:`reduced.diagram.codec.write_diagram_csv`)."""
    rows = sorted(rows, key=lambda r: (r.leg_cm, r.A_rad, r.xi, r.trial))
    cells: dict[tuple, list[TrialRow]] = {}
    for row in rows:
        cells.setdefault(row.key()[:3], []).append(row)
    values = {key: cell_p_sr(members) for key, members in cells.items()}
    table = ({**asdict(row), "P_sr": values[row.key()[:3]]} for row in rows)
    write_diagram_csv(path, DIAGRAM_COLUMNS, ([data[c] for c in DIAGRAM_COLUMNS] for data in table))


def check_meta(path: Path, fingerprint: dict[str, Any]) -> None:
    """Refuse to resume into a directory whose sweep used other settings."""
    if not path.exists():
        return
    try:
        old = json.loads(path.read_text()).get("fingerprint")
    except json.JSONDecodeError as err:
        raise InvalidValue(str(path), "<file>", "is not valid JSON") from err
    if old is not None and json.dumps(old, sort_keys=True) != json.dumps(
        fingerprint, sort_keys=True
    ):
        changed = sorted(k for k in fingerprint if old.get(k) != fingerprint[k])
        raise InvalidValue(
            "--out", str(path.parent), f"holds a sweep with other settings ({', '.join(changed)})"
        )
