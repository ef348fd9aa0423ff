"""The files: JSON, TOML and CSV read and checked against their schema, one error each.

Every way a file can be unreadable — missing, a directory, not UTF-8 text, not JSON/TOML, a
row whose field does not parse or check — is the same one-line
:class:`~reduced.errors.InvalidField` naming the file (and, in a CSV, the line and column).
"""

from __future__ import annotations

import csv
import json
import math
import tomllib
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

from reduced.errors import InvalidField
from reduced.schema.specs import At, Spec


def with_source(err: InvalidField, source: str | Path) -> InvalidField:
    """``err`` again (same class and field), naming the file it came from."""
    return type(err)(err.field, err.value, err.reason, source=str(source))


def read_text(path: str | Path, error: type[InvalidField] = InvalidField) -> str:
    """A file's text; a missing or unreadable file, a directory or bytes that are not UTF-8
    are one :class:`~reduced.errors.InvalidField` naming the file."""
    path = Path(path)
    try:
        return path.read_text(encoding="utf-8")
    except IsADirectoryError as err:
        raise error("file", str(path), "is a directory, not a file") from err
    except OSError as err:
        raise error("file", str(path), f"cannot be read ({err.strerror or err})") from err
    except UnicodeDecodeError as err:
        raise error("file", str(path), f"is not text (UTF-8; byte {err.start})") from err


def read_json(
    path: str | Path, spec: Spec | None = None, error: type[InvalidField] = InvalidField
) -> Any:
    """A JSON file, checked against ``spec`` when given (errors name the file)."""
    return _read(path, spec, error, json.loads, json.JSONDecodeError, _json_reason)


def read_toml(
    path: str | Path, spec: Spec | None = None, error: type[InvalidField] = InvalidField
) -> Any:
    """A TOML file, checked against ``spec`` when given (errors name the file)."""
    return _read(path, spec, error, tomllib.loads, tomllib.TOMLDecodeError, _toml_reason)


def _json_reason(err: json.JSONDecodeError) -> str:
    return f"is not JSON ({err.msg}, line {err.lineno})"


def _toml_reason(err: tomllib.TOMLDecodeError) -> str:
    return f"not valid TOML ({err})"


def _read(
    path: str | Path,
    spec: Spec | None,
    error: type[InvalidField],
    parse: Callable[[str], Any],
    fault: type[Exception],
    reason: Callable[[Any], str],
) -> Any:
    """A file's text parsed by ``parse`` (a ``fault`` is one error saying ``reason(fault)``)
    and checked against ``spec`` when given."""
    try:
        data = parse(read_text(path, error))
    except fault as err:
        raise error("file", str(path), reason(err)) from err
    return data if spec is None else spec.check(data, At(str(path), "", error))


def csv_number(text: str) -> float:
    """A CSV field as a float: empty and ``nan`` are NaN (``ValueError`` for anything else)."""
    return math.nan if text in ("", "nan") else float(text)


def csv_flag(text: str) -> bool:
    """A CSV ``0``/``1`` field as a bool (``ValueError`` for anything else)."""
    if text not in ("0", "1"):
        raise ValueError(text)
    return text == "1"


_KINDS = {csv_number: "a number", csv_flag: "0 or 1", int: "an integer", json.loads: "JSON"}


def csv_fields(
    columns: Mapping[str, tuple[Callable[[str], Any], Spec]],
    row: Mapping[str, str],
    *,
    source: str,
    prefix: str = "",
    error: type[InvalidField] = InvalidField,
) -> dict[str, Any]:
    """The ``columns`` (name → (text parser, :class:`Spec`)) of one CSV row (name → text),
    parsed and checked. A field that does not parse or check is one error naming ``source``
    and the field as ``prefix + name`` (e.g. ``line 7 P_sr``)."""
    values = {}
    for name, (parse, spec) in columns.items():
        at = At(source, f"{prefix}{name}", error)
        raw = row.get(name)
        try:
            parsed = parse(raw)
        except (TypeError, ValueError):
            raise at.fail(raw, f"is not {_KINDS.get(parse, 'valid')}") from None
        values[name] = spec.check(parsed, at)
    return values


def read_csv(
    path: str | Path,
    columns: Mapping[str, tuple[Callable[[str], Any], Spec]],
    *,
    required: Sequence[str] = (),
    error: type[InvalidField] = InvalidField,
) -> Iterator[tuple[int, dict[str, Any]]]:
    """(line number, values) of each row of a CSV file with a header: the ``columns`` it has
    (name → (text parser, :class:`Spec`)) parsed and checked, other columns ignored. A file
    without one of the ``required`` columns, or a row whose field does not parse or check,
    is one error naming the file, the line and the column."""
    text = read_text(path, error)
    reader = csv.DictReader(text.splitlines())
    header = reader.fieldnames or []
    missing = [c for c in required if c not in header]
    if missing:
        raise error("header", header, f"lacks columns {missing}", source=str(path))
    present = {name: column for name, column in columns.items() if name in header}
    for line, row in enumerate(reader, start=2):
        yield line, csv_fields(present, row, source=str(path), prefix=f"line {line} ", error=error)
