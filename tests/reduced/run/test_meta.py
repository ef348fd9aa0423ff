"""A run folder's meta.json is read through the typed loader and compared by value."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from reduced.errors import InvalidField, InvalidValue
from reduced.run.meta import check_settings, read_meta


@pytest.mark.parametrize(
    ("content", "reason"),
    [("[1, 2]", "must be a table"), ('{"fingerprint": 3}', "must be a dict"), ("{", "not JSON")],
)
def test_a_garbled_meta_file_is_one_line_naming_it(
    tmp_path: Path, content: str, reason: str
) -> None:
    """A list, a fingerprint that is not an object, text that is not JSON: one InvalidField
    naming the file, no AttributeError."""
    path = tmp_path / "meta.json"
    path.write_text(content)
    with pytest.raises(InvalidField, match=reason) as err:
        check_settings(path, {"seed": 0})
    assert str(path) in str(err.value) and "\n" not in str(err.value)


def test_settings_resume_refuse_and_keep_the_rest(tmp_path: Path) -> None:
    """The same settings pass, other ones are refused naming the field and what the folder
    holds; the file's other fields are read as they are."""
    path = tmp_path / "meta.json"
    path.write_text(json.dumps({"fingerprint": {"seed": 0, "grid": [1, 2]}, "summary": {"n": 3}}))
    check_settings(path, {"seed": 0, "grid": (1, 2)})
    with pytest.raises(InvalidValue, match=r"holds a margin map with other settings \(seed\)"):
        check_settings(path, {"seed": 1, "grid": (1, 2)}, "margin map")
    assert read_meta(path)["summary"] == {"n": 3}
    check_settings(tmp_path / "none.json", {"seed": 5})  # no file: nothing to refuse
