"""Pictures of the predicted diagram: P_sr heatmaps with the A*(ξ) boundary, the design chart."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from landscape.diagram import DesignChart, Diagram
from reduced.protocol import SUCCESS_P_SR


def _edges(values: np.ndarray) -> np.ndarray:
    """Cell edges around sorted centres (half-way between neighbours)."""
    if len(values) == 1:
        step = 0.1 if values[0] == 0 else abs(values[0]) * 0.1
        return np.array([values[0] - step, values[0] + step])
    mid = (values[1:] + values[:-1]) / 2.0
    return np.concatenate([[2 * values[0] - mid[0]], mid, [2 * values[-1] - mid[-1]]])


def plot_heatmap(diagram: Diagram, index: int, path: str | Path) -> None:
    """P_sr over (ξ, A) for leg ``diagram.legs_cm[index]`` with A*(ξ) as a boundary; PNG."""
    leg = diagram.legs_cm[index]
    a_deg = np.degrees(diagram.amplitudes)
    x_edges, y_edges = _edges(diagram.xis), _edges(a_deg)
    fig, ax = plt.subplots(figsize=(7.0, 5.4), dpi=110)
    mesh = ax.pcolormesh(
        x_edges, y_edges, diagram.p_sr[index], cmap="viridis", vmin=0.0, vmax=1.0, shading="flat"
    )
    fig.colorbar(mesh, ax=ax, label="predicted $P_{sr}$ (quasi-static)")
    a_star = diagram.minimal_amplitudes()[index]
    lower = np.interp(np.degrees(a_star), a_deg, y_edges[:-1])  # bottom edge of the A* cell
    xs = np.repeat(x_edges, 2)[1:-1]
    ys = np.repeat(np.where(np.isnan(a_star), y_edges[-1], lower), 2)
    ax.plot(xs, ys, color="red", lw=2.0, label=f"A*(ξ): lowest A with $P_{{sr}}$ ≥ {SUCCESS_P_SR}")
    none = np.isnan(a_star)
    if none.any():
        ax.plot(
            diagram.xis[none],
            np.full(none.sum(), y_edges[-1]),
            "rv",
            ms=6,
            clip_on=False,
            label="no righting amplitude",
        )
    ax.set_xlabel("spatial frequency ξ [waves per N lateral joints]")
    ax.set_ylabel("amplitude A [deg]")
    ax.set_title(
        f"Predicted self-righting, legs {leg:g} cm ({diagram.rolls.shape[-1]} replicas)", pad=12
    )
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def plot_design_chart(chart: DesignChart, path: str | Path) -> None:
    """A* [deg] versus leg length [cm] for the one-shot gait and the best ξ; PNG."""
    fig, ax = plt.subplots(figsize=(7.0, 4.5), dpi=110)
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
    plt.close(fig)
