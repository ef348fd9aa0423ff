"""The one typed loader: each kind of value is checked as declared, and a refusal is one line
that names the file, the field, the value and what is allowed."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import numpy as np
import pytest

from reduced.errors import InvalidField, InvalidValue
from reduced.schema import (
    Array,
    Choice,
    Flag,
    Instance,
    Integer,
    ListOf,
    MapOf,
    Maybe,
    Number,
    Opt,
    Rule,
    Table,
    Text,
    check,
    csv_fields,
    csv_flag,
    csv_number,
    read_csv,
    read_json,
    read_toml,
    validate,
)


@pytest.mark.parametrize(
    ("spec", "good", "bad"),
    [
        (Number(ge=0, unit="s"), [0, 1.5, 3], [-1e-9, math.nan, math.inf, True, "1", None]),
        (Number(gt=0, le=1), [1e-12, 1.0], [0.0, 1.0000001]),
        (Number(nan=True), [math.nan, 2.0], [math.inf]),
        (Integer(ge=1), [1, 7, 3.0], [0, 1.5, True, "3", math.nan]),
        (Integer(choices=(1, -1)), [1, -1], [0, 2]),
        (Choice(("head", "tail")), ["head"], ["Head", 1, None]),
        (Text(nonempty=True), ["x"], ["", "  ", 3]),
        (Flag(), [True, False], [1, "true", None]),
        (Maybe(Number()), [None, 2.0], ["x"]),
        (ListOf(Integer(), min_len=1), [[1], (2, 3)], [[], [1.5], "12"]),
        (MapOf(Maybe(Number())), [{"a": None, "b": 1}], [{"a": "x"}, [1]]),
    ],
)
def test_each_spec_takes_what_it_declares(spec: object, good: list, bad: list) -> None:
    """Every good value passes and every bad one is an InvalidField naming the field (or the
    item or key inside it)."""
    for value in good:
        check(spec, value, path="x")
    for value in bad:
        with pytest.raises(InvalidField) as err:
            check(spec, value, path="x")
        assert err.value.field.startswith("x")


def test_a_refusal_names_file_field_value_and_what_is_allowed() -> None:
    """The message is one line: file, dotted/indexed field path, the value, the bound + unit."""
    table = Table({"attempts": ListOf(Table({"period_s": Number(gt=0, unit="s")}))})
    with pytest.raises(InvalidField) as err:
        check(table, {"attempts": [{"period_s": 1}, {"period_s": -2}]}, source="plan.json")
    expected = "plan.json: attempts[1].period_s = -2.0: must be a finite number > 0 [s]"
    assert str(err.value) == expected
    assert err.value.source == "plan.json" and isinstance(err.value, InvalidValue)
    assert "\n" not in str(err.value)


def test_tables_refuse_unknown_and_missing_keys_and_take_defaults() -> None:
    """A required key must be there; an Opt key takes its default; an unknown key is refused."""
    table = Table({"a": Number(), "b": Opt(Number(), 2.0)})
    assert check(table, {"a": 1}) == {"a": 1.0, "b": 2.0}
    with pytest.raises(InvalidField, match="a = None: is missing"):
        check(table, {"b": 1})
    with pytest.raises(InvalidField, match=r"c = 3: unknown key \(known: \['a', 'b'\]\)"):
        check(table, {"a": 1, "c": 3})
    assert check(Table({"a": Number()}, extra="keep"), {"a": 1, "c": 3}) == {"a": 1.0, "c": 3}


def test_named_dimensions_must_agree_across_a_file() -> None:
    """The first array fixes ``n``; a later ``(n + 1, 3)`` array must have one more row."""
    table = Table({"q": Array(("n",)), "p": Array(("n+1", 3), unit_rows=1e-6)})
    unit = [[1.0, 0.0, 0.0]]
    out = check(table, {"q": [0.1, 0.2], "p": unit * 3})
    assert out["p"].shape == (3, 3)
    with pytest.raises(InvalidField, match=r"p = \[2, 3\]: must have shape \[3, 3\]"):
        check(table, {"q": [0.1, 0.2], "p": unit * 2})
    with pytest.raises(InvalidField, match="unit vectors"):
        check(table, {"q": [0.1], "p": [[2.0, 0, 0]] * 2})
    with pytest.raises(InvalidField, match="finite"):
        check(table, {"q": [np.nan], "p": unit * 2})


def test_rules_relate_fields_of_a_table() -> None:
    """A rule that does not hold names its field and says what is needed."""
    table = Table(
        {"lo": Number(), "hi": Number()},
        rules=(Rule("lo", lambda v, _: v["lo"] <= v["hi"], "must be ≤ hi"),),
    )
    with pytest.raises(InvalidField, match=r"lo = 2\.0: must be ≤ hi"):
        check(table, {"lo": 2, "hi": 1})


def test_rules_of_tables_in_a_list_see_the_files_top_level() -> None:
    """A rule of each list item may relate it to a top-level field checked before the list;
    the item at fault is named by its index."""
    limit = Rule("a", lambda v, root: v["a"] <= root["limit"], "must be ≤ limit")
    table = Table({"limit": Number(), "items": ListOf(Table({"a": Number()}, rules=(limit,)))})
    assert check(table, {"limit": 2, "items": [{"a": 1}, {"a": 2}]})["items"][1] == {"a": 2.0}
    with pytest.raises(InvalidField, match=r"^invalid items\[1\]\.a = 3\.0: must be ≤ limit$"):
        check(table, {"limit": 2, "items": [{"a": 1}, {"a": 3}]})


@dataclass(frozen=True)
class _Waves:
    amplitudes: tuple = ((0.1, 0.2),)
    phases: tuple = ((0.0, 0.0),)
    _parameter_constraints: ClassVar[dict] = {
        "amplitudes": Array(("k", "n")),
        "phases": Array(("k", "n")),
    }

    def __post_init__(self) -> None:
        validate(self)


def test_validate_shares_named_dims_across_fields() -> None:
    """The first field fixes ``k × n``; a second field of another shape names both."""
    assert _Waves().phases.shape == (1, 2)
    with pytest.raises(InvalidField, match=r"phases = \[2, 2\]: must have shape \[1, 2\]"):
        _Waves(phases=((0.0, 0.0), (0.0, 0.0)))


@dataclass(frozen=True)
class _Config:
    trials: int = 5
    period: float = 4.0
    _parameter_constraints: ClassVar[dict] = {"trials": Integer(ge=1), "period": Number(gt=0)}
    _rules: ClassVar[tuple] = (Rule("period", lambda v, _: v["period"] < 100, "must be < 100"),)

    def __post_init__(self) -> None:
        validate(self, prefix="config.")


def test_validate_checks_and_normalises_a_dataclass() -> None:
    """Fields are checked from the class's declaration and normalised (3.0 trials → 3)."""
    assert _Config(trials=3.0).trials == 3 and isinstance(_Config(trials=3.0).trials, int)
    with pytest.raises(InvalidField, match=r"invalid config\.trials = 0"):
        _Config(trials=0)
    with pytest.raises(InvalidField, match=r"config\.period = 200"):
        _Config(period=200)


