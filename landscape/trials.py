"""The protocol's trials of diagram cells as quasi-static rollouts, in-process or as engine jobs.

Trial k of a cell starts from the perturbation :meth:`reduced.protocol.Protocol.perturbations`
draws for it — the same one dynamic trial k of that cell uses. Rollouts of different trials do
not interact (each advances on its own, :mod:`landscape.rollout`), so a job that holds a chunk
of cells gives bit for bit the rows the whole batch gives, whichever worker runs it.
:func:`cell_rolls` is the computation itself, used alike in-process and on the workers.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from landscape.rollout import STEPS_PER_CYCLE, Rollout, rollouts
from reduced.diagram.table import TRIAL_MEASURES
from reduced.model.robot import RobotModel
from reduced.protocol import Cell, Protocol
from reduced.run.engine import Engine

CELLS_PER_JOB = 48  # cells per engine job: a job's fixed cost is then small against its work

Progress = Callable[[int, int], None]


def trial_rollouts(
    model: RobotModel,
    gaits: Sequence[object],
    cells: Sequence[Cell],
    protocol: Protocol,
    steps_per_cycle: int = STEPS_PER_CYCLE,
    progress: Progress | None = None,
) -> tuple[list[list[int]], list[list[Rollout]]]:
    """The protocol's trials of each gait, in one :func:`landscape.rollout.rollouts` batch.

    Trial k of gait i is perturbed as trial k of ``cells[i]`` (the cell gives the seeds; the
    gait may be any gait, e.g. an optimiser's family member standing for that cell).

    Returns:
        Seeds and rollouts, each indexed [gait][trial].
    """
    seeds = [protocol.seeds(cell) for cell in cells]
    perts = [protocol.perturbations(cell) for cell in cells]
    if not gaits:
        return seeds, []
    runs = rollouts(
        model,
        list(gaits),
        perts,
        protocol.cycles,
        steps_per_cycle,
        progress,
        protocol.start,
        protocol.start_phase,
    )
    return seeds, runs


@dataclass
class CellTrials:
    """The trials of cells: seeds (..., R), signed rolls per cycle (..., R) and, when asked
    for, their :data:`reduced.diagram.table.TRIAL_MEASURES` (..., R, M)
    (:mod:`landscape.efficiency`)."""

    seeds: np.ndarray
    rolls: np.ndarray
    measures: np.ndarray | None = None


def cell_rolls(
    model: RobotModel,
    cells: Sequence[Cell],
    protocol: Protocol,
    steps_per_cycle: int = STEPS_PER_CYCLE,
    progress: Progress | None = None,
    efficiency: bool = False,
) -> CellTrials:
    """Seeds (C, R), signed rolls per cycle (C, R) and, with ``efficiency``, the predicted
    measures (C, R, M) of the trials of each cell."""
    gaits = [protocol.gait(cell) for cell in cells]
    seeds, runs = trial_rollouts(model, gaits, cells, protocol, steps_per_cycle, progress)
    rolls = np.array([[r.count.rolls_per_cycle for r in cell] for cell in runs], dtype=float)
    shape = (len(cells), protocol.trials)
    measures = None
    if efficiency:
        from landscape.efficiency import cell_measures

        perts = [protocol.perturbations(cell) for cell in cells]
        measures = cell_measures(model, gaits, perts, runs)
    return CellTrials(
        np.array(seeds, dtype=np.int64).reshape(shape), rolls.reshape(shape), measures
    )


@dataclass(frozen=True)
class CellsJob:
    """Cells ``start … start + len(cells)`` of robot ``robot`` (picklable: the model travels).

    Attributes:
        robot: Index of the robot in the diagram.
        start: Index of the first cell in the robot's cell list.
        model: The robot.
        cells: The cells.
        protocol: How they are run.
        steps_per_cycle: Shapes per cycle of the rollout.
    """

    robot: int
    start: int
    model: RobotModel
    cells: tuple[Cell, ...]
    protocol: Protocol
    steps_per_cycle: int
    efficiency: bool = False


def run_cells_job(job: CellsJob) -> tuple[int, int, CellTrials]:
    """(robot, start, the trials of the job's cells) of one job."""
    trials = cell_rolls(
        job.model, job.cells, job.protocol, job.steps_per_cycle, efficiency=job.efficiency
    )
    return job.robot, job.start, trials


def engine_rolls(
    engine: Engine,
    models: Sequence[RobotModel],
    cells: Sequence[Sequence[Cell]],
    protocol: Protocol,
    steps_per_cycle: int = STEPS_PER_CYCLE,
    progress: Progress | None = None,
    cells_per_job: int = CELLS_PER_JOB,
    efficiency: bool = False,
) -> CellTrials:
    """The trials (L, C, R) of every robot's cells, chunked through ``engine``.

    ``cells[i]`` are the cells of ``models[i]`` (all robots the same number of cells);
    ``progress(done, total)`` counts finished cells. A job that fails raises its error.
    """
    jobs = [
        CellsJob(
            i,
            start,
            model,
            tuple(mine[start : start + cells_per_job]),
            protocol,
            steps_per_cycle,
            efficiency,
        )
        for i, (model, mine) in enumerate(zip(models, cells, strict=True))
        for start in range(0, len(mine), cells_per_job)
    ]
    total = sum(len(mine) for mine in cells)
    shape = (len(models), len(cells[0]) if cells else 0, protocol.trials)
    out = CellTrials(np.zeros(shape, dtype=np.int64), np.zeros(shape))
    if efficiency:
        out.measures = np.zeros((*shape, len(TRIAL_MEASURES)))
    done = 0
    for i, start, part in engine.map_unordered(run_cells_job, jobs):
        at = slice(start, start + len(part.seeds))
        out.seeds[i, at], out.rolls[i, at] = part.seeds, part.rolls
        if out.measures is not None:
            out.measures[i, at] = part.measures
        done += len(part.seeds)
        if progress is not None:
            progress(done, total)
    return out
