"""The one behaviour-diagram heatmap: amplitude across (degrees, π/24 grid marked), ξ up.

Every P_sr heatmap of the toolkit (predicted, simulated, the comparison) is drawn here, in the
seed paper's orientation and one colour scale (viridis, P_sr from 0 to 1). Only the cells that
were run are drawn, each as a tile one grid step wide (π/24 in A, 0.1 in ξ, or the data's own
finer spacing), so a sparse grid shows its cells and leaves the rest blank. The minimal
righting amplitude A*(ξ) is drawn as a step line along the left edge of its cell.

The same tiles show any other per-cell value (the efficiency maps: work per righting, time to
right) with its own label and colour scale; a cell that was run but has no value (no trial
righted) is then a grey tile (:data:`BLANK`), named in the legend.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from reduced.diagram.table import Diagram
from reduced.protocol import SUCCESS_P_SR

A_STEP = math.pi / 24  # [rad] the protocol grid's amplitude step
XI_STEP = 0.1  # the protocol grid's ξ step
CMAP = "viridis"
BLANK = "0.62"  # grey of a cell that was run but has no value


def _step(values: np.ndarray, default: float) -> float:
    """Tile size: the default grid step, or the data's spacing where it is finer."""
    gaps = np.diff(np.unique(values))
    gaps = gaps[gaps > 1e-12]
    return float(min(default, gaps.min())) if len(gaps) else default


def _pyplot() -> object:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def draw_heatmap(
    ax: object,
    d: Diagram,
    index: int,
    title: str,
    *,
    values: np.ndarray | None = None,
    cmap: str = CMAP,
    clim: tuple[float, float] | None = (0.0, 1.0),
) -> object:
    """Tiles of leg ``index`` on ``ax``; returns the mappable for a colour bar.

    Args:
        ax: Matplotlib axes.
        d: The diagram.
        index: Leg index in ``d``.
        title: Axes title.
        values: Per-cell values (nA, nX) to draw instead of P_sr; a cell with a P_sr but no
            value is drawn grey (:data:`BLANK`).
        cmap: Colour map.
        clim: Colour scale limits; ``None``: the values' range.
    """
    from matplotlib.collections import PolyCollection
    from matplotlib.ticker import FixedLocator

    a_deg = np.degrees(d.amplitudes)
    wa = math.degrees(_step(d.amplitudes, A_STEP))
    hx = _step(d.xis, XI_STEP)
    shown = d.p_sr[index] if values is None else np.asarray(values, dtype=float)
    tiles, colours, blanks = [], [], []
    for j, a in enumerate(a_deg):
        for k, x in enumerate(d.xis):
            v = shown[j, k]
            x0, y0 = a - wa / 2, x - hx / 2
            tile = [(x0, y0), (x0 + wa, y0), (x0 + wa, y0 + hx), (x0, y0 + hx)]
            if np.isfinite(v):
                tiles.append(tile)
                colours.append(v)
            elif np.isfinite(d.p_sr[index, j, k]):
                blanks.append(tile)
    if blanks:
        ax.add_collection(PolyCollection(blanks, facecolors=BLANK, edgecolors="face"))
    tiles_art = PolyCollection(tiles, array=np.array(colours), cmap=cmap, edgecolors="face")
    if clim is None:
        clim = (min(colours), max(colours)) if colours else (0.0, 1.0)
    tiles_art.set_clim(*clim)
    ax.add_collection(tiles_art)
    ax.set_xlim(a_deg.min() - wa / 2, a_deg.max() + wa / 2)
    ax.set_ylim(d.xis.min() - hx / 2, d.xis.max() + hx / 2)
    grid_deg = math.degrees(A_STEP)
    lo, hi = a_deg.min() - wa / 2, a_deg.max() + wa / 2
    ticks = [k * grid_deg for k in range(math.ceil(lo / grid_deg), math.floor(hi / grid_deg) + 1)]
    ax.xaxis.set_minor_locator(FixedLocator([t + grid_deg / 2 for t in ticks]))
    ax.set_xticks(ticks if len(ticks) <= 13 else ticks[:: math.ceil(len(ticks) / 13)])
    ax.set_xticklabels([f"{t:g}" for t in ax.get_xticks()])
    ax.set_xlim(lo, hi)
    ax.tick_params(axis="x", labelsize=8)
    ax.grid(which="minor", axis="x", color="white", alpha=0.25, lw=0.5)
    top = ax.secondary_xaxis("top", functions=(lambda v: v / grid_deg, lambda k: k * grid_deg))
    top.set_xlabel("A [π/24 rad]", fontsize=8)
    top.tick_params(labelsize=7)
    ax.set_xlabel("amplitude A [deg]")
    ax.set_ylabel("spatial frequency ξ [waves per N lateral joints]")
    ax.set_title(title, fontsize=10)
    ax.set_facecolor("0.92")
    return tiles_art


