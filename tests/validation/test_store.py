"""The journal: one row per trial whatever was appended, bad lines, failed-to-run rows."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import pytest

from reduced.errors import InvalidValue
from validation.store import FAILED, JOURNAL, Journal, TrialRow, read_rows


def _row(trial: int, **changes: object) -> TrialRow:
    """A finished trial of the cell (0 cm, π/4, ξ = 0.5), fields changed as given."""
    base = TrialRow(
        0.0,
        math.pi / 4,
        0.5,
        trial,
        1000 + trial,
        -1.0,
        -1,
        True,
        "ok",
        0.1,
        0.2,
        0.01,
        0.4,
        1000,
        0.3,
    )
    return dataclasses.replace(base, **changes)


def test_failed_row_is_rerun_and_replaced(tmp_path: Path) -> None:
    """A failed-to-run row is not done; its rerun's row replaces it, also after reopening."""
    journal = Journal(tmp_path / JOURNAL)
    failed = _row(0, health=FAILED, valid=False, rolls_per_cycle=math.nan, error='x, "y"')
    assert journal.append(failed) and journal.append(_row(1))
    assert journal.done == {_row(1).key()}
    assert journal.append(_row(0))
    reopened = Journal(tmp_path / JOURNAL)
    assert reopened.rows == [_row(1), _row(0)]
    assert len((tmp_path / JOURNAL).read_text().splitlines()) == 3


def test_error_with_commas_and_quotes_reads_back(tmp_path: Path) -> None:
    """An error line with commas and quotes is stored quoted and reads back exactly."""
    journal = Journal(tmp_path / JOURNAL)
    failed = _row(0, health=FAILED, valid=False, error='KilledWorker: "a", b')
    journal.append(failed)
    (back,) = read_rows(tmp_path / JOURNAL)
    assert back.error == failed.error and back.failed


def test_done_trial_is_not_appended_twice(tmp_path: Path) -> None:
    """Appending a trial the journal holds writes nothing and says so."""
    journal = Journal(tmp_path / JOURNAL)
    journal.append(_row(0))
    text = (tmp_path / JOURNAL).read_text()
    assert not journal.append(_row(0, wall_s=9.0))
    assert (tmp_path / JOURNAL).read_text() == text


def test_bad_line_inside_the_journal_is_refused(tmp_path: Path) -> None:
    """A malformed line that is not the last one is corruption, not a torn write: refused."""
    journal = Journal(tmp_path / JOURNAL)
    journal.append(_row(0))
    journal.append(_row(1))
    lines = (tmp_path / JOURNAL).read_text().splitlines(keepends=True)
    lines[1] = lines[1].replace(",1,ok,", ",maybe,ok,")
    (tmp_path / JOURNAL).write_text("".join(lines))
    with pytest.raises(InvalidValue, match=f"{JOURNAL}:2"):
        read_rows(tmp_path / JOURNAL)


def _merged(tmp_path: Path, *runs: list[TrialRow]) -> Path:
    """A journal holding the runs' rows interleaved, as two runs at once appended them."""
    lines = []
    for k, rows in enumerate(runs):
        journal = Journal(tmp_path / f"run{k}.csv")
        for row in rows:
            journal.append(row)
        lines.append(journal.path.read_text().splitlines(keepends=True))
    path = tmp_path / JOURNAL
    rows = zip(*(text[1:] for text in lines), strict=True)
    path.write_text(lines[0][0] + "".join(line for pair in rows for line in pair))
    return path


def test_trials_stored_twice_are_read_once(tmp_path: Path) -> None:
    """Each trial stored twice (two runs at once, older version) reads once, its first row,
    and reopening rewrites the journal with one line per trial."""
    first = [_row(k) for k in range(3)]
    second = [_row(k, wall_s=9.0) for k in range(3)]
    path = _merged(tmp_path, first, second)
    assert len(path.read_text().splitlines()) == 1 + 6
    assert read_rows(path) == first
    assert Journal(path).rows == first
    assert len(path.read_text().splitlines()) == 1 + 3
    assert read_rows(path) == first


def test_failed_duplicate_never_hides_a_finished_trial(tmp_path: Path) -> None:
    """A failed-to-run row of a trial stored twice gives way to its finished row, whether it
    comes before or after it."""
    failed = {"health": FAILED, "valid": False, "rolls_per_cycle": math.nan, "error": "died"}
    path = _merged(tmp_path, [_row(0), _row(1, **failed)], [_row(0, **failed), _row(1)])
    journal = Journal(path)
    assert journal.rows == [_row(0), _row(1)]
    assert journal.done == {_row(0).key(), _row(1).key()}
