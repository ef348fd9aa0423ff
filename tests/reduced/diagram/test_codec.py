"""The one diagram.csv codec: exact floats, the old `replica` column, one-line errors."""

from __future__ import annotations

import csv
import math
import struct
from pathlib import Path

import numpy as np
import pytest

from reduced.diagram.codec import (
    COMMON_COLUMNS,
    MATCH_DIGITS,
    TRIAL_MEASURES,
    read_cells,
    write_diagram_csv,
)
from reduced.diagram.table import CSV_HEADER, Diagram
from reduced.errors import InvalidField

# Floats whose shortest decimal form is long or whose `%g` form is not exact
AWKWARD = (0.30000000000000004, math.pi / 24, 1e-17, 11.000000000000002)


def _bits(x: float) -> bytes:
    return struct.pack("<d", x)


def _diagram(rng: np.random.Generator) -> Diagram:
    """One leg at an awkward length, 2 × 2 cells of awkward A and ξ, 3 trials each."""
    p = np.array([[[0.0, 1.0 / 3.0], [2.0 / 3.0, math.nan]]])
    seeds = rng.integers(0, 2**63, size=(1, 2, 2, 3))
    rolls = rng.normal(size=(1, 2, 2, 3))
    return Diagram(
        np.array([AWKWARD[3]]), np.array(AWKWARD[1:3][::-1]), np.array([0.0, AWKWARD[0]]), p,
        seeds, rolls,
    )  # fmt: skip


