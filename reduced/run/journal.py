"""The one journal of a resumable run: each finished record on disk the moment it arrives.

A journal is a CSV file with a header, its columns those of a :class:`Layout`, one line per
record (a nested value is one JSON-encoded column). Every resumable run keeps one — the
sweep's ``trials.csv`` (``validation.store``), a margin map's ``robustness_<axis>.journal``
(``validation.margin_map``) — and a rerun skips what it holds.

- **Appending.** :meth:`Journal.append` writes one line (:func:`reduced.run.files.csv_line`),
  flushes and fsyncs it before it returns, so a kill loses at most the record being written.
- **Reading.** Every line is parsed and checked against the layout's columns (their
  :mod:`reduced.schema` specs). A bad last line is a write torn by a kill: it is dropped. A bad
  line elsewhere is corruption, not a torn write: refused with one error naming the file and
  the line (``trials.csv:7``). A header that is neither the layout's nor one of its
  ``legacy`` headers (older versions' columns; the missing ones take the record's defaults)
  is refused.
- **Keys.** Each record has a key (:attr:`Layout.key`); a record *settles* its key unless
  :attr:`Layout.settles` says otherwise (a trial that failed to run does not). Of a key, the
  first settling record is kept; a record that does not settle gives way to a later one of
  its key, which moves to the end. :meth:`Journal.append` refuses a settled key, so a record
  is stored once.
- **Rewriting.** Opening a journal that is torn, has a legacy header or holds a key twice (a
  journal of an older version written by two runs at once) rewrites it atomically
  (:func:`reduced.run.files.write_atomic`) with the full header and each key once, before
  anything is appended: the next append starts a fresh line.
"""

from __future__ import annotations

import csv
import os
from collections.abc import Callable, Hashable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Generic, TypeVar

from reduced.errors import InvalidField
from reduced.run.files import csv_line, write_atomic
from reduced.schema import Spec, csv_fields

R = TypeVar("R")


def _always(record: object) -> bool:
    return True


@dataclass(frozen=True)
class Layout(Generic[R]):
    """What a journal holds and how its records are keyed.

    Attributes:
        columns: The columns in file order: name → (text parser, :class:`reduced.schema.Spec`).
        encode: A record's values by column name (any :func:`~reduced.run.files.csv_field`).
        decode: The record of a line's checked values (only the columns of its header).
        key: A record's key.
        settles: Whether a record settles its key (default: every record does).
        legacy: Headers of older versions that still read (subsets of the columns).
    """

    columns: Mapping[str, tuple[Callable[[str], Any], Spec]]
    encode: Callable[[R], Mapping[str, object]]
    decode: Callable[[dict[str, Any]], R]
    key: Callable[[R], Hashable]
    settles: Callable[[R], bool] = _always
    legacy: tuple[tuple[str, ...], ...] = ()

    @property
    def header(self) -> tuple[str, ...]:
        """The columns' names, in file order."""
        return tuple(self.columns)

    def line(self, record: R) -> str:
        """The journal line of a record."""
        values = self.encode(record)
        return csv_line(values[name] for name in self.columns)


def _lines(path: Path) -> list[str]:
    """The file's lines, each with its newline but a torn last one."""
    parts = path.read_text(encoding="utf-8").split("\n")
    return [p + "\n" for p in parts[:-1]] + ([parts[-1]] if parts[-1] else [])


def _record(layout: Layout[R], header: Sequence[str], text: str, source: str) -> R:
    """The record of one line (an InvalidField naming ``source`` if it is bad)."""
    if not text.endswith("\n"):
        raise InvalidField("line", text, "has no end of line", source=source)
    fields = next(csv.reader([text]), [])
    if len(fields) != len(header):
        raise InvalidField("line", text.strip(), f"has {len(fields)} fields, not {len(header)}",
                           source=source)  # fmt: skip
    present = {name: layout.columns[name] for name in header}
    return layout.decode(csv_fields(present, dict(zip(header, fields, strict=True)), source=source))


def read_journal(path: str | Path, layout: Layout[R]) -> dict[Hashable, R]:
    """The records of a journal by key, in the order they are kept (see the module
    docstring); empty when the file does not exist.

    Raises:
        InvalidField: The header is not the layout's (nor a legacy one), or a line before the
            last is bad (naming ``file:line``).
    """
    path = Path(path)
    if not path.exists():
        return {}
    lines = _lines(path)
    if not lines:
        return {}
    header = tuple(next(csv.reader(lines[:1]), []))
    if header != layout.header and header not in layout.legacy:
        raise InvalidField("header", list(header), f"must be {list(layout.header)}",
                           source=str(path))  # fmt: skip
    records: dict[Hashable, R] = {}
    for number, text in enumerate(lines[1:], start=2):
        try:
            record = _record(layout, header, text, f"{path}:{number}")
        except InvalidField:
            if number == len(lines):  # torn by a kill mid-write
                break
            raise
        key = layout.key(record)
        held = records.get(key)
        if held is None or not layout.settles(held):
            records.pop(key, None)
            records[key] = record
    return records


class Journal(Generic[R]):
    """An append-only, crash-safe journal of records (see the module docstring).

    Attributes:
        path: The journal file.
        layout: Its columns and keys.
        done: The settled keys (a rerun skips their work).
    """

    def __init__(self, path: str | Path, layout: Layout[R]) -> None:
        self.path = Path(path)
        self.layout = layout
        self._records = read_journal(self.path, layout)
        self.done = {key for key, r in self._records.items() if layout.settles(r)}
        text = csv_line(layout.header) + "".join(layout.line(r) for r in self._records.values())
        # rewrite when missing, torn, of a legacy header or superseded: appends start clean
        if not self.path.exists() or self.path.read_text(encoding="utf-8") != text:
            write_atomic(self.path, text)

    @property
    def rows(self) -> list[R]:
        """The stored records, one per key, in the order they are kept."""
        return list(self._records.values())

    def append(self, record: R) -> bool:
        """Store one record now (flushed and fsynced); False if its key is already settled."""
        key = self.layout.key(record)
        if key in self.done:
            return False
        with open(self.path, "a", encoding="utf-8", newline="") as fh:
            fh.write(self.layout.line(record))
            fh.flush()
            os.fsync(fh.fileno())
        self._records.pop(key, None)
        self._records[key] = record
        if self.layout.settles(record):
            self.done.add(key)
        return True
