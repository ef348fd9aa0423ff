"""The journal: one row per trial whatever was appended, bad lines, failed-to-run rows."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

from reduced.diagram.codec import COMMON_COLUMNS
from reduced.diagram.table import TRIAL_MEASURES, Diagram
from reduced.errors import InvalidValue
from reduced.run.meta import check_settings
from validation.store import (
    COLUMNS,
    DIAGRAM,
    FAILED,
    JOURNAL,
    LEGACY_COLUMNS,
    MEASURES,
    Journal,
    TrialRow,
    cell_medians,
    cell_p_sr,
    read_rows,
    write_diagram,
)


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


def _measured(trial: int, time: float, work: float, to_right: float, **changes: object) -> TrialRow:
    """A trial with its measures: time to right [s], work [J], work to right [J] (peak torque
    1 N·m + trial/10, one righting unless changed)."""
    rightings = changes.pop("rightings", -1)
    per = work / abs(rightings) if rightings else math.nan
    return _row(
        trial,
        rightings=rightings,
        time_to_right_s=time,
        work_J=work,
        work_to_right_J=to_right,
        peak_torque_Nm=1.0 + trial / 10,
        work_per_righting_J=per,
        **changes,
    )


def test_journal_of_an_older_version_reads_with_nan_measures(tmp_path: Path) -> None:
    """A journal written before the measures (LEGACY_COLUMNS) reads with them NaN, and
    reopening rewrites it with the full header, the stored values unchanged."""
    rows = [_row(0), _row(1, health=FAILED, valid=False, error="died")]
    path = tmp_path / JOURNAL
    legacy = [dataclasses.asdict(r) for r in rows]
    path.write_text(
        ",".join(LEGACY_COLUMNS)
        + "\n"
        + "".join(",".join(_cell(d[c]) for c in LEGACY_COLUMNS) + "\n" for d in legacy)
    )
    assert LEGACY_COLUMNS + list(MEASURES) == COLUMNS
    back = read_rows(path)
    assert back == rows
    assert all(math.isnan(getattr(r, name)) for r in back for name in MEASURES)
    journal = Journal(path)
    assert path.read_text().splitlines()[0] == ",".join(COLUMNS)
    assert journal.done == {rows[0].key()}
    assert read_rows(path) == rows


def _cell(value: object) -> str:
    """A value as the journal writes it (bool as 0/1, floats by repr)."""
    if isinstance(value, bool):
        return "1" if value else "0"
    return repr(value) if isinstance(value, float) else str(value)


def test_cell_medians_of_hand_made_trials() -> None:
    """Medians over the valid trials; the time and work to right and the work per righting
    over those that righted only; an invalid trial counts in none; NaN when no trial has one."""
    rows = [
        _measured(0, 2.0, 4.0, 1.0),
        _measured(1, 3.0, 6.0, 2.0, rightings=-2),
        _measured(2, math.nan, 5.0, math.nan, rightings=0),  # valid, never righted
        _measured(3, 0.1, 100.0, 50.0, valid=False, health="runaway"),
    ]
    medians = cell_medians(rows)
    assert set(medians) == {f"median_{name}" for name in TRIAL_MEASURES}
    assert medians["median_time_to_right_s"] == 2.5
    assert medians["median_work_J"] == 5.0
    assert medians["median_work_to_right_J"] == 1.5
    assert medians["median_peak_torque_Nm"] == 1.1
    assert medians["median_work_per_righting_J"] == 3.5  # 4 J / 1 and 6 J / 2
    none = cell_medians([rows[2]])
    assert math.isnan(none["median_time_to_right_s"]) and none["median_work_J"] == 5.0
    assert all(math.isnan(v) for v in cell_medians([rows[3]]).values())


def test_diagram_gives_the_cell_medians(tmp_path: Path) -> None:
    """diagram.csv holds each trial's measures, and Diagram reads the cells' medians from
    them, as cell_medians gives them (an invalid trial left out; NaN for a cell whose trials
    never righted)."""
    rows = [
        _measured(0, 2.0, 4.0, 1.0),
        _measured(1, 3.0, 6.0, 2.0),
        _measured(2, 0.1, 100.0, 50.0, valid=False, health="runaway"),
        _measured(0, math.nan, 5.0, math.nan, rightings=0, xi=1.0),
    ]
    write_diagram(tmp_path / DIAGRAM, rows)
    d = Diagram.read_csv(tmp_path)
    assert set(d.measures) == set(TRIAL_MEASURES)
    for name in TRIAL_MEASURES:
        expected = cell_medians(rows[:3])[f"median_{name}"]
        assert d.measures[name][0, 0, 0] == expected
    work = d.measures["work_per_righting_J"][0, 0]
    assert work[0] == 5.0 and math.isnan(work[1])
    assert d.measures["work_J"][0, 0, 1] == 5.0


def test_both_sides_write_the_common_columns_alike(tmp_path: Path) -> None:
    """The same trial written by the simulated side (write_diagram) and the predicted side
    (Diagram.write_csv) has the same common columns, names and text alike."""
    row = _row(0, A_rad=0.1 + 0.2, xi=1 / 3, seed=2**63 + 5, rolls_per_cycle=-0.7)
    write_diagram(tmp_path / "simulated.csv", [row])
    predicted = Diagram(
        np.array([row.leg_cm]), np.array([row.A_rad]), np.array([row.xi]),
        np.array([[[cell_p_sr([row])]]]), np.array([[[[row.seed]]]], dtype=np.uint64),
        np.array([[[[row.rolls_per_cycle]]]]),
    )  # fmt: skip
    predicted.write_csv(tmp_path / "predicted.csv")
    sim_head, sim_row = (line.split(",") for line in _lines(tmp_path / "simulated.csv"))
    pred_head, pred_row = (line.split(",") for line in _lines(tmp_path / "predicted.csv"))
    width = len(COMMON_COLUMNS)
    assert sim_head[:width] == pred_head == list(COMMON_COLUMNS)
    assert sim_row[:width] == pred_row


def _lines(path: Path) -> list[str]:
    return path.read_text().splitlines()


def test_settings_are_compared_by_value(tmp_path: Path) -> None:
    """A folder whose meta.json wrote ``cycles`` as 3 resumes under 3.0 (the same setting);
    another value, or a setting only one side has, is refused naming it."""
    meta = tmp_path / "meta.json"
    meta.write_text(json.dumps({"fingerprint": {"cycles": 3, "seed": 0}}))
    check_settings(meta, {"cycles": 3.0, "seed": 0})
    with pytest.raises(InvalidValue, match="cycles"):
        check_settings(meta, {"cycles": 2.0, "seed": 0})
    with pytest.raises(InvalidValue, match="start"):
        check_settings(meta, {"cycles": 3.0, "seed": 0, "start": "straight"})
