"""The sweep's files: a resumable journal of finished trials, the tidy diagram, the metadata.

- ``trials.csv`` — the journal. One row per finished trial, appended and flushed to disk
  (``fsync``) the moment the trial ends, in completion order. A rerun reads it and skips the
  trials it holds, keyed by (leg_cm, A_rad, xi, trial, seed). A torn last line (the process
  was killed mid-write) is ignored and overwritten.
- ``diagram.csv`` — the tidy result, rows sorted by (leg_cm, A_rad, xi, trial), with the
  cell's P_sr repeated on each of its rows (reduced.protocol.p_sr over the cell's valid
  trials; NaN when none is valid). Written to a temporary file, then renamed.
- ``meta.json`` — robot description hashes, package versions, protocol and settings.

Floats are written with ``repr`` so that they read back bit for bit.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from collections.abc import Iterable
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any

from reduced.errors import InvalidValue
from reduced.protocol import p_sr

JOURNAL = "trials.csv"
DIAGRAM = "diagram.csv"
META = "meta.json"


@dataclass
class TrialRow:
    """One finished trial, as stored (angles [rad], times [s], displacements [body lengths])."""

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

    def key(self) -> tuple[float, float, float, int, int]:
        """The identity of the trial in the sweep (rounded like reduced.protocol.trial_seed)."""
        return trial_key(self.leg_cm, self.A_rad, self.xi, self.trial, self.seed)


def trial_key(leg_cm: float, A: float, xi: float, trial: int, seed: int) -> tuple:
    """Key of a trial: leg to 1 µm, angle and ξ to 1e-9, trial index and seed."""
    return (round(leg_cm, 4), round(A, 9), round(xi, 9), int(trial), int(seed))


COLUMNS = [f.name for f in fields(TrialRow)]
DIAGRAM_COLUMNS = [*COLUMNS[:6], "P_sr", *COLUMNS[6:]]
_TYPES = {f.name: f.type for f in fields(TrialRow)}


def _format(value: object) -> str:
    if isinstance(value, bool):
        return "1" if value else "0"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _parse(name: str, text: str) -> object:
    kind = _TYPES[name]
    if kind == "bool":
        return text == "1"
    if kind == "int":
        return int(text)
    if kind == "float":
        return float(text)
    return text


def read_rows(path: Path) -> list[TrialRow]:
    """Rows of a journal; a torn last line is dropped. Missing file = no rows."""
    if not path.exists():
        return []
    text = path.read_text()
    if text and not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]
    reader = csv.DictReader(io.StringIO(text))
    if reader.fieldnames is not None and reader.fieldnames != COLUMNS:
        raise InvalidValue(str(path), reader.fieldnames, f"journal columns must be {COLUMNS}")
    return [TrialRow(**{k: _parse(k, v) for k, v in row.items()}) for row in reader]


class Journal:
    """Append-only, crash-safe journal of finished trials (see the module docstring)."""

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        self.rows = read_rows(self.path)
        self.done = {row.key() for row in self.rows}
        good = "".join(",".join(_format(v) for v in asdict(r).values()) + "\n" for r in self.rows)
        # rewrite when the file was torn, so the next append starts on a fresh line
        if not self.path.exists() or self.path.read_text() != ",".join(COLUMNS) + "\n" + good:
            self.path.write_text(",".join(COLUMNS) + "\n" + good)

    def append(self, row: TrialRow) -> None:
        """Store one finished trial now (flushed and fsynced)."""
        with open(self.path, "a") as fh:
            fh.write(",".join(_format(v) for v in asdict(row).values()) + "\n")
            fh.flush()
            os.fsync(fh.fileno())
        self.rows.append(row)
        self.done.add(row.key())


def cell_p_sr(rows: Iterable[TrialRow]) -> float:
    """P_sr of one cell from its valid trials (reduced.protocol.p_sr); NaN if none is valid."""
    return p_sr([r.rolls_per_cycle for r in rows if r.valid])


def write_diagram(path: Path, rows: list[TrialRow]) -> None:
    """Write the tidy diagram (sorted, P_sr per cell repeated) atomically."""
    rows = sorted(rows, key=lambda r: (r.leg_cm, r.A_rad, r.xi, r.trial))
    cells: dict[tuple, list[TrialRow]] = {}
    for row in rows:
        cells.setdefault(row.key()[:3], []).append(row)
    values = {key: cell_p_sr(members) for key, members in cells.items()}
    out = io.StringIO()
    out.write(",".join(DIAGRAM_COLUMNS) + "\n")
    for row in rows:
        data = asdict(row)
        data["P_sr"] = values[row.key()[:3]]
        out.write(",".join(_format(data[c]) for c in DIAGRAM_COLUMNS) + "\n")
    write_atomic(path, out.getvalue())


def write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file and a rename."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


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


def json_safe(value: object) -> object:
    """``value`` with non-finite floats replaced by ``None`` (strict JSON)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_safe(v) for v in value]
    return value
