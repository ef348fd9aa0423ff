r"""The predicted behaviour diagram: quasi-static P_sr over the (A, ξ) grid, per leg length.

Every cell (leg, A, ξ) runs :data:`reduced.protocol.TRIALS` replicas of the quasi-static
rollout (:mod:`landscape.rollout`) for :data:`reduced.protocol.CYCLES` cycles; replica k
starts from ``perturbation(trial_seed(seed, leg_cm, A, ξ, k))``, exactly as dynamic trial k of
the simulated diagram does. Each replica's γ(t) is counted by
:func:`reduced.protocol.count_rolls` and the cell's P_sr is :func:`reduced.protocol.p_sr` of
the replicas' rolls per cycle. All cells of one leg length run as one batch: each cell's
shapes over one cycle are computed once and serve all its replicas and cycles.

The **minimal righting amplitude** A*(ξ) is the smallest amplitude of the grid whose cell has
:math:`P_\text{sr} \ge` :data:`reduced.protocol.SUCCESS_P_SR` (``None``/NaN when none does).
The **one-shot** strategy is half a cycle (ωt ∈ [0, π]) of the ξ = 0 rolling gait; a replica
succeeds when it rights at least once in it, and its A* uses the fraction of replicas that do.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from landscape.diagram_jobs import cell_rolls, engine_rolls
from landscape.rollout import STEPS_PER_CYCLE
from reduced.engine import Engine
from reduced.errors import InvalidValue
from reduced.model import RobotModel
from reduced.protocol import (
    CYCLES,
    GRID_AMPLITUDES,
    GRID_XIS,
    SUCCESS_P_SR,
    TRIALS,
    p_sr,
)

CSV_HEADER = ("leg_cm", "A_rad", "xi", "replica", "seed", "rolls_per_cycle", "P_sr")
Progress = Callable[[int, int], None]


@dataclass
class Diagram:
    """A predicted behaviour diagram.

    Attributes:
        legs_cm: Leg lengths (L,) [cm].
        amplitudes: Amplitudes A (nA,) [rad], ascending.
        xis: Spatial frequencies ξ (nX,), ascending.
        seeds: Replica seeds (L, nA, nX, R).
        rolls: Signed rolls per cycle of each replica (L, nA, nX, R).
        p_sr: Self-righting probability of each cell (L, nA, nX).
    """

    legs_cm: np.ndarray
    amplitudes: np.ndarray
    xis: np.ndarray
    seeds: np.ndarray
    rolls: np.ndarray
    p_sr: np.ndarray

    def minimal_amplitudes(self) -> np.ndarray:
        """A*(ξ) [rad] per leg (L, nX); NaN where no amplitude of the grid rights."""
        return _first_righting(self.p_sr, self.amplitudes)

    def a_star(self) -> dict[str, dict[str, float | None]]:
        """A*(ξ) as ``{leg_cm: {xi: rad or None}}`` (keys formatted with ``%g``)."""
        table = self.minimal_amplitudes()
        return {
            f"{leg:g}": {
                f"{xi:g}": None if math.isnan(a) else float(a)
                for xi, a in zip(self.xis, row, strict=True)
            }
            for leg, row in zip(self.legs_cm, table, strict=True)
        }

    def cells(self) -> list[dict[str, float]]:
        """One ``{leg_cm, A, xi, P_sr}`` record per cell."""
        return [
            {"leg_cm": float(leg), "A": float(a), "xi": float(x), "P_sr": float(self.p_sr[i, j, k])}
            for i, leg in enumerate(self.legs_cm)
            for j, a in enumerate(self.amplitudes)
            for k, x in enumerate(self.xis)
        ]

    def write_csv(self, path: str | Path) -> None:
        """Write the tidy table (one row per replica, header :data:`CSV_HEADER`)."""
        with Path(path).open("w", newline="") as f:
            out = csv.writer(f)
            out.writerow(CSV_HEADER)
            for (i, j, k, r), seed in np.ndenumerate(self.seeds):
                out.writerow(
                    [
                        f"{self.legs_cm[i]:g}",
                        repr(float(self.amplitudes[j])),
                        f"{self.xis[k]:g}",
                        r,
                        int(seed),
                        repr(float(self.rolls[i, j, k, r])),
                        repr(float(self.p_sr[i, j, k])),
                    ]
                )


def _first_righting(p: np.ndarray, amplitudes: np.ndarray) -> np.ndarray:
    """Smallest amplitude along axis −2 of ``p`` with P_sr ≥ SUCCESS_P_SR, NaN if none."""
    ok = p >= SUCCESS_P_SR
    a = np.where(ok, amplitudes[:, None], np.inf).min(axis=-2)
    return np.where(np.isfinite(a), a, np.nan)


def _grid(values: Sequence[float] | np.ndarray, name: str, minimum: float | None) -> np.ndarray:
    grid = np.unique(np.asarray(values, dtype=float))
    if grid.size == 0 or not np.isfinite(grid).all():
        raise InvalidValue(name, values, "must be a non-empty list of finite numbers")
    if minimum is not None and grid[0] < minimum:
        raise InvalidValue(name, float(grid[0]), f"must be ≥ {minimum}")
    return grid


def _cells(
    model: RobotModel,
    leg_cm: float,
    cells: Sequence[tuple[float, float]],
    replicas: int,
    seed: int,
    cycles: float,
    steps_per_cycle: int,
    progress: Progress | None,
    engine: Engine | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Seeds (C, R) and signed rolls per cycle (C, R) of the replicas of cells (A, ξ)."""
    if engine is None:
        return cell_rolls(model, leg_cm, cells, replicas, seed, cycles, steps_per_cycle, progress)
    s, r = engine_rolls(
        engine, [(leg_cm, model)], cells, replicas, seed, cycles, steps_per_cycle, progress
    )
    return s[0], r[0]


