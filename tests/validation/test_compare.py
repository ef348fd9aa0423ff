"""Predicted vs simulated diagrams: reading both formats, agreement, boundary offsets, plots."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from reduced.diagram.table import Diagram
from reduced.errors import InvalidValue
from validation.compare import agreement, compare, correlation, invalid_cells
from validation.simulated_plots import plot_comparison, plot_efficiency_comparison

AMPS = [math.pi / 24 * k for k in (1, 2, 3, 4)]
XIS = [0.0, 0.1, 0.2]


def _write(directory: Path, column: str, grids: dict[float, np.ndarray], extra: str = "") -> Path:
    """A tidy diagram.csv with two rows (replicas/trials) per cell, P_sr repeated."""
    directory.mkdir(parents=True, exist_ok=True)
    lines = [f"leg_cm,A_rad,xi,{column},seed,rolls_per_cycle,P_sr{extra}"]
    for leg, grid in grids.items():
        for i, A in enumerate(AMPS):
            for j, xi in enumerate(XIS):
                for k in range(2):
                    tail = ",x" if extra else ""
                    lines.append(
                        f"{leg!r},{A!r},{xi!r},{k},{k + 7},1.0,{float(grid[i, j])!r}{tail}"
                    )
    (directory / "diagram.csv").write_text("\n".join(lines) + "\n")
    return directory


# Predicted: rights from A index 1 at every ξ. Simulated: from index 2 at ξ=0, 1 at ξ=0.1,
# never at ξ=0.2.
PRED = np.array([[0.0, 0.0, 0.2], [1.0, 0.6, 0.9], [1.0, 1.0, 1.0], [1.0, 1.0, 1.0]])
SIM = np.array([[0.0, 0.0, 0.0], [0.2, 0.8, 0.0], [1.0, 0.6, 0.4], [1.0, 1.0, 0.4]])


@pytest.fixture()
def dirs(tmp_path: Path) -> tuple[Path, Path]:
    """A predicted (replica column) and a simulated (trial column, more columns) diagram."""
    pred = _write(tmp_path / "pred", "replica", {0.0: PRED, 11.0: PRED})
    sim = _write(tmp_path / "sim", "trial", {11.0: SIM}, extra=",health")
    return pred, sim


def test_reads_cells_once_per_grid_point(dirs: tuple[Path, Path]) -> None:
    """Rows of one cell collapse to that cell's P_sr on the (A, ξ) grid."""
    diagram = Diagram.read_csv(dirs[0])
    assert diagram.legs_cm.tolist() == [0.0, 11.0]
    np.testing.assert_array_equal(diagram.p_sr[diagram.index(11.0)], PRED)
    np.testing.assert_allclose(diagram.amplitudes, AMPS)


def test_agreement_and_boundary_offsets(dirs: tuple[Path, Path]) -> None:
    """Class agreement counts matching cells; offsets are simulated − predicted grid steps."""
    (agr,) = compare(*dirs)
    same = (PRED >= 0.5) == (SIM >= 0.5)
    assert agr.leg_cm == 11.0
    assert agr.cells == PRED.size
    assert agr.same_class == pytest.approx(same.mean())
    assert agr.boundary_offset == [1, 0, None]
    assert agr.mean_abs_offset() == pytest.approx(0.5)


def test_identical_diagrams_agree_fully(dirs: tuple[Path, Path]) -> None:
    """A diagram compared with itself agrees in every cell with zero offsets."""
    agreements = compare(dirs[0], dirs[0])
    for agr in agreements:
        assert agr.same_class == 1.0
        assert all(o == 0 for o in agr.boundary_offset)


def test_no_common_leg_is_an_error(tmp_path: Path) -> None:
    """Diagrams of different robots cannot be compared."""
    a = _write(tmp_path / "a", "replica", {0.0: PRED})
    b = _write(tmp_path / "b", "trial", {11.0: SIM})
    with pytest.raises(InvalidValue, match="no leg length in common"):
        compare(a, b)


