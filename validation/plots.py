"""Validation plots: simulated and compared P_sr heatmaps (reduced.heatmap), sidewinding."""

from __future__ import annotations

from pathlib import Path

from reduced.diagram import Diagram
from reduced.heatmap import save_comparison, save_heatmap
from validation.compare import Agreement


def plot_diagram(d: Diagram, leg_cm: float, path: str | Path) -> Path:
    """The simulated P_sr heatmap of one leg with its own boundary; returns the PNG path."""
    return save_heatmap(d, d.index(leg_cm), path, f"simulated P_sr (PyBullet), legs {leg_cm:g} cm")


def plot_comparison(agr: Agreement, path: str | Path) -> Path:
    """Predicted and simulated heatmaps side by side, predicted boundary over both."""
    offset = agr.mean_abs_offset()
    title = (
        f"legs {agr.leg_cm:g} cm: same class in {100 * agr.same_class:.0f}% of {agr.cells} "
        f"cells, mean |boundary offset| {offset:.2f} grid steps"
    )
    return save_comparison(agr.predicted, agr.simulated, agr.leg_cm, path, title)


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
