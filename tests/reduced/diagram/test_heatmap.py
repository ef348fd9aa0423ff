"""The one heatmap: P_sr tiles, and any per-cell value with its grey cells."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from reduced.diagram.heatmap import BLANK, draw_heatmap, save_heatmap
from reduced.diagram.table import Diagram

P_SR = np.array([[[0.0, 0.5, 1.0], [1.0, 1.0, np.nan]]])  # one leg; one cell not run
VALUES = np.array([[np.nan, 2.0, 3.0], [1.0, 4.0, np.nan]])  # cell (0, 0) run, no value


def _diagram() -> Diagram:
    return Diagram(
        np.array([11.0]), np.array([math.pi / 6, math.pi / 4]), np.array([0, 0.5, 1]), P_SR
    )


@pytest.fixture
def ax() -> object:
    """Fresh matplotlib axes."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots()
    yield axes
    plt.close(fig)


def test_p_sr_tiles_are_the_cells_run_on_the_unit_scale(ax: object) -> None:
    """By default every cell run is a P_sr tile on the 0…1 scale, and nothing is grey."""
    tiles = draw_heatmap(ax, _diagram(), 0, "P_sr")
    assert len(tiles.get_array()) == 5
    assert tiles.get_clim() == (0.0, 1.0)
    assert len(ax.collections) == 1


def test_value_tiles_scale_to_the_values_and_grey_the_cells_without_one(ax: object) -> None:
    """With values, cells holding one are coloured on the values' range; a cell run without a
    value is one grey tile; a cell not run is not drawn."""
    tiles = draw_heatmap(ax, _diagram(), 0, "work", values=VALUES, cmap="plasma", clim=None)
    assert sorted(tiles.get_array()) == [1.0, 2.0, 3.0, 4.0]
    assert tiles.get_clim() == (1.0, 4.0)
    (grey,) = [c for c in ax.collections if c is not tiles]
    assert len(grey.get_paths()) == 1
    np.testing.assert_allclose(grey.get_facecolor()[0][:3], [float(BLANK)] * 3)


def test_value_map_names_its_grey_cells_in_the_legend(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A value map's PNG is written, its legend naming the grey cells."""
    from matplotlib.figure import Figure

    seen = []
    original = Figure.legend

    def spy(fig: Figure, handles: list, labels: list, **kwargs: object) -> object:
        seen.append(labels)
        return original(fig, handles, labels, **kwargs)

    monkeypatch.setattr(Figure, "legend", spy)
    d = _diagram()
    path = save_heatmap(
        d,
        0,
        tmp_path / "w.png",
        "t",
        values=VALUES,
        label="J",
        cmap="plasma",
        clim=None,
        blank="no value",
    )
    assert path.stat().st_size > 0
    assert seen[0][-1] == "no value"