def test_missing_column_is_an_error(tmp_path: Path) -> None:
    """A file without P_sr is refused with the missing column named."""
    (tmp_path / "diagram.csv").write_text("leg_cm,A_rad,xi\n0,0.1,0\n")
    with pytest.raises(InvalidValue, match="P_sr"):
        Diagram.read_csv(tmp_path)


def test_comparison_plot_is_written(dirs: tuple[Path, Path], tmp_path: Path) -> None:
    """The side-by-side figure is a PNG file."""
    (agr,) = compare(*dirs)
    path = plot_comparison(agr, tmp_path / "cmp.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_invalid_simulated_trials_per_state_and_cell(tmp_path: Path) -> None:
    """Invalid trials are counted per leg and health state, with the cells they fall in."""
    lines = ["leg_cm,A_rad,xi,trial,P_sr,valid,health"]
    rows = [
        (11.0, AMPS[3], 0.0, 0, "0", "tracking: joint error 2.3 rad > 1 rad"),
        (11.0, AMPS[3], 0.0, 1, "0", "tracking: joint error 2.2 rad > 1 rad"),
        (11.0, AMPS[3], 0.1, 0, "0", "tracking: joint error 2.4 rad > 1 rad"),
        (11.0, AMPS[2], 0.1, 0, "0", "penetration 12 mm > 10 mm"),
        (11.0, AMPS[2], 0.1, 1, "1", "ok"),
        (0.0, AMPS[0], 0.0, 0, "1", "ok"),
    ]
    for leg, A, xi, k, valid, health in rows:
        lines.append(f"{leg!r},{A!r},{xi!r},{k},1.0,{valid},{health}")
    (tmp_path / "diagram.csv").write_text("\n".join(lines) + "\n")
    assert invalid_cells(tmp_path) == {
        11.0: {"penetration": {"trials": 1, "cells": 1}, "tracking": {"trials": 3, "cells": 2}}
    }


def test_a_diagram_without_health_has_no_invalid_trials(dirs: tuple[Path, Path]) -> None:
    """A predicted diagram, or one without the valid column, reports no invalid trial."""
    assert invalid_cells(dirs[0]) == {}
    assert invalid_cells(dirs[1]) == {}


def test_correlation_of_cell_medians() -> None:
    """Cells defined on both sides only; r = 1 for a linear relation, ρ = 1 for a monotone
    one; NaN with fewer than three cells."""
    pred = np.array([[1.0, 2.0, np.nan], [3.0, 4.0, 5.0]])
    sim = np.array([[2.0, 4.1, 1.0], [np.nan, 8.0, 10.5]])
    c = correlation("work_per_righting_J", pred, sim)
    np.testing.assert_array_equal(c.predicted, [1.0, 2.0, 4.0, 5.0])
    np.testing.assert_array_equal(c.simulated, [2.0, 4.1, 8.0, 10.5])
    assert c.pearson_r == pytest.approx(1.0, abs=0.01)
    assert c.spearman_rho == pytest.approx(1.0)
    few = correlation("time_to_right_s", pred[:1], sim[:1])
    assert math.isnan(few.pearson_r) and math.isnan(few.spearman_rho)


def test_agreement_correlates_the_efficiency_both_sides_hold(tmp_path: Path) -> None:
    """Diagrams with per-cell medians of work per righting on both sides get one correlation
    (time to right is on one side only), and its scatter plot is drawn."""
    amps, xis = np.array([0.5, 0.7]), np.array([0.0, 0.5])
    p_sr = np.ones((1, 2, 2))
    work = np.array([[[1.0, 2.0], [3.0, 4.0]]])
    pred = Diagram(np.array([11.0]), amps, xis, p_sr, measures={"work_per_righting_J": work})
    sim = Diagram(
        np.array([11.0]),
        amps,
        xis,
        p_sr,
        measures={"work_per_righting_J": 1.2 * work, "time_to_right_s": work},
    )
    agr = agreement(pred, sim)
    assert [c.measure for c in agr.efficiency] == ["work_per_righting_J"]
    assert agr.efficiency[0].pearson_r == pytest.approx(1.0)
    assert plot_efficiency_comparison(agr, tmp_path / "e.png").stat().st_size > 0
