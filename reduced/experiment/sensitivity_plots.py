"""The figures of a sensitivity study (either side): A*(ξ) overlays and the tornado chart.

The overlay of a parameter draws, per leg length, the minimal righting amplitude A*(ξ) of
each value as one curve, amplitude across [deg] and ξ up like the heatmaps
(:mod:`reduced.diagram.heatmap`), the baseline as a wide grey line underneath; a ξ where a value
does not right leaves a gap. The tornado chart ranks the parameters by the mean |boundary shift|
(grid steps of A) over their values, one bar per leg length.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from reduced.diagram.heatmap import A_STEP, XI_STEP
from reduced.experiment.params import label as value_label
from reduced.experiment.sensitivity import Sensitivity

STYLES = ("-", "--", "-.", ":")
MARKERS = ("o", "s", "^", "D", "v", "P", "X")


def _pyplot() -> object:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _curve(a_star: dict[str, float | None]) -> tuple[np.ndarray, np.ndarray]:
    """(A* [deg] with NaN gaps, ξ) of an ``{"<xi>": rad or None}`` table."""
    xis = np.array([float(x) for x in a_star])
    deg = np.array([math.nan if a is None else math.degrees(a) for a in a_star.values()])
    return deg, xis


def plot_overlay(study: Sensitivity, param: str, path: str | Path, side: str) -> Path:
    """A*(ξ) of every value of ``param`` (one panel per leg length) written to ``path``."""
    plt = _pyplot()
    legs = [
        leg
        for leg in study.baseline
        if any(e.param == param and e.leg_cm == leg for e in study.entries)
    ]
    fig, axes = plt.subplots(
        1, max(len(legs), 1), figsize=(5.2 * max(len(legs), 1), 4.6), squeeze=False, sharey=True
    )
    grid_deg = np.degrees(study.grid.amplitudes)
    width = math.degrees(A_STEP)
    for ax, leg in zip(axes[0], legs, strict=False):
        deg, xis = _curve(study.baselines()[list(study.baseline).index(leg)]["A_star"])
        ax.plot(
            deg,
            xis,
            color="0.75",
            lw=7,
            marker="o",
            ms=13,
            solid_capstyle="round",
            label="baseline",
            zorder=1,
        )
        mine = [r for r in study.results() if r["param"] == param and r["leg_cm"] == leg]
        for n, r in enumerate(mine):
            deg, xis = _curve(r["A_star"])
            label = value_label(param, _value(r["value"]))
            ax.plot(
                deg,
                xis,
                ls=STYLES[n % len(STYLES)],
                marker=MARKERS[n % len(MARKERS)],
                lw=2.2 - 1.2 * n / max(len(mine), 1),
                ms=7 - 4 * n / max(len(mine), 1),
                label=f"{param} = {label}",
                zorder=2 + n,
            )
        ax.set_xlim(grid_deg.min() - width / 2, grid_deg.max() + width / 2)
        ax.set_ylim(min(study.grid.xis) - XI_STEP / 2, max(study.grid.xis) + XI_STEP / 2)
        ax.set_xticks(
            grid_deg if len(grid_deg) <= 13 else grid_deg[:: math.ceil(len(grid_deg) / 13)]
        )
        ax.set_xticklabels([f"{t:g}" for t in ax.get_xticks()], fontsize=8)
        ax.grid(alpha=0.3)
        ax.set_xlabel("minimal righting amplitude A* [deg]")
        ax.set_title(f"leg {leg:g} cm", fontsize=10)
        ax.legend(fontsize=7, loc="best")
    axes[0][0].set_ylabel("spatial frequency ξ [waves per N lateral joints]")
    fig.suptitle(f"{side} A*(ξ) against {param} (gaps: no amplitude rights)", fontsize=11)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _value(json_value: object) -> object:
    """A JSON parameter value back to what :func:`reduced.experiment.params.label` takes."""
    if json_value == "all":
        return None
    return tuple(json_value) if isinstance(json_value, list) else json_value


def plot_tornado(study: Sensitivity, path: str | Path, side: str) -> Path:
    """Mean |boundary shift| [grid steps of A] per parameter and leg length, largest on top."""
    plt = _pyplot()
    table = study.tornado()
    legs = sorted({leg for per in table.values() for leg in per}, key=float)
    order = sorted(table, key=lambda p: max((v or 0.0 for v in table[p].values()), default=0.0))
    fig, ax = plt.subplots(figsize=(7.5, 1.2 + 0.55 * len(order) * max(len(legs), 1) / 2 + 0.6))
    height = 0.8 / max(len(legs), 1)
    colours = ("tab:blue", "tab:orange", "tab:green", "tab:red")
    for n, leg in enumerate(legs):
        ys = np.arange(len(order)) + (n - (len(legs) - 1) / 2) * height
        values = [table[p].get(leg) for p in order]
        ax.barh(
            ys,
            [v or 0.0 for v in values],
            height=height * 0.9,
            color=colours[n % len(colours)],
            label=f"leg {leg} cm",
        )
        for y, v, p in zip(ys, values, order, strict=True):
            text = (
                "not studied"
                if leg not in table[p]
                else "no shift defined"
                if v is None
                else f"{v:.2f}"
            )
            ax.text((v or 0.0) + 0.02, y, f"leg {leg} cm: {text}", va="center", fontsize=7)
    ax.set_yticks(np.arange(len(order)))
    ax.set_yticklabels(order)
    top = max((v or 0.0 for per in table.values() for v in per.values()), default=0.0)
    ax.set_xlim(0, max(1.0, top * 1.25))
    ax.set_xlabel("mean |boundary shift| over values and ξ [grid steps of A]")
    ax.set_title(f"{side} sensitivity of the minimal righting amplitude", fontsize=11)
    ax.legend(fontsize=8, loc="lower right")
    ax.grid(axis="x", alpha=0.3)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_study(study: Sensitivity, out: Path, side: str) -> list[Path]:
    """Every figure of the study in ``out``: one overlay per parameter, then the tornado."""
    paths = [
        plot_overlay(study, p.name, out / f"overlay_{_slug(p.name)}.png", side)
        for p in study.params
        if any(e.param == p.name for e in study.entries)
    ]
    return [*paths, plot_tornado(study, out / "tornado.png", side)]


def _slug(name: str) -> str:
    return name.replace(".", "_")
