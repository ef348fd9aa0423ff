"""P_sr heatmaps: one diagram, or predicted and simulated side by side with the boundary."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from reduced.protocol import SUCCESS_P_SR
from validation.compare import Agreement, Diagram

XI_STEP = 0.1  # width of a lone ξ column in a plot


def _edges(values: np.ndarray, step: float) -> np.ndarray:
    """Cell edges around sorted centres; a single centre gets a cell ``step`` wide."""
    if len(values) == 1:
        return np.array([values[0] - step / 2, values[0] + step / 2])
    mids = (values[1:] + values[:-1]) / 2
    return np.concatenate([[2 * values[0] - mids[0]], mids, [2 * values[-1] - mids[-1]]])


def _heatmap(ax: object, d: Diagram, title: str) -> object:
    A_edges = _edges(d.amplitudes / math.pi * 24, 1.0)  # in units of π/24
    xi_edges = _edges(d.xis, XI_STEP)
    mesh = ax.pcolormesh(
        xi_edges, A_edges, np.ma.masked_invalid(d.p_sr), cmap="viridis", vmin=0.0, vmax=1.0
    )
    ax.set_xlabel("spatial frequency ξ [waves per N lateral joints]")
    ax.set_ylabel("amplitude A [π/24 rad]")
    ax.set_title(title)
    return mesh


def _boundary_line(ax: object, d: Diagram, label: str, style: str) -> None:
    """Lower edge of the minimal righting amplitude's cell, per ξ (a step line)."""
    A = d.amplitudes / math.pi * 24
    edges = _edges(A, 1.0)
    xi_edges = _edges(d.xis, XI_STEP)
    xs, ys = [], []
    for j, i in enumerate(d.boundary()):
        y = edges[-1] if i is None else edges[i]
        xs += [xi_edges[j], xi_edges[j + 1]]
        ys += [y, y]
    from matplotlib import patheffects

    outline = [patheffects.Stroke(linewidth=4.5, foreground="black"), patheffects.Normal()]
    ax.plot(xs, ys, style, lw=2.5, label=label, path_effects=outline)


def plot_diagram(d: Diagram, path: str | Path, title: str) -> Path:
    """One P_sr heatmap with its own boundary; returns the PNG path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.0, 5.0), layout="constrained")
    mesh = _heatmap(ax, d, title)
    _boundary_line(ax, d, f"minimal righting A (P_sr ≥ {SUCCESS_P_SR})", "w-")
    ax.legend(loc="upper right", fontsize=8)
    fig.colorbar(mesh, ax=ax, label="P_sr")
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_comparison(agr: Agreement, path: str | Path) -> Path:
    """Predicted and simulated heatmaps side by side, predicted boundary over both."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(13.0, 5.0), sharey=True, layout="constrained")
    _heatmap(axes[0], agr.predicted, f"predicted (quasi-static), leg {agr.leg_cm:g} cm")
    mesh = _heatmap(axes[1], agr.simulated, f"simulated (PyBullet), leg {agr.leg_cm:g} cm")
    for ax in axes:
        _boundary_line(ax, agr.predicted, "predicted boundary", "w-")
    _boundary_line(axes[1], agr.simulated, "simulated boundary", "r--")
    for ax in axes:
        ax.legend(loc="upper right", fontsize=8)
    offset = agr.mean_abs_offset()
    fig.suptitle(
        f"leg {agr.leg_cm:g} cm: same class in {100 * agr.same_class:.0f}% of {agr.cells} cells, "
        f"mean |boundary offset| {offset:.2f} grid steps"
    )
    fig.colorbar(mesh, ax=axes, label="P_sr")
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_sidewind(curves: list[dict], a_lat: float, a_vert: float, path: str | Path) -> Path:
    """Lateral displacement per cycle against ξ, one line per leg length; returns the path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.0, 4.5), layout="constrained")
    for leg in sorted({c["leg_cm"] for c in curves}):
        mine = sorted((c for c in curves if c["leg_cm"] == leg), key=lambda c: c["xi"])
        ax.plot(
            [c["xi"] for c in mine],
            [c["lateral_bl_per_cycle"] for c in mine],
            "o-",
            label="limbless" if leg == 0 else f"legs {leg:g} cm",
        )
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.set_xlabel("spatial frequency ξ [waves per N lateral joints]")
    ax.set_ylabel("lateral CoM displacement [body lengths / cycle]")
    ax.set_title(f"sidewinding from upright, A_lat = {a_lat:.3f} rad, A_vert = {a_vert:.3f} rad")
    ax.legend()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
