r"""The one typed loader: every file and configuration the toolkit reads, declared once.

A **schema** says, field by field, what a value may be — its type, unit, range, whether it is
required — as plain objects (:class:`Number`, :class:`Integer`, :class:`Choice`,
:class:`Text`, :class:`Flag`, :class:`Array`, :class:`ListOf`, :class:`Table`, …), in the
spirit of scikit-learn's ``_parameter_constraints``: one declaration, no hand-written checks.
The same declarations serve

- the frozen configuration dataclasses (``Protocol``, ``SimConfig``, ``Morphology``, …):
  :func:`validate` checks and normalises their fields from the class's
  ``_parameter_constraints`` in ``__post_init__`` (:mod:`reduced.schema.configs`);
- the files: :func:`read_json`, :func:`read_toml` and :func:`read_csv` read a file and check
  it against a :class:`Table` (or, for a CSV, its columns), turning every way a file can be
  unreadable (missing, a directory, not UTF-8 text, not JSON/TOML, a bad row) into the same
  one-line error (:mod:`reduced.schema.readers`).

Every refusal is one :class:`~reduced.errors.InvalidField` (or the subclass a schema names)
that carries the file, the field's path (``attempts[1].xi``), the offending value and what
is allowed (``must be a number ≥ 0 [s]``). Relations between fields are :class:`Rule`\ s of
the table that holds them (:mod:`reduced.schema.tables`). Array shapes may name dimensions
(``("n", 3)``, ``("n+1", 3)``): the first array to use a name fixes it for the rest of the
file (:mod:`reduced.schema.specs`).

The package imports NumPy and the standard library only (the robot reads its plan with it).
"""

from __future__ import annotations

from reduced._imports import lazy

_EXPORTS = {  # module → the public names it defines, each imported on first use
    "reduced.schema.configs": ("dataclass_table", "validate"),
    "reduced.schema.readers": (
        "csv_fields",
        "csv_flag",
        "csv_number",
        "read_csv",
        "read_json",
        "read_text",
        "read_toml",
        "with_source",
    ),
    "reduced.schema.specs": (
        "Array",
        "At",
        "Choice",
        "Custom",
        "Flag",
        "Instance",
        "Integer",
        "Number",
        "Spec",
        "Text",
        "check",
    ),
    "reduced.schema.tables": (
        "MISSING",
        "Either",
        "ListOf",
        "MapOf",
        "Maybe",
        "Opt",
        "Rule",
        "Table",
    ),
}
__all__ = sorted(name for names in _EXPORTS.values() for name in names)
__getattr__, __dir__ = lazy(__name__, _EXPORTS)
