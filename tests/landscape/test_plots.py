"""The plots of ``landscape compute``: what the straight-body landscape draws."""

from __future__ import annotations

import matplotlib.pyplot as plt
import pytest

from landscape.barrier import straight
from landscape.plots import _mountain_pass
from reduced.model.robot import RobotModel

ATOL_MJ = 1e-9  # [mJ] a line drawn at an energy


@pytest.mark.parametrize("robot", ["limbless", "legged"])
def test_mountain_pass_is_drawn_at_the_saddle_energy(robot: str, request) -> None:
    """The pass is a horizontal line at U_saddle whose label gives U_saddle and ΔU in mJ."""
    model: RobotModel = request.getfixturevalue(robot)
    shape = straight(model)
    b = shape.barrier
    fig, ax = plt.subplots()
    try:
        _mountain_pass(ax, shape)
        (line,) = [ln for ln in ax.lines if ln.get_label().startswith("mountain pass")]
        label = line.get_label()
        assert list(line.get_ydata()) == pytest.approx([b.saddle_J * 1e3] * 2, abs=ATOL_MJ)
    finally:
        plt.close(fig)
    assert f"U = {b.saddle_J * 1e3:.1f} mJ" in label
    assert f"ΔU = {b.barrier_J * 1e3:.1f} mJ" in label
