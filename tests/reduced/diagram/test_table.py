"""The shared Diagram: the cells' medians of the trials' measures a diagram.csv may hold."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest

from reduced.diagram.table import CSV_HEADER, TRIAL_MEASURES, Diagram, cell_median

AMPLITUDES = np.array([math.pi / 6, math.pi / 4])
XIS = np.array([0.0, 0.5, 1.0])


def _diagram() -> Diagram:
    """One leg, 2 × 3 cells, two trials each."""
    p = np.array([[[0.0, 0.5, 1.0], [1.0, 1.0, np.nan]]])
    seeds = np.arange(12).reshape(1, 2, 3, 2)
    rolls = np.repeat(p[..., None], 2, axis=-1)
    return Diagram(np.array([11.0]), AMPLITUDES, XIS, p, seeds, rolls)


def test_a_file_without_measures_reads_none_and_writes_the_predicted_header(
    tmp_path: Path,
) -> None:
    """The predicted file (CSV_HEADER) holds no measures and reads back with none."""
    _diagram().write_csv(tmp_path / "diagram.csv")
    with open(tmp_path / "diagram.csv", newline="") as fh:
        assert next(csv.reader(fh)) == list(CSV_HEADER)
    assert Diagram.read_csv(tmp_path).measures == {}


@pytest.mark.parametrize(
    ("values", "median"),
    [([3.0, 1.0, 2.0], 2.0), ([math.nan, 4.0, 1.0], 2.5), ([math.nan, math.nan], math.nan)],
)
def test_cell_median_is_over_the_defined_values(values: list[float], median: float) -> None:
    """The cell median skips undefined (NaN) values, and is NaN when none is defined."""
    np.testing.assert_equal(cell_median(values), median)


def test_measure_columns_give_the_cell_medians_of_the_valid_trials(tmp_path: Path) -> None:
    """Per-trial measure columns become per-cell medians over the valid trials (a file
    without ``valid`` counts every trial); selecting a leg or a sub-grid keeps them."""
    path = tmp_path / "diagram.csv"
    header = ["leg_cm", "A_rad", "xi", "P_sr", "valid", *TRIAL_MEASURES]
    rows = [
        [11.0, AMPLITUDES[0], 0.0, 1.0, 1, 1.0, 4.0, 2.0, 1.4, 4.0],
        [11.0, AMPLITUDES[0], 0.0, 1.0, 1, 2.0, 6.0, 3.0, 1.2, 6.0],
        [11.0, AMPLITUDES[0], 0.0, 1.0, 0, 9.0, 90.0, 9.0, 9.0, 90.0],  # invalid
        [11.0, AMPLITUDES[1], 0.5, 0.0, 1, "nan", 5.0, "nan", 1.0, "nan"],
    ]
    with open(path, "w", newline="") as fh:
        csv.writer(fh).writerows([header, *rows])
    d = Diagram.read_csv(path)
    assert set(d.measures) == set(TRIAL_MEASURES)
    assert d.measures["time_to_right_s"][0, 0, 0] == 1.5
    np.testing.assert_array_equal(d.measures["work_J"], [[[5.0, np.nan], [np.nan, 5.0]]])
    assert math.isnan(d.measures["work_per_righting_J"][0, 1, 1])
    sub = d.select([11.0]).restrict(AMPLITUDES[1:], np.array([0.5]))
    assert sub.measures["work_J"].shape == (1, 1, 1) and sub.measures["work_J"][0, 0, 0] == 5.0


def test_select_index_picks_robots_that_share_a_leg_label() -> None:
    """Two robots labelled 11 cm in one diagram: select_index gives each one's cells, trials
    and measures, as a diagram of its own; select by the label gives the first."""
    d = _diagram()
    both = Diagram(
        np.array([11.0, 11.0]), AMPLITUDES, XIS, np.concatenate([d.p_sr, 1 - d.p_sr]),
        np.concatenate([d.seeds, d.seeds + 100]), np.concatenate([d.rolls, -d.rolls]),
        {"work_J": np.stack([np.full((2, 3), 1.0), np.full((2, 3), 2.0)])},
    )  # fmt: skip
    second = both.select_index([1])
    assert second.legs_cm.tolist() == [11.0]
    np.testing.assert_array_equal(second.p_sr, 1 - d.p_sr)
    np.testing.assert_array_equal(second.seeds, d.seeds + 100)
    np.testing.assert_array_equal(second.rolls, -d.rolls)
    assert second.measures["work_J"].shape == (1, 2, 3) and (second.measures["work_J"] == 2).all()
    np.testing.assert_array_equal(both.select([11.0]).seeds, d.seeds)
