"""The one journal: torn lines, resumption, keys stored once, old headers, JSON columns."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from reduced.errors import InvalidField
from reduced.run.journal import Journal, Layout, read_journal
from reduced.schema import Flag, Instance, Integer, Number, csv_flag, csv_number

COLUMNS = {
    "cell": (int, Integer(ge=0)),
    "value": (csv_number, Number(nan=True)),
    "ok": (csv_flag, Flag()),
    "detail": (json.loads, Instance(dict)),
}
LAYOUT = Layout(
    columns=COLUMNS,
    encode=lambda r: {**r, "detail": json.dumps(r["detail"])},
    decode=lambda v: {"detail": {}, "ok": True, **v},
    key=lambda r: r["cell"],
    settles=lambda r: r["ok"],
    legacy=(("cell", "value"),),
)
HEADER = "cell,value,ok,detail\n"


def _record(cell: int, value: float = 0.5, ok: bool = True, **detail: object) -> dict:
    return {"cell": cell, "value": value, "ok": ok, "detail": {"note": 'a, "b"', **detail}}


def test_records_read_back_exactly_across_reopening(tmp_path: Path) -> None:
    """Appended records (a float needing 17 digits, NaN, a JSON column with commas and quotes)
    read back equal from a new Journal on the same file; the file is one line per record."""
    journal = Journal(tmp_path / "j.csv", LAYOUT)
    records = [_record(0, 0.1 + 0.2, evaluated=[1.5, None]), _record(1, math.nan)]
    assert all(journal.append(r) for r in records)
    back = Journal(tmp_path / "j.csv", LAYOUT).rows
    assert back[0] == records[0]
    assert math.isnan(back[1]["value"]) and back[1]["detail"] == records[1]["detail"]
    assert len((tmp_path / "j.csv").read_text().splitlines()) == 1 + 2


def test_a_settled_key_is_stored_once(tmp_path: Path) -> None:
    """Appending a key the journal holds settled writes nothing and says so; the resumed
    journal knows it as done."""
    journal = Journal(tmp_path / "j.csv", LAYOUT)
    assert journal.append(_record(3))
    text = (tmp_path / "j.csv").read_text()
    assert not journal.append(_record(3, 9.0))
    assert (tmp_path / "j.csv").read_text() == text
    assert Journal(tmp_path / "j.csv", LAYOUT).done == {3}


def test_an_unsettled_record_gives_way_and_moves_to_the_end(tmp_path: Path) -> None:
    """A record that does not settle its key is not done; a later one of its key replaces it
    and moves to the end, also after reopening (which leaves each key once in the file)."""
    journal = Journal(tmp_path / "j.csv", LAYOUT)
    journal.append(_record(0, ok=False))
    journal.append(_record(1))
    assert journal.done == {1}
    journal.append(_record(0, 2.0))
    reopened = Journal(tmp_path / "j.csv", LAYOUT)
    assert [r["cell"] for r in reopened.rows] == [1, 0] and reopened.rows[1]["value"] == 2.0
    assert reopened.done == {0, 1}
    assert len((tmp_path / "j.csv").read_text().splitlines()) == 1 + 2


@pytest.mark.parametrize("cut", [1, 8, -1])
def test_a_torn_last_line_is_dropped_and_the_file_rewritten(tmp_path: Path, cut: int) -> None:
    """A last line cut mid-write (anywhere, even just before its newline) is dropped, and
    the file rewritten without it before the next append, which then starts a fresh line."""
    journal = Journal(tmp_path / "j.csv", LAYOUT)
    journal.append(_record(0))
    whole = (tmp_path / "j.csv").read_text()
    torn = LAYOUT.line(_record(1))[:cut]
    (tmp_path / "j.csv").write_text(whole + torn)
    resumed = Journal(tmp_path / "j.csv", LAYOUT)
    assert [r["cell"] for r in resumed.rows] == [0]
    assert (tmp_path / "j.csv").read_text() == whole
    resumed.append(_record(1))
    assert [r["cell"] for r in read_journal(tmp_path / "j.csv", LAYOUT).values()] == [0, 1]


@pytest.mark.parametrize(
    ("line", "field"),
    [("x,0.5,1,{}", "cell"), ("1,0.5,maybe,{}", "ok"), ('1,0.5,1,"{""a"":"', "detail"),
     ("1,0.5,1", "line")],
)  # fmt: skip
def test_a_bad_line_before_the_last_is_refused_naming_file_and_line(
    tmp_path: Path, line: str, field: str
) -> None:
    """A bad line that is not the last one is corruption: refused with file:line and the
    field at fault, whichever column it is (or the whole line for a wrong field count)."""
    path = tmp_path / "j.csv"
    good = LAYOUT.line(_record(0))
    path.write_text(HEADER + good + line + "\n" + LAYOUT.line(_record(2)))
    with pytest.raises(InvalidField) as err:
        Journal(path, LAYOUT)
    assert str(err.value).startswith(f"{path}:3: {field} = ")
    assert path.read_text().count("\n") == 4  # not rewritten


def test_an_older_header_reads_with_defaults_and_an_unknown_one_is_refused(
    tmp_path: Path,
) -> None:
    """A journal with a legacy header reads, the missing columns at the record's defaults,
    and is rewritten with the full header; any other header is refused."""
    path = tmp_path / "j.csv"
    path.write_text("cell,value\n4,1.25\n")
    journal = Journal(path, LAYOUT)
    assert journal.rows == [{"cell": 4, "value": 1.25, "ok": True, "detail": {}}]
    assert path.read_text() == HEADER + "4,1.25,1,{}\n"
    path.write_text("cell,other\n4,1\n")
    with pytest.raises(InvalidField, match="header"):
        Journal(path, LAYOUT)


def test_a_missing_or_empty_journal_starts_with_its_header(tmp_path: Path) -> None:
    """A journal that does not exist (or is empty) holds nothing and is created with its
    header."""
    assert read_journal(tmp_path / "none.csv", LAYOUT) == {}
    (tmp_path / "empty.csv").write_text("")
    for name in ("none.csv", "empty.csv"):
        assert Journal(tmp_path / name, LAYOUT).rows == []
        assert (tmp_path / name).read_text() == HEADER
