r"""The one typed loader: every file and configuration the toolkit reads, declared once.

A **schema** says, field by field, what a value may be — its type, unit, range, whether it is
required — as plain objects (:class:`Number`, :class:`Integer`, :class:`Choice`,
:class:`Text`, :class:`Flag`, :class:`Array`, :class:`ListOf`, :class:`Table`, …), in the
spirit of scikit-learn's ``_parameter_constraints``: one declaration, no hand-written checks.
The same declarations serve

- the frozen configuration dataclasses (``Protocol``, ``SimConfig``, ``Morphology``, …):
  :func:`validate` checks and normalises their fields from the class's
  ``_parameter_constraints`` in ``__post_init__``;
- the files: :func:`read_json`, :func:`read_toml` and :func:`read_csv` read a file and check
  it against a :class:`Table` (or, for a CSV, its columns), turning every way a file can be
  unreadable (missing, a directory, not UTF-8 text, not JSON/TOML, a bad row) into the same
  one-line error.

Every refusal is one :class:`~reduced.errors.InvalidField` (or the subclass a schema names)
that carries the file, the field's path (``attempts[1].xi``), the offending value and what
is allowed (``must be a number ≥ 0 [s]``). Relations between fields are :class:`Rule`\ s of
the table that holds them. Array shapes may name dimensions (``("n", 3)``, ``("n+1", 3)``):
the first array to use a name fixes it for the rest of the file.

This module imports NumPy and the standard library only (the robot reads its plan with it).
"""

from __future__ import annotations

import csv
import json
import math
import re
import tomllib
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any

import numpy as np

from reduced.errors import InvalidField

MISSING = object()  # a field's default when it is required


@dataclass
class At:
    """Where a value sits while it is checked: file, field path, error class, named dims and
    the file's top-level values checked so far (``root``, what nested tables' rules see)."""

    source: str | None = None
    path: str = ""
    error: type[InvalidField] = InvalidField
    dims: dict[str, int] = field(default_factory=dict)
    root: dict[str, Any] | None = None

    def key(self, name: str) -> At:
        """The place of a table's field ``name``."""
        return replace(self, path=f"{self.path}.{name}" if self.path else name)

    def item(self, index: int) -> At:
        """The place of a list's item ``index``."""
        return replace(self, path=f"{self.path}[{index}]")

    def fail(self, value: object, allowed: str) -> InvalidField:
        """The error naming this place, ``value`` and what is ``allowed`` (to be raised)."""
        return self.error(self.path or "<root>", value, allowed, source=self.source)


class Spec:
    """What one value may be; :meth:`check` returns it normalised or raises."""

    def check(self, value: object, at: At) -> Any:
        """``value`` normalised (e.g. an int as a float), or raise ``at.fail(...)``."""
        raise NotImplementedError


def _unit(unit: str) -> str:
    return f" [{unit}]" if unit else ""


@dataclass(frozen=True)
class Number(Spec):
    """A real number (not a bool), finite unless ``nan`` allows NaN, within the bounds."""

    ge: float | None = None
    gt: float | None = None
    le: float | None = None
    lt: float | None = None
    unit: str = ""
    nan: bool = False

    def allowed(self) -> str:
        """What the number may be, in words."""
        bounds = [
            f"{op} {v:g}"
            for op, v in (("≥", self.ge), (">", self.gt), ("≤", self.le), ("<", self.lt))
            if v is not None
        ]
        kind = "a finite number" + (" or NaN" if self.nan else "")
        return f"must be {kind}{' ' + ' and '.join(bounds) if bounds else ''}{_unit(self.unit)}"

    def check(self, value: object, at: At) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
            raise at.fail(value, self.allowed())
        value = float(value)
        if math.isnan(value) and self.nan:
            return value
        if not math.isfinite(value):
            raise at.fail(value, self.allowed())
        if (
            (self.ge is not None and value < self.ge)
            or (self.gt is not None and value <= self.gt)
            or (self.le is not None and value > self.le)
            or (self.lt is not None and value >= self.lt)
        ):
            raise at.fail(value, self.allowed())
        return value


