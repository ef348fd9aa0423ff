"""Pictures of the predicted diagram: P_sr heatmaps (reduced.diagram.heatmap) and the design
chart.

This module imports matplotlib and the diagram's table only (not the rollout), so that a
plotting process (:mod:`landscape.plot_process`) forked before the computation loads no more
than it draws with.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.figure import Figure

from reduced.diagram.heatmap import save_efficiency_maps, save_heatmap
from reduced.diagram.table import Diagram

if TYPE_CHECKING:
    from landscape.diagram import DesignChart


def plot_tasks(
    diagram: Diagram, out: Path, chart: DesignChart | None = None, efficiency: bool = False
) -> list[Callable[[], Path | list[Path]]]:
    """The pictures of ``landscape diagram`` into ``out`` (:mod:`landscape.outputs`), each a
    call that draws one (or one leg's efficiency maps) and returns its path(s): the heatmap
    of every leg, the design chart with ``chart``, the efficiency maps with ``efficiency``."""
    tasks: list[Callable[[], Path | list[Path]]] = [
        partial(plot_heatmap, diagram, i, out / f"heatmap_leg{leg:g}cm.png")
        for i, leg in enumerate(diagram.legs_cm)
    ]
    if chart is not None:
        tasks.append(partial(plot_design_chart, chart, out / "design_chart.png"))
    if efficiency:
        tasks += [partial(plot_efficiency, diagram, i, out) for i in range(len(diagram.legs_cm))]
    return tasks


def plot_heatmap(diagram: Diagram, index: int, path: str | Path) -> Path:
    """Predicted P_sr of leg ``diagram.legs_cm[index]`` with A*(ξ) as a boundary; PNG."""
    leg = diagram.legs_cm[index]
    title = f"Predicted self-righting (quasi-static), legs {leg:g} cm, {diagram.trials} trials"
    return save_heatmap(diagram, index, path, title)


def plot_efficiency(diagram: Diagram, index: int, out_dir: str | Path) -> list[Path]:
    """Predicted work per righting and time to right of leg ``index`` (the cells' medians,
    ``work_leg<L>cm.png``, ``time_leg<L>cm.png``); their paths."""
    side = "predicted (quasi-static, median)"
    return save_efficiency_maps(diagram, index, out_dir, side, "no trial righted")


def plot_design_chart(chart: DesignChart, path: str | Path) -> Path:
    """A* [deg] versus leg length [cm] for the one-shot gait and the best ξ; the PNG's path."""
    fig = Figure(figsize=(7.0, 4.5), dpi=110)
    ax = fig.subplots()
    ax.plot(chart.legs_cm, np.degrees(chart.one_shot), "o-", label="one-shot (½ cycle, ξ = 0)")
    ax.plot(chart.legs_cm, np.degrees(chart.best), "s-", label="best ξ (3 cycles)")
    for leg, a, xi in zip(chart.legs_cm, chart.best, chart.best_xi, strict=True):
        if not math.isnan(a):
            ax.annotate(
                f"ξ={xi:g}",
                (leg, math.degrees(a)),
                textcoords="offset points",
                xytext=(0, -14),
                ha="center",
                fontsize=7,
            )
    ax.set_xlabel("leg length [cm]")
    ax.set_ylabel("minimal righting amplitude A* [deg]")
    ax.set_title("Design chart (quasi-static prediction; missing point = no grid amplitude rights)")
    ax.set_ylim(bottom=0.0)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path)
    return Path(path)