def test_predicted_file_reads_back_bit_for_bit(tmp_path: Path) -> None:
    """Every float of a written diagram reads back with the same bits (A, ξ and the leg
    included, which `%g` would round), P_sr NaN included, with the trial index as `trial`."""
    d = _diagram(np.random.default_rng(0))
    d.write_csv(tmp_path / "diagram.csv")
    with open(tmp_path / "diagram.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert tuple(rows[0]) == COMMON_COLUMNS
    for row, ((i, j, k, r), seed) in zip(rows, np.ndenumerate(d.seeds), strict=True):
        assert _bits(float(row["leg_cm"])) == _bits(d.legs_cm[i])
        assert _bits(float(row["A_rad"])) == _bits(d.amplitudes[j])
        assert _bits(float(row["xi"])) == _bits(d.xis[k])
        assert int(row["trial"]) == r and int(row["seed"]) == seed
        assert _bits(float(row["rolls_per_cycle"])) == _bits(d.rolls[i, j, k, r])
        assert _bits(float(row["P_sr"])) == _bits(d.p_sr[i, j, k])
    back = Diagram.read_csv(tmp_path)  # cells matched by A and ξ to MATCH_DIGITS decimals
    np.testing.assert_array_equal(back.p_sr, d.p_sr)
    assert back.amplitudes.tolist() == [round(float(a), MATCH_DIGITS) for a in d.amplitudes]


def test_a_file_with_the_old_replica_column_reads_the_same(tmp_path: Path) -> None:
    """A predicted file of an earlier release (trial index `replica`, leg and ξ by `%g`)
    reads as the same diagram as today's file."""
    d = _diagram(np.random.default_rng(1))
    d = Diagram(d.legs_cm.round(), d.amplitudes, np.array([0.0, 0.3]), d.p_sr, d.seeds, d.rolls)
    d.write_csv(tmp_path / "new.csv")
    with open(tmp_path / "new.csv", newline="") as fh:
        table = list(csv.reader(fh))
    old = [["replica" if c == "trial" else c for c in table[0]]]
    old += [[f"{float(r[0]):g}", r[1], f"{float(r[2]):g}", *r[3:]] for r in table[1:]]
    with open(tmp_path / "old.csv", "w", newline="") as fh:
        csv.writer(fh).writerows(old)
    assert old[1][:3] != table[1][:3]  # the texts differ, the values do not
    np.testing.assert_equal(read_cells(tmp_path / "old.csv"), read_cells(tmp_path / "new.csv"))


def _file(tmp_path: Path, header: list[str], *rows: list[object]) -> Path:
    path = tmp_path / "diagram.csv"
    with open(path, "w", newline="") as fh:
        csv.writer(fh).writerows([header, *rows])
    return path


@pytest.mark.parametrize(
    ("column", "text", "allowed"),
    [
        ("leg_cm", "-1", "must be a finite number ≥ 0 [cm]"),
        ("A_rad", "nan", "must be a finite number [rad]"),
        ("P_sr", "1.5", "must be a finite number or NaN ≥ 0 and ≤ 1"),
        ("P_sr", "half", "is not a number"),
        ("valid", "yes", "is not 0 or 1"),
        ("replica", "-2", "must be an integer ≥ 0"),
        ("work_J", "inf", "must be a finite number or NaN [J]"),
    ],
)
def test_a_bad_field_is_one_line_naming_file_line_and_column(
    tmp_path: Path, column: str, text: str, allowed: str
) -> None:
    """A field that does not parse or is out of range is refused with the file, its line and
    its column, the value and what is allowed, whichever column it is."""
    header = ["leg_cm", "A_rad", "xi", "replica", "P_sr", "valid", "work_J"]
    good = ["11", "0.5", "0", "0", "1.0", "1", "2.0"]
    bad = [text if c == column else v for c, v in zip(header, good, strict=True)]
    path = _file(tmp_path, header, good, bad)
    with pytest.raises(InvalidField) as err:
        read_cells(path)
    message = str(err.value)
    assert message.startswith(f"{path}: line 3 {column} = ") and message.endswith(allowed)
    assert "\n" not in message


def test_a_file_without_a_required_column_or_a_row_is_refused(tmp_path: Path) -> None:
    """Without P_sr, or with a header and no row, the file is refused naming it."""
    path = _file(tmp_path, ["leg_cm", "A_rad", "xi"], ["0", "0.5", "0"])
    with pytest.raises(InvalidField, match=r"lacks columns \['P_sr'\]"):
        read_cells(path)
    path = _file(tmp_path, list(COMMON_COLUMNS))
    with pytest.raises(InvalidField, match="holds no cell"):
        read_cells(path)


def test_measures_of_invalid_trials_are_nan(tmp_path: Path) -> None:
    """Per cell, the measures of its trials in file order, NaN for an invalid trial; a file
    without `valid` counts every trial valid."""
    header = ["leg_cm", "A_rad", "xi", "P_sr", "valid", "time_to_right_s"]
    path = _file(tmp_path, header, [0, 0.5, 0, 1, 1, 2.0], [0, 0.5, 0, 1, 0, 3.0])
    _, measures = read_cells(path)
    assert list(measures) == ["time_to_right_s"]
    np.testing.assert_equal(measures["time_to_right_s"][(0.0, 0.5, 0.0)], [2.0, math.nan])
    path = _file(tmp_path, [h for h in header if h != "valid"], [0, 0.5, 0, 1, 3.0])
    assert read_cells(path)[1]["time_to_right_s"][(0.0, 0.5, 0.0)] == [3.0]


def test_a_refused_write_leaves_the_old_file(tmp_path: Path) -> None:
    """Columns that do not start with the common ones, or a row of the wrong length, are
    refused before anything is written: the file already there is untouched, no temporary
    file is left."""
    d = _diagram(np.random.default_rng(2))
    d.write_csv(tmp_path / "diagram.csv")
    before = (tmp_path / "diagram.csv").read_bytes()
    row = [0.0, 0.5, 0.0, 0, 1, -1.0, 1.0]
    with pytest.raises(InvalidField, match="must start with"):
        write_diagram_csv(tmp_path / "diagram.csv", ("leg_cm", "A", "xi", "P_sr"), [row[:4]])
    with pytest.raises(InvalidField, match="8 values"):
        write_diagram_csv(tmp_path / "diagram.csv", (*CSV_HEADER, TRIAL_MEASURES[0]), [row])
    assert (tmp_path / "diagram.csv").read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["diagram.csv"]
