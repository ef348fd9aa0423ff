r"""The predicted behaviour diagram: quasi-static P_sr over the (A, ξ) grid, per leg length.

Every cell (leg, A, ξ) runs the :class:`reduced.protocol.Protocol`'s trials of the
quasi-static rollout (:mod:`landscape.rollout`); trial k starts from the perturbation the
protocol draws for it, exactly as dynamic trial k of the simulated diagram does. Each trial's
γ(t) is counted by :func:`reduced.protocol.count_rolls` and the cell's P_sr is
:func:`reduced.protocol.p_sr` of the trials' rolls per cycle. All cells of one leg length run as
one batch: each cell's shapes over one cycle are computed once and serve all its trials and
cycles. The result is a :class:`reduced.diagram.table.Diagram`, the type the simulated side makes
too.

The **minimal righting amplitude** A*(ξ) is the smallest amplitude of the grid whose cell has
:math:`P_\text{sr} \ge` :data:`reduced.protocol.SUCCESS_P_SR` (``None``/NaN when none does).
The **one-shot** strategy is half a cycle (ωt ∈ [0, π]) of the ξ = 0 rolling gait; a trial
succeeds when it rights at least once in it, and its A* uses the fraction of trials that do.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from landscape.rollout import STEPS_PER_CYCLE
from landscape.trials import cell_rolls, engine_rolls
from reduced.diagram.table import TRIAL_MEASURES, Diagram, cell_median, first_righting
from reduced.errors import InvalidValue
from reduced.model.limits import check_amplitudes
from reduced.model.robot import RobotModel
from reduced.protocol import FULL_GRID, STANDARD, Cell, Grid, Protocol, p_sr
from reduced.run.engine import Engine

Progress = Callable[[int, int], None]


def predict_diagram(
    robots: Sequence[tuple[float, RobotModel]],
    grid: Grid = FULL_GRID,
    protocol: Protocol = STANDARD,
    engine: Engine | None = None,
    *,
    steps_per_cycle: int = STEPS_PER_CYCLE,
    progress: Progress | None = None,
    efficiency: bool = False,
) -> Diagram:
    """The predicted diagram of each robot (leg_cm [cm], model) over the grid.

    Args:
        robots: (leg length label [cm], used for the seeds and the tables; model) pairs.
        grid: Amplitudes [rad] and ξ of the cells (each within the robot's joint limits).
        protocol: Trials, cycles, seed and perturbation size.
        engine: Run the cells as chunked jobs on this engine (local processes or a Dask
            cluster) instead of one batch per leg in this process; the same rows either way.
        steps_per_cycle: Shapes per cycle of the rollout.
        progress: Called as ``progress(done, total)`` (trials over all leg lengths in
            process; cells with an engine).
        efficiency: Also predict each trial's servo work, peak torque and time to right
            (:mod:`landscape.efficiency`; :attr:`Diagram.trial_measures` and their per-cell
            medians in :attr:`Diagram.measures`).
    """
    if not robots:
        raise InvalidValue("robots", robots, "need at least one robot")
    for _, model in robots:
        check_amplitudes(model, grid.amplitudes, "amplitudes")
    legs = np.array([leg for leg, _ in robots], dtype=float)
    cells = [grid.cells(leg) for leg in legs]
    shape = (len(legs), *grid.shape, protocol.trials)
    if engine is not None:
        models = [model for _, model in robots]
        trials = engine_rolls(
            engine,
            models,
            cells,
            protocol,
            steps_per_cycle,
            progress=progress,
            efficiency=efficiency,
        )
        parts = [trials.seeds, trials.rolls, trials.measures]
    else:
        parts = [[], [], []]
        for i, (_, model) in enumerate(robots):
            report = None
            if progress is not None:

                def report(done: int, total: int, i: int = i) -> None:
                    progress(i * total + done, len(robots) * total)

            mine = cell_rolls(model, cells[i], protocol, steps_per_cycle, report, efficiency)
            for part, value in zip(parts, (mine.seeds, mine.rolls, mine.measures), strict=True):
                part.append(value)
    seeds, rolls = np.reshape(parts[0], shape), np.reshape(parts[1], shape)
    p = np.apply_along_axis(p_sr, -1, rolls)
    per_trial, medians = None, {}
    if efficiency:
        per_trial = np.reshape(parts[2], (*shape, len(TRIAL_MEASURES)))
        medians = {
            name: np.apply_along_axis(lambda v: cell_median(list(v)), -1, per_trial[..., m])
            for m, name in enumerate(TRIAL_MEASURES)
        }
    amps, xis = np.array(grid.amplitudes), np.array(grid.xis)
    return Diagram(legs, amps, xis, p, seeds, rolls, medians, per_trial)


def minimal_righting_amplitude(
    model: RobotModel,
    xi: float,
    amplitudes: Sequence[float] | np.ndarray = FULL_GRID.amplitudes,
    protocol: Protocol = STANDARD,
    *,
    leg_cm: float | None = None,
    steps_per_cycle: int = STEPS_PER_CYCLE,
) -> float | None:
    """A*(ξ) [rad]: the smallest amplitude whose cell rights (P_sr ≥ SUCCESS_P_SR), or None.

    ``leg_cm`` (for the trials' seeds) defaults to the model's leg length (0 for a URDF).
    """
    leg = model.leg_cm if leg_cm is None else float(leg_cm)
    d = predict_diagram(
        [(leg, model)], Grid(tuple(amplitudes), (xi,)), protocol, steps_per_cycle=steps_per_cycle
    )
    a = float(d.minimal_amplitudes()[0, 0])
    return None if math.isnan(a) else a


def one_shot_minimal_amplitude(
    model: RobotModel,
    leg_cm: float,
    amplitudes: Sequence[float] | np.ndarray = FULL_GRID.amplitudes,
    protocol: Protocol = STANDARD,
    engine: Engine | None = None,
    *,
    steps_per_cycle: int = STEPS_PER_CYCLE,
    progress: Progress | None = None,
) -> float | None:
    """A* [rad] of the one-shot strategy (half a cycle of ξ = 0): the smallest amplitude at
    which at least :data:`SUCCESS_P_SR` of the trials right once, or None.

    The protocol's cycles are replaced by ½; its trials, seed and perturbations apply.
    """
    amps = Grid(tuple(amplitudes), (0.0,)).amplitudes
    check_amplitudes(model, amps, "amplitudes")
    cells = [Cell.two_wave(leg_cm, a, 0.0) for a in amps]
    half = replace(protocol, cycles=0.5)
    if engine is None:
        rolls = cell_rolls(model, cells, half, steps_per_cycle, progress).rolls
    else:
        rolls = engine_rolls(
            engine, [model], [cells], half, steps_per_cycle, progress=progress
        ).rolls
        rolls = rolls[0]
    frac = np.mean(rolls != 0, axis=1)
    a = float(first_righting(frac[:, None], np.array(amps))[0])
    return None if math.isnan(a) else a


@dataclass
class DesignChart:
    """Minimal righting amplitude versus leg length.

    Attributes:
        legs_cm: Leg lengths (L,) [cm].
        one_shot: A* of the one-shot strategy (L,) [rad], NaN where none rights.
        best: A* of the best ξ of the grid (L,) [rad], NaN where none rights.
        best_xi: That ξ (L,) (the smallest one on ties), NaN where none rights.
    """

    legs_cm: np.ndarray
    one_shot: np.ndarray
    best: np.ndarray
    best_xi: np.ndarray

    def write_csv(self, path: str | Path) -> None:
        """Write ``leg_cm,A_star_one_shot_rad,A_star_best_rad,best_xi`` (empty = none)."""
        with Path(path).open("w", newline="") as f:
            out = csv.writer(f)
            out.writerow(("leg_cm", "A_star_one_shot_rad", "A_star_best_rad", "best_xi"))
            for row in zip(self.legs_cm, self.one_shot, self.best, self.best_xi, strict=True):
                out.writerow(["" if math.isnan(v) else repr(float(v)) for v in row])

    def records(self) -> list[dict[str, float | None]]:
        """One ``{leg_cm, A_star_one_shot, A_star_best, best_xi}`` record per leg (None = none)."""
        cols = (self.legs_cm, self.one_shot, self.best, self.best_xi)
        names = ("leg_cm", "A_star_one_shot", "A_star_best", "best_xi")
        return [
            {n: None if math.isnan(v) else float(v) for n, v in zip(names, row, strict=True)}
            for row in zip(*cols, strict=True)
        ]


def design_chart(
    robot_for_leg: Callable[[float], RobotModel],
    legs_cm: Sequence[float] | np.ndarray,
    grid: Grid = FULL_GRID,
    protocol: Protocol = STANDARD,
    engine: Engine | None = None,
    *,
    steps_per_cycle: int = STEPS_PER_CYCLE,
    progress: Progress | None = None,
) -> tuple[DesignChart, Diagram]:
    """The design chart over ``legs_cm`` [cm], and the diagram it was read from.

    Args:
        robot_for_leg: The robot model for a leg length [cm].
        legs_cm: Leg lengths [cm] (≥ 0).
        grid: Amplitudes [rad] of the grid and the ξ searched for the best ξ.
        protocol: Trials, cycles, seed and perturbation size (the one-shot uses ½ cycle).
        engine: Run the cells as chunked jobs on this engine (see :func:`predict_diagram`).
        steps_per_cycle: Shapes per cycle of the rollout.
        progress: Called as ``progress(done, total)`` over all legs (diagram, then one-shot).
    """
    legs = np.unique(np.asarray(legs_cm, dtype=float))
    if legs.size == 0 or not np.isfinite(legs).all() or legs[0] < 0:
        raise InvalidValue("legs", legs_cm, "must be a non-empty list of lengths ≥ 0 cm")
    robots = [(float(leg), robot_for_leg(float(leg))) for leg in legs]
    half = None if progress is None else (lambda done, total: progress(done, 2 * total))
    diagram = predict_diagram(
        robots, grid, protocol, engine, steps_per_cycle=steps_per_cycle, progress=half
    )
    a_star = diagram.minimal_amplitudes()
    best = np.nanmin(np.where(np.isnan(a_star), np.inf, a_star), axis=1)
    best = np.where(np.isfinite(best), best, np.nan)
    pick = np.argmax(a_star == best[:, None], axis=1)
    best_xi = np.where(np.isnan(best), np.nan, diagram.xis[pick])
    one_shot = []
    for i, (leg, model) in enumerate(robots):
        report = None
        if progress is not None:

            def report(done: int, total: int, i: int = i) -> None:
                progress(len(robots) * total + i * total + done, 2 * len(robots) * total)

        a = one_shot_minimal_amplitude(
            model, leg, grid.amplitudes, protocol, engine, steps_per_cycle=steps_per_cycle,
            progress=report,
        )  # fmt: skip
        one_shot.append(np.nan if a is None else a)
    return DesignChart(legs, np.array(one_shot), best, best_xi), diagram
