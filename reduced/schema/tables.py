r"""The specs built of other specs: alternatives, lists, maps and tables with their rules.

:class:`Maybe` and :class:`Either` take a value one of several specs takes; :class:`ListOf`
and :class:`MapOf` check each item; a :class:`Table` (a JSON object, a TOML table) checks its
named fields in order — :class:`Opt` marks one that may be absent — and then its
:class:`Rule`\ s, the relations between fields (``root``: the file's top-level values checked
so far, what a nested table's rules may compare with).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from typing import Any

from reduced.errors import InvalidField
from reduced.schema.specs import At, Spec

MISSING = object()  # a field's default when it is required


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
class ListOf(Spec):
    """A list of values of ``item``, at least ``min_len`` long, or of a named length ``dim``;
    a tuple on return."""

    item: Spec
    min_len: int = 0
    dim: str | None = None

    def check(self, value: object, at: At) -> tuple[Any, ...]:
        if not isinstance(value, list | tuple):
            raise at.fail(value, "must be a list")
        if self.dim is not None and not at.fits((self.dim,), (len(value),)):
            raise at.fail(len(value), f"must have {at.shape_text((self.dim,))[1:-1]} entries")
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