@dataclass(frozen=True)
class Integer(Spec):
    """A whole number (an int, or a float with no fraction; not a bool), within the bounds or
    one of ``choices``."""

    ge: int | None = None
    le: int | None = None
    choices: tuple[int, ...] = ()

    def allowed(self) -> str:
        """What the integer may be, in words."""
        if self.choices:
            signed = any(c < 0 for c in self.choices)
            shown = (f"{c:+d}" if signed else str(c) for c in self.choices)
            return f"must be one of {', '.join(shown)}"
        if self.ge is not None and self.le is not None:
            return f"must be an integer within {self.ge} … {self.le}"
        bound = f" ≥ {self.ge}" if self.ge is not None else f" ≤ {self.le}" if self.le else ""
        return f"must be an integer{bound}"

    def check(self, value: object, at: At) -> int:
        whole = isinstance(value, int | np.integer) or (
            isinstance(value, float | np.floating) and math.isfinite(value) and value == int(value)
        )
        if isinstance(value, bool) or not whole:
            raise at.fail(value, self.allowed())
        value = int(value)
        if self.choices and value not in self.choices:
            raise at.fail(value, self.allowed())
        if (self.ge is not None and value < self.ge) or (self.le is not None and value > self.le):
            raise at.fail(value, self.allowed())
        return value


@dataclass(frozen=True)
class Choice(Spec):
    """One of a few words."""

    choices: tuple[str, ...]

    def check(self, value: object, at: At) -> str:
        if not isinstance(value, str) or value not in self.choices:
            raise at.fail(value, f"must be one of {', '.join(self.choices)}")
        return value


@dataclass(frozen=True)
class Text(Spec):
    """A string (non-empty when ``nonempty``)."""

    nonempty: bool = False

    def check(self, value: object, at: At) -> str:
        if not isinstance(value, str) or (self.nonempty and not value.strip()):
            raise at.fail(value, "must be a " + ("non-empty " if self.nonempty else "") + "string")
        return value


@dataclass(frozen=True)
class Flag(Spec):
    """A boolean (``true``/``false``; in a CSV ``1``/``0``)."""

    def check(self, value: object, at: At) -> bool:
        if not isinstance(value, bool | np.bool_):
            raise at.fail(value, "must be true or false")
        return bool(value)


@dataclass(frozen=True)
class Maybe(Spec):
    """``None`` (JSON ``null``) or a value of ``spec``."""

    spec: Spec

    def check(self, value: object, at: At) -> Any:
        return None if value is None else self.spec.check(value, at)


@dataclass(frozen=True)
class Either(Spec):
    """A value of the first of ``specs`` that takes it (``allowed`` says what in words)."""

    specs: tuple[Spec, ...]
    allowed: str

    def check(self, value: object, at: At) -> Any:
        for spec in self.specs:
            try:
                return spec.check(value, at)
            except InvalidField:
                continue
        raise at.fail(value, self.allowed)


@dataclass(frozen=True)
class Instance(Spec):
    """An instance of ``kind`` (a nested configuration dataclass)."""

    kind: type

    def check(self, value: object, at: At) -> Any:
        if not isinstance(value, self.kind):
            raise at.fail(value, f"must be a {self.kind.__name__}")
        return value


@dataclass(frozen=True)
class Custom(Spec):
    """A value ``convert`` takes (it raises ``ValueError``/``TypeError`` otherwise)."""

    convert: Callable[[object], Any]
    allowed: str

    def check(self, value: object, at: At) -> Any:
        try:
            return self.convert(value)
        except (TypeError, ValueError) as err:
            raise at.fail(value, self.allowed) from err


_DIM = re.compile(r"^(?P<name>[a-z_]+)(?P<shift>[+-]\d+)?$")


def _dims(shape: Sequence[int | str], actual: tuple[int, ...], at: At) -> bool:
    """Whether ``actual`` fits ``shape``; named dims not yet fixed are fixed by it."""
    if len(shape) != len(actual):
        return False
    for want, got in zip(shape, actual, strict=True):
        if isinstance(want, int):
            if want != got:
                return False
            continue
        m = _DIM.match(want)
        shift = int(m["shift"] or 0)
        if m["name"] not in at.dims:
            at.dims[m["name"]] = got - shift
        if at.dims[m["name"]] + shift != got:
            return False
    return True


