"""Validation plots: simulated and compared P_sr heatmaps and the simulated efficiency maps
(reduced.heatmap), sidewinding."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from reduced.diagram import Diagram
from reduced.heatmap import save_comparison, save_heatmap
from validation.compare import Agreement


def plot_diagram(d: Diagram, leg_cm: float, path: str | Path) -> Path:
    """The simulated P_sr heatmap of one leg with its own boundary; returns the PNG path."""
    return save_heatmap(d, d.index(leg_cm), path, f"simulated P_sr (PyBullet), legs {leg_cm:g} cm")


# the efficiency maps: measure (Diagram.measures), file prefix, what it shows, colour bar label
EFFICIENCY_MAPS = (
    ("work_per_righting_J", "work", "work per righting", "median work per righting [J]"),
    ("time_to_right_s", "time", "time to right", "median time to right [s]"),
)
NO_RIGHTING = "run, no valid trial righted"
UNMEASURED = "run, no valid trial righted or run before the effort measures"


def plot_efficiency(d: Diagram, leg_cm: float, out_dir: str | Path) -> list[Path]:
    """The simulated efficiency maps of one leg (:data:`EFFICIENCY_MAPS`, the diagram's
    per-cell medians, e.g. ``work_leg11cm.png``), each with the P_sr boundary; their paths.

    The grey cells' legend says :data:`NO_RIGHTING`, or :data:`UNMEASURED` when some cell that
    was run has no median work (its trials were journaled before the measures existed).
    """
    index, paths = d.index(leg_cm), []
    nan = np.full(d.p_sr.shape[1:], np.nan)
    work = d.measures["work_J"][index] if "work_J" in d.measures else nan
    unmeasured = (np.isfinite(d.p_sr[index]) & ~np.isfinite(work)).any()
    blank = UNMEASURED if unmeasured else NO_RIGHTING
    for column, prefix, what, label in EFFICIENCY_MAPS:
        values = d.measures[column][index] if column in d.measures else nan
        title = f"simulated {what} (PyBullet, median), legs {leg_cm:g} cm"
        path = Path(out_dir) / f"{prefix}_leg{leg_cm:g}cm.png"
        paths.append(save_heatmap(d, index, path, title, values, label, "plasma", None, blank))
    return paths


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
