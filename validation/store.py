"""The sweep's files: a resumable journal of finished trials, the tidy diagram, the metadata.

- ``trials.csv`` — the journal (:mod:`reduced.run.journal`, layout :data:`TRIALS`). One row
  per finished trial, appended as one line and flushed to disk (``fsync``) the moment the
  trial ends, in completion order. A rerun reads it and skips the trials it holds, keyed by
  (leg_cm, A_rad, xi, trial, seed). Every line is checked on reading (field count, each
  column's declared spec, the shared ones the diagram's): a bad last line is a write torn
  by a kill and is dropped, and the file is rewritten without it (temporary file + rename)
  before anything is appended; a bad line elsewhere is refused. A key is appended at most
  once per run, one run at a time holds the folder (reduced.run.lock), and on reading the
  first complete row of a key wins (a journal of an older version, written by two runs at
  once, may hold a trial twice; the rewrite leaves each trial once), so no trial is ever
  counted twice.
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
  trials; NaN when none is valid), written by the one codec (reduced.diagram.codec,
  atomically). Its measure columns give :class:`reduced.diagram.table.Diagram` the cells'
  medians (:func:`cell_medians`).
- ``meta.json`` — robot description hashes, package versions, protocol and settings.

Floats are written with ``repr`` so that they read back bit for bit.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import asdict, dataclass, fields
from pathlib import Path

from reduced.diagram.codec import COLUMN_SPECS, TRIAL_MEASURES, write_diagram_csv
from reduced.diagram.table import cell_median
from reduced.protocol import p_sr
from reduced.run import journal
from reduced.run.journal import Layout, read_journal
from reduced.schema import Integer, Number, Text, csv_number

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
_SHARED = ("leg_cm", "A_rad", "xi", "trial", "valid", *MEASURES)  # declared by the diagram
_SPECS = {  # the journal's columns: name → (text parser, spec), the shared ones the diagram's
    **{name: COLUMN_SPECS[name] for name in _SHARED},
    "seed": (int, Integer(ge=0)),
    "rolls_per_cycle": (csv_number, Number(nan=True)),
    "rightings": (int, Integer()),
    "health": (str, Text(nonempty=True)),
    "lateral_bl_per_cycle": (csv_number, Number(nan=True)),
    "displacement_bl_per_cycle": (csv_number, Number(nan=True)),
    "tracking_error_rad": (csv_number, Number(nan=True, unit="rad")),
    "settle_s": (csv_number, Number(ge=0.0, nan=True, unit="s")),
    "steps": (int, Integer(ge=0)),
    "wall_s": (csv_number, Number(ge=0.0, nan=True, unit="s")),
    "error": (str, Text()),
}
TRIALS = Layout(  # trials.csv (see the module docstring)
    columns={name: _SPECS[name] for name in COLUMNS},
    encode=asdict,
    decode=lambda values: TrialRow(**values),
    key=TrialRow.key,
    settles=lambda row: not row.failed,
    legacy=(tuple(LEGACY_COLUMNS),),
)


def read_rows(path: Path) -> list[TrialRow]:
    """Rows of a journal, one per key: its first complete row, else its last failed-to-run row.

    A bad last line is dropped (see the module docstring); a journal with the
    :data:`LEGACY_COLUMNS` reads with the measures NaN.
    """
    return list(read_journal(path, TRIALS).values())


class Journal(journal.Journal[TrialRow]):
    """The sweep's append-only, crash-safe journal of finished trials, ``trials.csv``
    (:class:`reduced.run.journal.Journal` of the :data:`TRIALS` layout)."""

    def __init__(self, path: Path) -> None:
        super().__init__(path, TRIALS)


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
