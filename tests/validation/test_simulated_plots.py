"""The simulated efficiency maps: their files and what their grey cells are said to be."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from reduced.diagram import heatmap
from reduced.diagram.table import Diagram
from validation import simulated_plots as plots

P_SR = np.array([[[0.0, 1.0]]])  # one leg, one amplitude, two ξ: both cells run


def _diagram(work: list[float]) -> Diagram:
    measures = {
        "work_J": np.array([[work]]),
        "work_per_righting_J": np.array([[[math.nan, 3.0]]]),
        "time_to_right_s": np.array([[[math.nan, 1.5]]]),
    }
    return Diagram(
        np.array([11.0]), np.array([math.pi / 4]), np.array([0.0, 0.5]), P_SR, None, None, measures
    )


@pytest.mark.parametrize(
    ("work", "blank"),
    [([2.0, 3.0], plots.NO_RIGHTING), ([math.nan, 3.0], plots.UNMEASURED)],
    ids=["measured", "older-trials"],
)
def test_efficiency_maps_name_their_grey_cells(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, work: list[float], blank: str
) -> None:
    """Work and time maps are written per leg; their grey cells are those where no valid
    trial righted, or, when a cell run has no work at all, possibly trials from before the
    measures."""
    seen = []
    original = heatmap.save_heatmap

    def spy(*args: object, **kwargs: object) -> Path:
        seen.append(kwargs)
        return original(*args, **kwargs)

    monkeypatch.setattr(heatmap, "save_heatmap", spy)
    paths = plots.plot_efficiency(_diagram(work), 11.0, tmp_path)
    assert [p.name for p in paths] == ["work_leg11cm.png", "time_leg11cm.png"]
    assert all(p.stat().st_size > 0 for p in paths)
    assert [kwargs["blank"] for kwargs in seen] == [blank, blank]
    np.testing.assert_array_equal(seen[1]["values"], [[math.nan, 1.5]])