@pytest.mark.parametrize(
    ("content", "reason"),
    [
        (None, "cannot be read"),
        ("dir", "is a directory"),
        (b"\xff\xfe\x00binary", "is not text"),
        ("{not json", "is not JSON"),
    ],
)
def test_unreadable_files_are_one_line_naming_the_file(
    tmp_path: Path, content: object, reason: str
) -> None:
    """Missing, a directory, bytes that are not UTF-8, not JSON: one InvalidField each."""
    path = tmp_path / "f.json"
    if content == "dir":
        path.mkdir()
    elif isinstance(content, bytes):
        path.write_bytes(content)
    elif content is not None:
        path.write_text(content)
    with pytest.raises(InvalidField, match=reason) as err:
        read_json(path)
    assert str(path) in str(err.value) and "\n" not in str(err.value)


def test_toml_and_csv_files(tmp_path: Path) -> None:
    """A TOML file is checked against its table; a CSV's rows by column, naming the line."""
    (tmp_path / "a.toml").write_text("n = 3\n")
    assert read_toml(tmp_path / "a.toml", Table({"n": Integer()})) == {"n": 3}
    (tmp_path / "b.toml").write_text("n = [\n")
    with pytest.raises(InvalidField, match="not valid TOML"):
        read_toml(tmp_path / "b.toml")
    (tmp_path / "c.csv").write_text("P_sr,valid,other\n0.5,1,x\n,0,y\n7.5,1,z\n")
    columns = {"P_sr": (csv_number, Number(ge=0, le=1, nan=True)), "valid": (csv_flag, Flag())}
    rows = read_csv(tmp_path / "c.csv", columns, required=("P_sr",))
    assert next(rows) == (2, {"P_sr": 0.5, "valid": True})
    line, second = next(rows)
    assert line == 3 and math.isnan(second["P_sr"]) and second["valid"] is False
    with pytest.raises(InvalidField, match=r"c\.csv: line 4 P_sr = 7\.5: must be"):
        next(rows)
    with pytest.raises(InvalidField, match=r"lacks columns \['xi'\]"):
        next(read_csv(tmp_path / "c.csv", columns, required=("xi",)))


@pytest.mark.parametrize(
    ("row", "field", "reason"),
    [({"n": "2.5", "d": "{}"}, "n", "is not an integer"),
     ({"n": "-1", "d": "{}"}, "n", "must be an integer ≥ 0"),
     ({"n": "2", "d": "{"}, "d", "is not JSON"),
     ({"n": "2", "d": "[]"}, "d", "must be a dict")],
)  # fmt: skip
def test_one_csv_row_names_its_source_and_field(row: dict, field: str, reason: str) -> None:
    """A row's fields are parsed and checked one by one; a refusal names the source given
    (a file:line), the field and why, and a good row gives its values."""
    columns = {"n": (int, Integer(ge=0)), "d": (json.loads, Instance(dict))}
    assert csv_fields(columns, {"n": "2", "d": '{"a": [1]}'}, source="j.csv:4") == {
        "n": 2,
        "d": {"a": [1]},
    }
    with pytest.raises(InvalidField) as err:
        csv_fields(columns, row, source="j.csv:4")
    assert str(err.value).startswith(f"j.csv:4: {field} = ") and str(err.value).endswith(reason)