def predict_diagram(
    robots: Sequence[tuple[float, RobotModel]],
    amplitudes: Sequence[float] | np.ndarray = GRID_AMPLITUDES,
    xis: Sequence[float] | np.ndarray = GRID_XIS,
    replicas: int = TRIALS,
    seed: int = 0,
    cycles: float = CYCLES,
    steps_per_cycle: int = STEPS_PER_CYCLE,
    progress: Progress | None = None,
    engine: Engine | None = None,
) -> Diagram:
    """The predicted diagram of each robot (leg_cm [cm], model) over amplitudes × ξ.

    Args:
        robots: (leg length [cm] used for the seeds and the tables, model) pairs.
        amplitudes: Amplitudes A [rad] (≥ 0; sorted and deduplicated).
        xis: Spatial frequencies ξ (sorted and deduplicated).
        replicas: Replicas per cell (≥ 1).
        seed: Base seed of :func:`reduced.protocol.trial_seed`.
        cycles: Gait cycles per replica.
        steps_per_cycle: Shapes per cycle of the rollout.
        progress: Called as ``progress(done, total)`` (time steps over all leg lengths; cells
            with an engine).
        engine: Run the cells as chunked jobs on this engine (e.g. a Dask cluster) instead of
            one batch per leg in this process; the same rows either way.
    """
    amps = _grid(amplitudes, "amplitudes", 0.0)
    grid_xi = _grid(xis, "xis", None)
    if isinstance(replicas, bool) or int(replicas) != replicas or replicas < 1:
        raise InvalidValue("replicas", replicas, "must be an integer ≥ 1")
    if not robots:
        raise InvalidValue("robots", robots, "need at least one robot")
    legs = np.array([leg for leg, _ in robots], dtype=float)
    cells = [(float(a), float(x)) for a in amps for x in grid_xi]
    shape = (len(legs), len(amps), len(grid_xi), int(replicas))
    if engine is not None:
        seeds, rolls = engine_rolls(
            engine, robots, cells, int(replicas), seed, cycles, steps_per_cycle, progress
        )
        seeds, rolls = seeds.reshape(shape), rolls.reshape(shape)
    else:
        seeds, rolls = np.zeros(shape, dtype=np.int64), np.zeros(shape)
        for i, (leg, model) in enumerate(robots):
            report = None
            if progress is not None:

                def report(done: int, total: int, i: int = i) -> None:
                    progress(i * total + done, len(robots) * total)

            s, r = _cells(model, leg, cells, int(replicas), seed, cycles, steps_per_cycle, report)
            seeds[i], rolls[i] = s.reshape(shape[1:]), r.reshape(shape[1:])
    p = np.apply_along_axis(p_sr, -1, rolls)
    return Diagram(legs, amps, grid_xi, seeds, rolls, p)


