r"""What one value may be: the place a value is checked at, and the specs of single values.

:class:`At` is where a value sits while it is checked (file, field path, named array dims);
:class:`Spec` is what a value may be, :meth:`Spec.check` returning it normalised or raising
``at.fail(...)``. The specs here take one value each — :class:`Number`, :class:`Integer`,
:class:`Choice`, :class:`Text`, :class:`Flag`, :class:`Array`, :class:`Instance`,
:class:`Custom`; the specs built of other specs (lists, tables, alternatives) are
:mod:`reduced.schema.tables`. Array shapes may name dimensions (``("n", 3)``, ``("n+1", 3)``):
the first array to use a name fixes it for the rest of the file (:meth:`At.fits`).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from reduced.errors import InvalidField

_DIM = re.compile(r"^(?P<name>[a-z_]+)(?P<shift>[+-]\d+)?$")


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

    def fits(self, shape: Sequence[int | str], actual: tuple[int, ...]) -> bool:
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
            if m["name"] not in self.dims:
                self.dims[m["name"]] = got - shift
            if self.dims[m["name"]] + shift != got:
                return False
        return True

    def shape_text(self, shape: Sequence[int | str]) -> str:
        """``shape`` in words, its named dims replaced by their values once fixed."""
        out = []
        for want in shape:
            m = _DIM.match(str(want))
            if isinstance(want, str) and m["name"] in self.dims:
                out.append(str(self.dims[m["name"]] + int(m["shift"] or 0)))
            else:
                out.append(str(want))
        return "[" + ", ".join(out) + "]"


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
        if not at.fits(self.shape, arr.shape):
            raise at.fail(list(arr.shape), f"must have shape {at.shape_text(self.shape)}")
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
