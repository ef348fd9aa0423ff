"""The frozen configuration dataclasses, checked from their declarations.

A configuration class (``Protocol``, ``SimConfig``, ``Morphology``, …) declares its fields in
``_parameter_constraints`` (field name → :class:`~reduced.schema.specs.Spec`), in the spirit
of scikit-learn's, and its relations in ``_rules``; :func:`validate` checks and normalises
them in ``__post_init__``, and :func:`dataclass_table` turns the same declarations into the
table of the file the class is read from.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import fields

from reduced.errors import InvalidField
from reduced.schema.specs import At, Spec
from reduced.schema.tables import MISSING, Opt, Table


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
