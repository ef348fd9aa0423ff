"""PNG plots of ``landscape compute``: U(γ), the roll × pitch map, the barrier along the gait."""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import partial
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from landscape.barrier import ShapeAnalysis, barrier_path
from landscape.compute import LandscapeReport
from landscape.rest import roll_pitch

MARKERS = {
    "upright": ("o", "tab:green"),
    "inverted": ("v", "tab:red"),
    "side": ("s", "tab:orange"),
    "end": ("D", "tab:purple"),
}
DPI = 120


def _margins(**overrides: float) -> dict[str, float]:
    """Fixed subplot margins (figure fractions): a layout engine measures every text twice
    per figure and made the plots the slowest part of ``landscape compute``."""
    return {"left": 0.1, "right": 0.97, "bottom": 0.12, "top": 0.9, **overrides}


def _rest_markers(ax: Axes, shape: ShapeAnalysis, pitch_axis: bool) -> None:
    seen = set()
    for s in shape.states:
        if s.kind == "end" and not pitch_axis:
            continue  # standing on an end is far off the pitch-relaxed curve
        marker, colour = MARKERS[s.kind]
        y = s.pitch_rad if pitch_axis else s.energy_J * 1e3
        rolls = [s.roll_rad]
        if abs(abs(s.roll_rad) - math.pi) < 1e-6:
            rolls.append(-s.roll_rad)  # γ = ±π is one orientation: draw it at both edges
        for k, roll in enumerate(rolls):
            label = None if s.kind in seen or k else f"rest: {s.kind}"
            ax.plot(roll, y, marker, color=colour, mec="k", ms=8, label=label, clip_on=False)
        seen.add(s.kind)


def _title(report: LandscapeReport) -> str:
    model = report.model
    robot = "user robot" if model.leg_length is None else f"legs {model.leg_cm:g} cm"
    return f"{robot}, m = {report.model.total_mass * 1000:.0f} g"


def _mountain_pass(ax: Axes, shape: ShapeAnalysis) -> None:
    """The mountain pass at the saddle's energy U_s, and the barrier ΔU up to it from the start
    rest state, drawn at the saddle's roll."""
    b = shape.barrier
    saddle, start = b.saddle_J * 1e3, b.start.energy_J * 1e3
    roll, _ = roll_pitch(b.saddle_up, shape.frame)
    ax.axhline(
        saddle,
        color="tab:blue",
        ls="--",
        label=f"mountain pass: U = {saddle:.1f} mJ, barrier ΔU = {b.barrier_J * 1e3:.1f} mJ",
    )
    ax.plot(roll, saddle, "X", color="tab:cyan", mec="k", ms=10, label="saddle")
    ax.axhline(start, color="tab:gray", ls=":", lw=1)
    ax.annotate(
        "",
        xy=(roll, saddle),
        xytext=(roll, start),
        arrowprops={"arrowstyle": "<->", "color": "tab:blue"},
    )
    ax.annotate("ΔU", (roll, (saddle + start) / 2), xytext=(4, 0), textcoords="offset points")


def plot_straight(report: LandscapeReport, path: Path) -> None:
    """U(γ) of the straight body with pitch relaxed, its rest states and mountain pass."""
    prof, st = report.straight_profile, report.straight
    fig = Figure(figsize=(7, 4.6))
    ax = fig.subplots(gridspec_kw=_margins(bottom=0.3, top=0.9))
    ax.plot(prof.gamma, prof.energy_J * 1e3, "k-", label="U(γ), pitch relaxed")
    _rest_markers(ax, st, pitch_axis=False)
    if st.barrier.start is not None and st.barrier.target is not None:
        _mountain_pass(ax, st)
    ax.set_xlabel("roll γ [rad]  (0 upright, ±π inverted; states standing on an end omitted)")
    ax.set_ylabel("potential energy U [mJ]")
    ax.set_xticks(np.linspace(-math.pi, math.pi, 5), ["−π", "−π/2", "0", "π/2", "π"])
    ax.set_title(f"Straight body: U(γ) — {_title(report)}")
    ax.legend(fontsize=8, loc="upper center", ncol=3, bbox_to_anchor=(0.5, -0.2))
    fig.savefig(path, dpi=DPI)


def plot_gait(report: LandscapeReport, path: Path) -> None:
    """U(γ) (pitch relaxed) over gait phase × roll, with the rest states at each phase."""
    energy = np.array([p.energy_J for p in report.profiles]) * 1e3
    gamma = report.profiles[0].gamma
    fig = Figure(figsize=(7, 4.5))
    ax = fig.subplots(gridspec_kw=_margins(top=0.86))
    step = gamma[1] - gamma[0]
    dphase = report.phases[1] - report.phases[0] if len(report.phases) > 1 else 2 * math.pi
    im = ax.imshow(
        energy,
        origin="lower",
        aspect="auto",
        cmap="viridis",
        extent=(gamma[0], gamma[-1] + step, 0, report.phases[-1] + dphase),
    )
    fig.colorbar(im, ax=ax, label="U(γ), pitch relaxed [mJ]")
    at: dict[str, tuple[list[float], list[float]]] = {}  # one artist per kind, first-seen order
    for ph, a in zip(report.phases, report.shapes, strict=True):
        for s in a.states:
            if s.kind in ("upright", "inverted", "side"):
                rolls, phases = at.setdefault(s.kind, ([], []))
                rolls.append(s.roll_rad)
                phases.append(ph + dphase / 2)
    for kind, (rolls, phases) in at.items():
        marker, colour = MARKERS[kind]
        ax.plot(rolls, phases, marker, color=colour, ms=3, ls="none", label=f"rest: {kind}")
    ax.set_xlabel("roll γ [rad]")
    ax.set_ylabel("gait phase ωt [rad]")
    g = report.gait
    ax.set_title(
        f"U(γ) along the gait A = {g.A_lat:.3f} rad, ξ = {g.xi:g} — {_title(report)}", fontsize=9
    )
    ax.legend(fontsize=8, loc="upper right")
    fig.savefig(path, dpi=DPI)