def minimal_righting_amplitude(
    model: RobotModel,
    xi: float,
    amplitudes: Sequence[float] | np.ndarray = GRID_AMPLITUDES,
    replicas: int = TRIALS,
    seed: int = 0,
    leg_cm: float | None = None,
    steps_per_cycle: int = STEPS_PER_CYCLE,
) -> float | None:
    """A*(ξ) [rad]: the smallest amplitude whose cell rights (P_sr ≥ SUCCESS_P_SR), or None.

    ``leg_cm`` (for the replicas' seeds) defaults to the model's leg length (0 for a URDF).
    """
    leg = model.leg_cm if leg_cm is None else float(leg_cm)
    d = predict_diagram([(leg, model)], amplitudes, [xi], replicas, seed, CYCLES, steps_per_cycle)
    a = float(d.minimal_amplitudes()[0, 0])
    return None if math.isnan(a) else a


def one_shot_minimal_amplitude(
    model: RobotModel,
    leg_cm: float,
    amplitudes: Sequence[float] | np.ndarray = GRID_AMPLITUDES,
    replicas: int = TRIALS,
    seed: int = 0,
    steps_per_cycle: int = STEPS_PER_CYCLE,
    progress: Progress | None = None,
    engine: Engine | None = None,
) -> float | None:
    """A* [rad] of the one-shot strategy (half a cycle of ξ = 0): the smallest amplitude at
    which at least :data:`SUCCESS_P_SR` of the replicas right once, or None."""
    amps = _grid(amplitudes, "amplitudes", 0.0)
    cells = [(float(a), 0.0) for a in amps]
    _, rolls = _cells(model, leg_cm, cells, replicas, seed, 0.5, steps_per_cycle, progress, engine)
    frac = np.mean(rolls != 0, axis=1)
    a = float(_first_righting(frac[:, None], amps)[0])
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
    amplitudes: Sequence[float] | np.ndarray = GRID_AMPLITUDES,
    xis: Sequence[float] | np.ndarray = GRID_XIS,
    replicas: int = TRIALS,
    seed: int = 0,
    steps_per_cycle: int = STEPS_PER_CYCLE,
    progress: Progress | None = None,
    engine: Engine | None = None,
) -> tuple[DesignChart, Diagram]:
    """The design chart over ``legs_cm`` [cm], and the diagram it was read from.

    Args:
        robot_for_leg: The robot model for a leg length [cm].
        legs_cm: Leg lengths [cm] (≥ 0).
        amplitudes: Amplitudes of the grid [rad].
        xis: ξ values searched for the best ξ.
        replicas: Replicas per cell.
        seed: Base seed.
        steps_per_cycle: Shapes per cycle of the rollout.
        progress: Called as ``progress(done, total)`` over all legs (diagram, then one-shot).
        engine: Run the cells as chunked jobs on this engine (see :func:`predict_diagram`).
    """
    legs = _grid(legs_cm, "legs", 0.0)
    robots = [(float(leg), robot_for_leg(float(leg))) for leg in legs]
    half = None if progress is None else (lambda done, total: progress(done, 2 * total))
    diagram = predict_diagram(
        robots, amplitudes, xis, replicas, seed, CYCLES, steps_per_cycle, half, engine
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
            model, leg, diagram.amplitudes, replicas, seed, steps_per_cycle, report, engine
        )
        one_shot.append(np.nan if a is None else a)
    return DesignChart(legs, np.array(one_shot), best, best_xi), diagram
