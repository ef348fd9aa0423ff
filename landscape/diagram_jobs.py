"""The predicted diagram's replicas as independent jobs, for a :class:`reduced.engine.Engine`.

A job is a chunk of cells (A, ξ) of one robot: its replicas' seeds are
``trial_seed(seed, leg_cm, A, ξ, k)`` and their rollouts do not interact (each replica
advances on its own, :mod:`landscape.rollout`), so a chunk gives bit for bit the rows the whole
batch gives, whichever worker runs it. :func:`cell_rolls` is the computation itself, used
alike in-process and on the workers.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from landscape.rollout import STEPS_PER_CYCLE, Rollout, rollouts
from reduced.engine import Engine
from reduced.gait import Gait
from reduced.model import RobotModel
from reduced.protocol import CYCLES, perturbation, trial_seed

CELLS_PER_JOB = 48  # cells (A, ξ) per job; per cell 1.4× the cost of a 192-cell batch (8: 4×)


def replica_rollouts(
    model: RobotModel,
    gaits: Sequence[object],
    cells: Sequence[tuple[float, float]],
    leg_cm: float,
    replicas: int,
    seed: int,
    cycles: float = CYCLES,
    steps_per_cycle: int = STEPS_PER_CYCLE,
    progress: Callable[[int, int], None] | None = None,
) -> tuple[list[list[int]], list[list[Rollout]]]:
    """The protocol's replicas of each gait, in one :func:`landscape.rollout.rollouts` batch.

    Replica k of gait i is perturbed by ``perturbation(trial_seed(seed, leg_cm, A_i, ξ_i, k))``
    with (A_i, ξ_i) = ``cells[i]``, exactly as dynamic trial k of that cell.

    Returns:
        Seeds and rollouts, each indexed [gait][replica].
    """
    seeds = [[trial_seed(seed, leg_cm, a, x, k) for k in range(replicas)] for a, x in cells]
    perts = [[perturbation(s) for s in row] for row in seeds]
    runs = rollouts(model, list(gaits), perts, cycles, steps_per_cycle, progress) if gaits else []
    return seeds, runs


def cell_rolls(
    model: RobotModel,
    leg_cm: float,
    cells: Sequence[tuple[float, float]],
    replicas: int,
    seed: int,
    cycles: float,
    steps_per_cycle: int,
    progress: Callable[[int, int], None] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Seeds (C, R) and signed rolls per cycle (C, R) of the replicas of cells (A [rad], ξ)."""
    gaits = [Gait.two_wave(a, x) for a, x in cells]
    seeds, runs = replica_rollouts(
        model, gaits, cells, leg_cm, replicas, seed, cycles, steps_per_cycle, progress
    )
    rolls = np.array([[r.count.rolls_per_cycle for r in cell] for cell in runs], dtype=float)
    shape = (len(cells), replicas)
    return np.array(seeds, dtype=np.int64).reshape(shape), rolls.reshape(shape)


@dataclass(frozen=True)
class CellsJob:
    """Cells ``start … start + len(cells)`` of robot ``robot`` (picklable: the model travels).

    Attributes:
        robot: Index of the robot in the diagram.
        start: Index of the first cell in the robot's cell list.
        model: The robot.
        leg_cm: Leg length label [cm] (enters the seeds).
        cells: (A [rad], ξ) of each cell.
        replicas: Replicas per cell.
        seed: Base seed.
        cycles: Gait cycles.
        steps_per_cycle: Shapes per cycle of the rollout.
    """

    robot: int
    start: int
    model: RobotModel
    leg_cm: float
    cells: tuple[tuple[float, float], ...]
    replicas: int
    seed: int
    cycles: float
    steps_per_cycle: int


def run_cells_job(job: CellsJob) -> tuple[int, int, np.ndarray, np.ndarray]:
    """(robot, start, seeds (C, R), rolls per cycle (C, R)) of one job."""
    seeds, rolls = cell_rolls(
        job.model,
        job.leg_cm,
        job.cells,
        job.replicas,
        job.seed,
        job.cycles,
        job.steps_per_cycle,
    )
    return job.robot, job.start, seeds, rolls


def engine_rolls(
    engine: Engine,
    robots: Sequence[tuple[float, RobotModel]],
    cells: Sequence[tuple[float, float]],
    replicas: int,
    seed: int,
    cycles: float,
    steps_per_cycle: int,
    progress: Callable[[int, int], None] | None = None,
    cells_per_job: int = CELLS_PER_JOB,
) -> tuple[np.ndarray, np.ndarray]:
    """Seeds and rolls per cycle (L, C, R) of every robot's cells, chunked through ``engine``.

    ``progress(done, total)`` counts finished cells. A job that fails raises its error.
    """
    jobs = [
        CellsJob(
            i,
            start,
            model,
            float(leg),
            tuple(cells[start : start + cells_per_job]),
            replicas,
            seed,
            cycles,
            steps_per_cycle,
        )
        for i, (leg, model) in enumerate(robots)
        for start in range(0, len(cells), cells_per_job)
    ]
    shape = (len(robots), len(cells), replicas)
    seeds, rolls = np.zeros(shape, dtype=np.int64), np.zeros(shape)
    done = 0
    for i, start, s, r in engine.map_unordered(run_cells_job, jobs):
        seeds[i, start : start + len(s)], rolls[i, start : start + len(r)] = s, r
        done += len(s)
        if progress is not None:
            progress(done, len(robots) * len(cells))
    return seeds, rolls