def _split_wraps(gamma: np.ndarray, pitch: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    cut = np.flatnonzero(np.abs(np.diff(gamma)) > math.pi) + 1
    return list(zip(np.split(gamma, cut), np.split(pitch, cut), strict=True))


def plot_map(report: LandscapeReport, path: Path) -> None:
    """The straight body's U over roll × pitch with rest states, saddle and barrier path."""
    emap, st = report.straight_map, report.straight
    fig = Figure(figsize=(7.5, 4.5))
    ax = fig.subplots(gridspec_kw=_margins())
    pcm = ax.pcolormesh(
        emap.gamma, emap.pitch, emap.energy_J * 1e3, shading="nearest", cmap="viridis"
    )
    fig.colorbar(pcm, ax=ax, label="U [mJ]")
    ax.contour(emap.gamma, emap.pitch, emap.energy_J * 1e3, levels=15, colors="w", linewidths=0.4)
    _rest_markers(ax, st, pitch_axis=True)
    b = st.barrier
    if b.start is not None and b.target is not None:
        g, p = roll_pitch(barrier_path(st.graph, b), st.frame)
        for k, (gs, ps) in enumerate(_split_wraps(g, p)):
            ax.plot(gs, ps, "-", color="magenta", lw=2, label="barrier path" if k == 0 else None)
        sg, sp = roll_pitch(b.saddle_up, st.frame)
        ax.plot(
            sg,
            sp,
            "X",
            color="tab:cyan",
            mec="k",
            ms=11,
            label=f"saddle ({b.saddle_J * 1e3:.1f} mJ)",
        )
    ax.set_xlim(-math.pi, math.pi)
    ax.set_xlabel("roll γ [rad]")
    ax.set_ylabel("pitch θ [rad]")
    ax.set_title(f"Straight body: U(γ, θ) — {_title(report)}")
    ax.legend(fontsize=7, loc="lower right", framealpha=0.8)
    fig.savefig(path, dpi=DPI)


def plot_barrier(report: LandscapeReport, path: Path) -> None:
    """Barrier inverted → upright versus gait phase, with its minimum."""
    gb = report.barriers
    fig = Figure(figsize=(7, 4))
    ax = fig.subplots(gridspec_kw=_margins(top=0.86))
    finite = np.where(np.isfinite(gb.barrier_J), gb.barrier_J, np.nan)
    ax.plot(gb.phase, finite * 1e3, "k.-", label="mountain-pass barrier")
    none = ~np.isfinite(gb.barrier_J)
    if none.any():
        top = np.nanmax(finite) * 1.08e3 if np.isfinite(finite).any() else 1.0
        ax.plot(
            gb.phase[none],
            np.full(none.sum(), top),
            "^",
            color="tab:gray",
            label="no upright rest state (barrier ∞, drawn at the top)",
        )
    ax.plot(
        gb.min_phase_rad,
        gb.min_barrier_J * 1e3,
        "o",
        color="tab:red",
        label=f"min {gb.min_barrier_J * 1e3:.1f} mJ at ωt = {gb.min_phase_rad:.3f} rad",
    )
    straight_b = report.straight.barrier.barrier_J
    if math.isfinite(straight_b):
        ax.axhline(
            straight_b * 1e3,
            color="tab:blue",
            ls="--",
            label=f"straight body {straight_b * 1e3:.1f} mJ",
        )
    ax.set_xlabel("gait phase ωt [rad]")
    ax.set_ylabel("barrier inverted → upright [mJ]")
    g = report.gait
    ax.set_title(
        f"Barrier along the gait A = {g.A_lat:.3f} rad, ξ = {g.xi:g} — {_title(report)}", fontsize=9
    )
    ax.legend(fontsize=8)
    fig.savefig(path, dpi=DPI)


def plot_tasks(report: LandscapeReport, out: Path) -> list[Callable[[], Path]]:
    """The plots of ``landscape compute`` into ``out``, each a call that draws one and returns
    its path (:mod:`landscape.plot_process` shares them among processes)."""
    plots = [
        (plot_straight, "straight_landscape.png"),
        (plot_gait, "gait_landscape.png"),
        (plot_map, "energy_map.png"),
        (plot_barrier, "barrier_phase.png"),
    ]
    return [partial(_drawn, plot, report, out / name) for plot, name in plots]


def _drawn(
    plot: Callable[[LandscapeReport, Path], None], report: LandscapeReport, path: Path
) -> Path:
    plot(report, path)
    return path


def plot_all(report: LandscapeReport, out: Path) -> list[Path]:
    """Every plot of ``landscape compute`` into ``out``, drawn here; returns their paths."""
    return [task() for task in plot_tasks(report, out)]