def _shape_text(shape: Sequence[int | str], at: At) -> str:
    out = []
    for want in shape:
        m = _DIM.match(str(want))
        if isinstance(want, str) and m["name"] in at.dims:
            out.append(str(at.dims[m["name"]] + int(m["shift"] or 0)))
        else:
            out.append(str(want))
    return "[" + ", ".join(out) + "]"


@dataclass(frozen=True)
class Array(Spec):
    """An array of finite numbers of ``shape`` (ints, or dim names such as ``"n"``,
    ``"n+1"``), optionally within bounds or of unit-length rows."""

    shape: tuple[int | str, ...]
    unit: str = ""
    ge: float | None = None
    gt: float | None = None
    unit_rows: float | None = None  # tolerance on |row| − 1, when rows must be unit vectors

    def check(self, value: object, at: At) -> np.ndarray:
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise at.fail(value, "must be an array of numbers") from None
        if not _dims(self.shape, arr.shape, at):
            raise at.fail(list(arr.shape), f"must have shape {_shape_text(self.shape, at)}")
        if not np.isfinite(arr).all():
            raise at.fail("NaN/inf", "must hold finite numbers")
        if self.ge is not None and np.any(arr < self.ge):
            raise at.fail(arr.tolist(), f"must be ≥ {self.ge:g}{_unit(self.unit)}")
        if self.gt is not None and np.any(arr <= self.gt):
            raise at.fail(arr.tolist(), f"must be > {self.gt:g}{_unit(self.unit)}")
        if self.unit_rows is not None:
            norms = np.linalg.norm(arr, axis=-1)
            if np.any(np.abs(norms - 1.0) > self.unit_rows):
                raise at.fail(arr.tolist(), "must hold unit vectors")
        return arr


@dataclass(frozen=True)
class ListOf(Spec):
    """A list of values of ``item``, at least ``min_len`` long, or of a named length ``dim``;
    a tuple on return."""

    item: Spec
    min_len: int = 0
    dim: str | None = None

    def check(self, value: object, at: At) -> tuple[Any, ...]:
        if not isinstance(value, list | tuple):
            raise at.fail(value, "must be a list")
        if self.dim is not None and not _dims((self.dim,), (len(value),), at):
            raise at.fail(len(value), f"must have {_shape_text((self.dim,), at)[1:-1]} entries")
        if len(value) < self.min_len:
            raise at.fail(value, "must be a non-empty list" if self.min_len == 1 else
                          f"must have at least {self.min_len} entries")  # fmt: skip
        return tuple(self.item.check(v, at.item(i)) for i, v in enumerate(value))


@dataclass(frozen=True)
class MapOf(Spec):
    """A table whose keys are any strings and whose values are of ``value`` (a dict)."""

    value: Spec

    def check(self, value: object, at: At) -> dict[str, Any]:
        if not isinstance(value, dict):
            raise at.fail(value, "must be a table")
        return {str(k): self.value.check(v, at.key(str(k))) for k, v in value.items()}


@dataclass(frozen=True)
class Rule:
    """A relation between fields of one table: ``holds(values, root)`` must be true, else
    ``field`` is at fault with ``allowed`` (``root``: the file's top-level values so far);
    the value shown is ``values[field]``, or ``shown(values)`` when given."""

    field: str
    holds: Callable[[dict[str, Any], dict[str, Any]], bool]
    allowed: str
    shown: Callable[[dict[str, Any]], object] | None = None

    def value(self, values: dict[str, Any]) -> object:
        """The value the error shows."""
        return values.get(self.field) if self.shown is None else self.shown(values)


@dataclass(frozen=True)
class Opt:
    """A table field that may be absent: then ``default``, or no entry at all when the
    default is :data:`MISSING`."""

    spec: Spec
    default: Any = None