def draw_boundary(ax: object, d: Diagram, index: int, label: str, style: str = "w-") -> None:
    """A*(ξ) of leg ``index`` as a step line on the left edge of its cell; rows where no
    amplitude rights get a marker at the right edge."""
    from matplotlib import patheffects

    wa = math.degrees(_step(d.amplitudes, A_STEP))
    hx = _step(d.xis, XI_STEP)
    a_deg = np.degrees(d.amplitudes)
    right = a_deg.max() + wa / 2
    xs: list[float] = []
    ys: list[float] = []
    none_rows = []
    outline = [patheffects.Stroke(linewidth=4.5, foreground="black"), patheffects.Normal()]
    for k, i in enumerate(d.boundary(index)):
        x = right if i is None else a_deg[i] - wa / 2
        if i is None:
            none_rows.append(d.xis[k])
        if xs and abs(d.xis[k] - d.xis[k - 1] - hx) > 1e-9:  # a gap in ξ: start a new line
            ax.plot(xs, ys, style, lw=2.5, path_effects=outline)
            xs, ys = [], []
        xs += [x, x]
        ys += [d.xis[k] - hx / 2, d.xis[k] + hx / 2]
    ax.plot(xs, ys, style, lw=2.5, label=label, path_effects=outline)
    if none_rows:
        ax.plot(
            np.full(len(none_rows), right),
            none_rows,
            "<",
            color=style[0] if style[0] in "wrkb" else "w",
            mec="black",
            ms=7,
            clip_on=False,
            ls="none",
        )


def _legend(fig: object, ax: object, blank: str | None = None) -> None:
    """The boundary lines' legend below the axes, with the marker's meaning (and the grey
    tiles' when ``blank`` names it)."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles, labels = ax.get_legend_handles_labels()
    none = Line2D([], [], marker="<", ls="none", color="w", mec="black", ms=7)
    handles, labels = [*handles, none], [*labels, "no grid amplitude rights at this ξ"]
    if blank is not None:
        handles, labels = [*handles, Patch(facecolor=BLANK)], [*labels, blank]
    fig.legend(
        handles,
        labels,
        loc="lower center",
        bbox_to_anchor=(0.5, 0.0),
        ncol=len(labels) if blank is None else 2,
        fontsize=8,
    )


# Fixed margins (figure fractions) instead of a layout engine: a layout engine measures every
# text twice per figure, which made the heatmaps the slowest part of a design chart.
_MARGINS = {"left": 0.1, "right": 0.87, "bottom": 0.17, "top": 0.86}
_BAR = (0.89, 0.17, 0.022, 0.69)  # colour bar axes [left, bottom, width, height]


def save_heatmap(
    d: Diagram,
    index: int,
    path: str | Path,
    title: str,
    *,
    values: np.ndarray | None = None,
    label: str = "P_sr",
    cmap: str = CMAP,
    clim: tuple[float, float] | None = (0.0, 1.0),
    blank: str = "run, no value",
) -> Path:
    """One diagram's heatmap of leg ``index`` with its A*(ξ) boundary; returns the PNG path.

    By default the tiles are P_sr; ``values`` (nA, nX) draws another per-cell value with the
    colour bar ``label``, colour map ``cmap`` and scale ``clim`` (``None``: the values'
    range), its grey cells named ``blank`` in the legend (see :func:`draw_heatmap`).
    """
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7.5, 5.6), gridspec_kw=_MARGINS)
    tiles = draw_heatmap(ax, d, index, title, values=values, cmap=cmap, clim=clim)
    draw_boundary(ax, d, index, f"A*(ξ): lowest A with P_sr ≥ {SUCCESS_P_SR}", "w-")
    _legend(fig, ax, None if values is None else blank)
    fig.colorbar(tiles, cax=fig.add_axes(_BAR), label=label)
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


# the efficiency maps: measure (Diagram.measures), file prefix, what it shows, colour bar label
EFFICIENCY_MAPS = (
    ("work_per_righting_J", "work", "work per righting", "median work per righting [J]"),
    ("time_to_right_s", "time", "time to right", "median time to right [s]"),
)


def save_efficiency_maps(
    d: Diagram, index: int, out_dir: str | Path, side: str, blank: str
) -> list[Path]:
    """The efficiency maps of leg ``index`` (:data:`EFFICIENCY_MAPS` of the diagram's per-cell
    medians, ``work_leg<L>cm.png`` and ``time_leg<L>cm.png``), titled "``side`` <what>", each
    with the P_sr boundary and its grey cells named ``blank``; their paths."""
    leg, paths = d.legs_cm[index], []
    nan = np.full(d.p_sr.shape[1:], np.nan)
    for column, prefix, what, label in EFFICIENCY_MAPS:
        values = d.measures[column][index] if column in d.measures else nan
        title = f"{side} {what}, legs {leg:g} cm"
        path = Path(out_dir) / f"{prefix}_leg{leg:g}cm.png"
        paths.append(
            save_heatmap(
                d, index, path, title, values=values, label=label, cmap="plasma", clim=None,
                blank=blank,
            )
        )  # fmt: skip
    return paths


def save_comparison(
    predicted: Diagram, simulated: Diagram, leg_cm: float, path: str | Path, title: str
) -> Path:
    """Predicted and simulated heatmaps of one leg side by side, the predicted boundary over
    both and the simulated one over its own; returns the PNG path."""
    plt = _pyplot()
    ip, isim = predicted.index(leg_cm), simulated.index(leg_cm)
    fig, axes = plt.subplots(1, 2, figsize=(14.0, 5.6), sharey=True, layout="constrained")
    draw_heatmap(axes[0], predicted, ip, f"predicted (quasi-static), legs {leg_cm:g} cm")
    tiles = draw_heatmap(axes[1], simulated, isim, f"simulated (PyBullet), legs {leg_cm:g} cm")
    for ax in axes:
        draw_boundary(ax, predicted, ip, "predicted A*(ξ)", "w-")
    draw_boundary(axes[1], simulated, isim, "simulated A*(ξ)", "r--")
    _legend(fig, axes[1])
    fig.suptitle(title)
    fig.colorbar(tiles, ax=axes, label="P_sr")
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
