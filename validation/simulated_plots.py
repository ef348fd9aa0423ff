"""Validation plots: simulated and compared P_sr heatmaps and the simulated efficiency maps
(reduced.diagram.heatmap), sidewinding."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from reduced.diagram.heatmap import save_comparison, save_efficiency_maps, save_heatmap
from reduced.diagram.table import Diagram
from validation.compare import Agreement


def plot_diagram(d: Diagram, leg_cm: float, path: str | Path) -> Path:
    """The simulated P_sr heatmap of one leg with its own boundary; returns the PNG path."""
    return save_heatmap(d, d.index(leg_cm), path, f"simulated P_sr (PyBullet), legs {leg_cm:g} cm")


NO_RIGHTING = "run, no valid trial righted"
UNMEASURED = "run, no valid trial righted or run before the effort measures"


def plot_efficiency(d: Diagram, leg_cm: float, out_dir: str | Path) -> list[Path]:
    """The simulated efficiency maps of one leg
    (:func:`reduced.diagram.heatmap.save_efficiency_maps`,
    e.g. ``work_leg11cm.png``), each with the P_sr boundary; their paths.

    The grey cells' legend says :data:`NO_RIGHTING`, or :data:`UNMEASURED` when some cell that
    was run has no median work (its trials were journaled before the measures existed).
    """
    index = d.index(leg_cm)
    nan = np.full(d.p_sr.shape[1:], np.nan)
    work = d.measures["work_J"][index] if "work_J" in d.measures else nan
    unmeasured = (np.isfinite(d.p_sr[index]) & ~np.isfinite(work)).any()
    blank = UNMEASURED if unmeasured else NO_RIGHTING
    return save_efficiency_maps(d, index, out_dir, "simulated (PyBullet, median)", blank)


def plot_comparison(agr: Agreement, path: str | Path) -> Path:
    """Predicted and simulated heatmaps side by side, predicted boundary over both."""
    offset = agr.mean_abs_offset()
    title = (
        f"legs {agr.leg_cm:g} cm: same class in {100 * agr.same_class:.0f}% of {agr.cells} "
        f"cells, mean |boundary offset| {offset:.2f} grid steps"
    )
    return save_comparison(agr.predicted, agr.simulated, agr.leg_cm, path, title)


# per measure: what the axes say
_EFFICIENCY_AXES = {
    "work_per_righting_J": "median work per righting [J]",
    "time_to_right_s": "median time to right [s]",
}


def plot_efficiency_comparison(agr: Agreement, path: str | Path) -> Path:
    """Simulated against predicted per-cell medians, one panel per measure of
    ``agr.efficiency``, with the line y = x and the correlations; returns the path."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(5.0 * len(agr.efficiency), 4.6), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, len(agr.efficiency)))
    for ax, c in zip(axes, agr.efficiency, strict=True):
        ax.scatter(c.predicted, c.simulated, s=18, alpha=0.7)
        both = np.concatenate([c.predicted, c.simulated])
        if len(both):
            lo, hi = float(both.min()), float(both.max())
            ax.plot([lo, hi], [lo, hi], "k--", lw=1, label="simulated = predicted")
            ax.legend(fontsize=8, loc="upper left")
        what = _EFFICIENCY_AXES.get(c.measure, c.measure)
        ax.set_xlabel(f"predicted (quasi-static) {what}")
        ax.set_ylabel(f"simulated (PyBullet) {what}")
        ax.set_title(
            f"{len(c.predicted)} cells: Pearson r {c.pearson_r:.2f}, "
            f"Spearman ρ {c.spearman_rho:.2f}",
            fontsize=10,
        )
        ax.grid(alpha=0.3)
    fig.suptitle(f"Efficiency, predicted vs simulated, legs {agr.leg_cm:g} cm")
    path = Path(path)
    fig.savefig(path, dpi=110)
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