@dataclass(frozen=True)
class Table(Spec):
    """A table (JSON object, TOML table) of named fields, checked in order; fields wrapped in
    :class:`Opt` may be absent. Unknown keys are refused (``extra="refuse"``), kept as they
    are (``"keep"``) or dropped (``"ignore"``). ``rules`` relate fields once all are known."""

    fields: Mapping[str, Spec | Opt]
    extra: str = "refuse"
    rules: tuple[Rule, ...] = ()

    def check(self, value: object, at: At) -> dict[str, Any]:
        if not isinstance(value, dict):
            raise at.fail(type(value).__name__, "must be a table (JSON object)")
        out: dict[str, Any] = {}
        if at.root is None:  # the file's top level: the values its nested tables' rules see
            at = replace(at, root=out)
        for name, spec in self.fields.items():
            where = at.key(name)
            if isinstance(spec, Opt):
                if name not in value:
                    if spec.default is not MISSING:
                        out[name] = spec.default
                    continue
                spec = spec.spec
            elif name not in value:
                raise where.fail(None, "is missing")
            out[name] = spec.check(value[name], where)
        unknown = [k for k in value if k not in self.fields]
        if unknown and self.extra == "refuse":
            raise at.key(str(unknown[0])).fail(
                value[unknown[0]], f"unknown key (known: {sorted(self.fields)})"
            )
        if self.extra == "keep":
            out.update({k: value[k] for k in unknown})
        for rule in self.rules:
            if not rule.holds(out, at.root):
                raise at.key(rule.field).fail(rule.value(out), rule.allowed)
        return out


def check(
    spec: Spec,
    value: object,
    *,
    source: str | Path | None = None,
    error: type[InvalidField] = InvalidField,
    path: str = "",
) -> Any:
    """``value`` checked against ``spec`` (the errors name ``source`` and the field)."""
    return spec.check(value, At(None if source is None else str(source), path, error))


# ---- configuration dataclasses --------------------------------------------------------------
def validate(obj: object, error: type[InvalidField] = InvalidField, prefix: str = "") -> None:
    r"""Check and normalise the fields of a frozen dataclass from its class's
    ``_parameter_constraints`` (field name → :class:`Spec`), then its ``_rules`` (if any,
    :class:`Rule`\ s over the field values), in ``__post_init__``; a field not listed is left
    as it is. Errors name the field as ``prefix + name``; named array dims are shared by the
    fields, as by the arrays of one file."""
    kind = type(obj)
    known = {f.name for f in fields(obj)}
    dims: dict[str, int] = {}
    for name, spec in kind._parameter_constraints.items():
        if name not in known:
            raise TypeError(f"{kind.__name__} has no field {name!r} to constrain")
        value = spec.check(getattr(obj, name), At(None, prefix + name, error, dims))
        object.__setattr__(obj, name, value)
    values = {name: getattr(obj, name) for name in known}
    for rule in getattr(kind, "_rules", ()):
        if not rule.holds(values, values):
            raise error(prefix + rule.field, rule.value(values), rule.allowed)


def dataclass_table(kind: type, nested: Mapping[str, Table] | None = None) -> Table:
    """The file table of a configuration dataclass: its ``_parameter_constraints`` (the
    ``nested`` tables in place of nested dataclasses), every field optional with the class's
    default, unknown keys refused."""
    nested = dict(nested or {})
    table: dict[str, Spec | Opt] = {}
    for f in fields(kind):
        spec = nested.get(f.name, kind._parameter_constraints.get(f.name))
        if spec is not None:
            table[f.name] = Opt(spec, MISSING)
    return Table(table)


def with_source(err: InvalidField, source: str | Path) -> InvalidField:
    """``err`` again (same class and field), naming the file it came from."""
    return type(err)(err.field, err.value, err.reason, source=str(source))


# ---- files ------------------------------------------------------------------------------------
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
    text = read_text(path, error)
    try:
        data = json.loads(text)
    except json.JSONDecodeError as err:
        reason = f"is not JSON ({err.msg}, line {err.lineno})"
        raise error("file", str(path), reason) from err
    return data if spec is None else spec.check(data, At(str(path), "", error))


def read_toml(
    path: str | Path, spec: Spec | None = None, error: type[InvalidField] = InvalidField
) -> Any:
    """A TOML file, checked against ``spec`` when given (errors name the file)."""
    text = read_text(path, error)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise error("file", str(path), f"not valid TOML ({err})") from err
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
