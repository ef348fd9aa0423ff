"""The plots of landscape compute drawn by a forked process."""

from __future__ import annotations

import math
import multiprocessing as mp
from pathlib import Path

import pytest

from landscape import plot_process
from landscape.compute import compute
from landscape.outputs import write_outputs
from landscape.plot_process import PlotError, PlotProcess
from reduced.gait import Gait

PNGS = ["straight_landscape.png", "gait_landscape.png", "energy_map.png", "barrier_phase.png"]


@pytest.fixture(scope="module")
def report(limbless):
    return compute(limbless, Gait.two_wave(math.pi / 4, 0.0), 8, 2000)


@pytest.mark.parametrize("fork", [True, False])
def test_the_plots_are_the_same_drawn_apart_or_here(
    report, tmp_path: Path, monkeypatch, fork
) -> None:
    """Drawn by the child (or here, where processes cannot be forked) the four PNGs are
    written, with the files of the report, and equal those drawn in this process."""
    if not fork:
        monkeypatch.setattr(plot_process.mp, "get_all_start_methods", lambda: ["spawn"])
    with PlotProcess() as plots:
        assert (plots._proc is not None) == fork
        paths = write_outputs(report, tmp_path / "apart", plots)
    here = write_outputs(report, tmp_path / "here")
    assert [p.name for p in paths] == [p.name for p in here]
    assert [p.name for p in paths][-4:] == PNGS
    for a, b in zip(paths, here, strict=True):
        assert a.read_bytes() == b.read_bytes(), a.name


def test_a_failure_in_the_child_is_one_error(report, tmp_path: Path) -> None:
    """A folder the child cannot write to: a PlotError naming the cause."""
    blocked = tmp_path / "file"
    blocked.write_text("not a folder")
    with PlotProcess() as plots, pytest.raises(PlotError, match="Error"):
        plots.start(report, blocked)
        plots.wait()


def test_the_child_stops_when_the_computation_fails() -> None:
    """Leaving the context before handing a report over ends the waiting child."""
    with pytest.raises(RuntimeError), PlotProcess() as plots:
        child = plots._proc
        raise RuntimeError("the computation failed")
    assert child is None or not child.is_alive()
    assert "fork" not in mp.get_all_start_methods() or child is not None
