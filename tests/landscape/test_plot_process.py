"""The plots of landscape compute and landscape diagram drawn by forked processes."""

from __future__ import annotations

import math
import multiprocessing as mp
import os
import signal
import time
from functools import partial
from pathlib import Path

import numpy as np
import pytest

from landscape import plot_process
from landscape.compute import compute
from landscape.diagram import DesignChart, predict_diagram
from landscape.outputs import write_diagram, write_outputs
from landscape.plot_process import PlotError, PlotProcess
from reduced.diagram.table import Diagram
from reduced.gait import Gait
from reduced.protocol import Grid, Protocol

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


FORK = "fork" in mp.get_all_start_methods()


def _mark(index: int, out: Path) -> Path:
    """A 'plot' that records which process drew it."""
    path = out / f"{index}-{os.getpid()}.txt"
    path.write_text("drawn")
    return path


def _fail() -> Path:
    raise ValueError("no such colour map")


@pytest.mark.skipif(not FORK, reason="processes cannot be forked here")
def test_the_plots_are_shared_among_processes_in_order(tmp_path: Path, monkeypatch) -> None:
    """With three CPUs, seven plots are drawn by three processes (every third each) and their
    paths come back in the order of the tasks."""
    monkeypatch.setattr(plot_process, "cpu_count", lambda: 3)
    tasks = [partial(_mark, i, tmp_path) for i in range(7)]
    drawn = plot_process._draw_shared(tasks)
    assert [Path(p).name.split("-")[0] for p in drawn] == [str(i) for i in range(7)]
    pids = [Path(p).stem.split("-")[1] for p in drawn]
    assert len(set(pids)) == 3
    assert pids[0] == pids[3] == pids[6] == str(os.getpid())


@pytest.mark.skipif(not FORK, reason="processes cannot be forked here")
def test_a_failure_in_a_helper_is_one_error(tmp_path: Path, monkeypatch) -> None:
    """A plot that fails in a helper process: a PlotError naming its cause."""
    monkeypatch.setattr(plot_process, "cpu_count", lambda: 2)
    with pytest.raises(PlotError, match="ValueError: no such colour map"):
        plot_process._draw_shared([partial(_mark, 0, tmp_path), _fail])


@pytest.fixture(scope="module")
def diagram(limbless, legged) -> Diagram:
    """A small predicted diagram of both reference legs, with its efficiency measures."""
    proto = Protocol(trials=2)
    grid = Grid((math.pi / 6, math.pi / 3), (0.0, 0.5))
    robots = [(0.0, limbless), (11.0, legged)]
    return predict_diagram(robots, grid, proto, steps_per_cycle=48, efficiency=True)


def test_the_diagram_pictures_are_the_same_drawn_apart_or_here(diagram, tmp_path: Path) -> None:
    """The heatmaps, the design chart and the efficiency maps drawn by the plotting processes
    are the files drawn in this process, listed in the same order (meta.json last)."""
    chart = DesignChart(
        np.array([0.0, 11.0]), np.array([0.5, np.nan]), np.array([0.5, 1.0]), np.array([0, 0.5])
    )
    summary = {"robot": "reference"}
    with PlotProcess("landscape.diagram_plots") as plots:
        apart = write_diagram(
            tmp_path / "apart", diagram, summary, chart=chart, efficiency=True, plots=plots
        )
    here = write_diagram(tmp_path / "here", diagram, summary, chart=chart, efficiency=True)
    names = [Path(p).name for p in here]
    assert [Path(p).name for p in apart] == names
    assert names[:3] == ["diagram.csv", "heatmap_leg0cm.png", "heatmap_leg11cm.png"]
    assert names[3:5] == ["design_chart.csv", "design_chart.png"]
    assert names[5:] == [
        "work_leg0cm.png", "time_leg0cm.png", "work_leg11cm.png", "time_leg11cm.png", "meta.json"
    ]  # fmt: skip
    for a, b in zip(apart[:-1], here[:-1], strict=True):
        assert Path(a).read_bytes() == Path(b).read_bytes(), Path(a).name


def _wait_until_ignored(pid: int, sig: int, timeout: float = 60.0) -> None:
    """Wait until process ``pid`` ignores ``sig`` (its status's SigIgn mask, Linux)."""
    status = Path(f"/proc/{pid}/status")
    if not status.exists():
        pytest.skip("no /proc to read a process's signal mask")
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        mask = next(line for line in status.read_text().splitlines() if line.startswith("SigIgn"))
        if int(mask.split()[1], 16) >> (sig - 1) & 1:
            return
        time.sleep(0.01)
    pytest.fail(f"process {pid} never ignored signal {sig}")


@pytest.mark.skipif(not FORK, reason="processes cannot be forked here")
def test_an_interrupt_is_left_to_the_parent(report, tmp_path: Path) -> None:
    """Ctrl-C reaches the whole process group: the child ignores it (the parent, interrupted
    too, stops it) and, if the parent goes on, draws as asked."""
    with PlotProcess() as plots:
        _wait_until_ignored(plots._proc.pid, signal.SIGINT)
        os.kill(plots._proc.pid, signal.SIGINT)
        paths = write_outputs(report, tmp_path, plots)
    assert [p.name for p in paths][-4:] == PNGS and all(p.exists() for p in paths)


@pytest.mark.skipif(not FORK, reason="processes cannot be forked here")
def test_a_child_whose_parent_ends_without_a_result_ends_quietly() -> None:
    """The parent's end of the pipe closed before any result: the child ends by itself, with
    exit status 0."""
    plots = PlotProcess()
    plots._conn.close()
    plots._proc.join(timeout=60)
    assert plots._proc.exitcode == 0
