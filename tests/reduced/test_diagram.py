"""The shared Diagram: its optional per-cell measures, written only when held."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from reduced.diagram import CELL_MEASURES, CSV_HEADER, Diagram

AMPLITUDES = np.array([math.pi / 6, math.pi / 4])
XIS = np.array([0.0, 0.5, 1.0])


def _diagram(measures: dict[str, np.ndarray] | None = None) -> Diagram:
    """One leg, 2 × 3 cells, two trials each."""
    p = np.array([[[0.0, 0.5, 1.0], [1.0, 1.0, np.nan]]])
    seeds = np.arange(12).reshape(1, 2, 3, 2)
    rolls = np.repeat(p[..., None], 2, axis=-1)
    return Diagram(np.array([11.0]), AMPLITUDES, XIS, p, seeds, rolls, measures or {})


def _header(path: Path) -> list[str]:
    with open(path, newline="") as fh:
        return next(csv.reader(fh))


def test_without_measures_the_file_is_the_predicted_one(tmp_path: Path) -> None:
    """A diagram holding no measures writes exactly CSV_HEADER and reads back none."""
    _diagram().write_csv(tmp_path / "diagram.csv")
    assert _header(tmp_path / "diagram.csv") == list(CSV_HEADER)
    assert Diagram.read_csv(tmp_path).measures == {}


def test_measures_are_written_and_read_back_per_cell(tmp_path: Path) -> None:
    """Measures held are written after the other columns, in CELL_MEASURES order, and read
    back bit for bit, NaN cells included; selecting a leg or a sub-grid keeps them."""
    work = np.array([[[np.nan, 2.5, 3.0], [1.0 / 3.0, 4.0, np.nan]]])
    time = work / 2.0
    d = _diagram({CELL_MEASURES[-1]: work, CELL_MEASURES[0]: time})
    d.write_csv(tmp_path / "diagram.csv")
    assert _header(tmp_path / "diagram.csv") == [*CSV_HEADER, CELL_MEASURES[0], CELL_MEASURES[-1]]
    back = Diagram.read_csv(tmp_path)
    np.testing.assert_array_equal(back.measures[CELL_MEASURES[-1]], work)
    np.testing.assert_array_equal(back.measures[CELL_MEASURES[0]], time)
    sub = back.select([11.0]).restrict(AMPLITUDES[1:], XIS[:2])
    np.testing.assert_array_equal(sub.measures[CELL_MEASURES[-1]], work[:, 1:, :2])
