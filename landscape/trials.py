"""The protocol's trials of diagram cells as quasi-static rollouts, in-process or as engine jobs.

Trial k of a cell starts from the perturbation :meth:`reduced.protocol.Protocol.perturbations`
draws for it — the same one dynamic trial k of that cell uses. Rollouts of different trials do
not interact (each advances on its own, :mod:`landscape.rollout`), so a job that holds a chunk
of cells gives bit for bit the rows the whole batch gives, whichever worker runs it.
:func:`cell_rolls` is the computation itself, used alike in-process and on the workers.

On an engine, the cells travel in the one job shape, :class:`reduced.run.job.Job` (the robot
as its reference, a chunk of cells, the protocol, :class:`RolloutSettings` as config). Local
workers are forked from this process at the first job, after each robot's first cell ran
here: they start with the robots, Numba's compiler, the compiled kernels and SciPy's hull
(about 0.5 s of CPU that each would otherwise spend again), and take as long as the two
threads of the in-process rollout (``landscape diagram --leg 0 --leg 11``: 1.37 s on two
workers, 1.33 s in this process, medians of 7 under load 2 on the 2-CPU development machine).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from landscape.rollout import Rollout, rollouts
from landscape.rollout_settings import STEPS_PER_CYCLE, RolloutSettings
from reduced.diagram.table import TRIAL_MEASURES
from reduced.model.robot import RobotModel
from reduced.protocol import Cell, Perturbation, Protocol
from reduced.run.engine import Engine, EngineError
from reduced.run.job import Job, RobotRef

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
    perts = [protocol.perturbations(cell) for cell in cells]
    return _seeds(perts), _rollouts(model, gaits, perts, protocol, steps_per_cycle, progress)


def _seeds(perts: Sequence[Sequence[Perturbation]]) -> list[list[int]]:
    """The seeds the perturbations were drawn from (each cell's list, trial 0 first)."""
    return [[p.seed for p in mine] for mine in perts]


def _rollouts(
    model: RobotModel,
    gaits: Sequence[object],
    perts: Sequence[Sequence[Perturbation]],
    protocol: Protocol,
    steps_per_cycle: int,
    progress: Progress | None,
) -> list[list[Rollout]]:
    if not gaits:
        return []
    return rollouts(
        model,
        list(gaits),
        perts,
        protocol.cycles,
        steps_per_cycle=steps_per_cycle,
        progress=progress,
        start=protocol.start,
        start_phase=protocol.start_phase,
    )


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
    perts = [protocol.perturbations(cell) for cell in cells]  # each trial's seed drawn once
    runs = _rollouts(model, gaits, perts, protocol, steps_per_cycle, progress)
    rolls = np.array([[r.count.rolls_per_cycle for r in cell] for cell in runs], dtype=float)
    shape = (len(cells), protocol.trials)
    measures = None
    if efficiency:
        from landscape.efficiency import cell_measures

        measures = cell_measures(model, gaits, perts, runs)
    seeds = np.array(_seeds(perts), dtype=np.int64).reshape(shape)
    return CellTrials(seeds, rolls.reshape(shape), measures)


def run_cells_job(job: Job[RolloutSettings]) -> CellTrials:
    """The trials of one job's cells (its robot built once per worker process,
    :meth:`reduced.run.job.RobotRef.model`)."""
    settings = RolloutSettings() if job.config is None else job.config
    return cell_rolls(
        job.robot.model(),
        job.cells,
        job.protocol,
        settings.steps_per_cycle,
        efficiency=settings.efficiency,
    )


def engine_rolls(
    engine: Engine,
    models: Sequence[RobotModel],
    cells: Sequence[Sequence[Cell]],
    protocol: Protocol,
    steps_per_cycle: int = STEPS_PER_CYCLE,
    *,
    progress: Progress | None = None,
    cells_per_job: int = CELLS_PER_JOB,
    efficiency: bool = False,
) -> CellTrials:
    """The trials (L, C, R) of every robot's cells, chunked through ``engine``.

    ``cells[i]`` are the cells of ``models[i]`` (all robots the same number of cells); each
    job is a :class:`reduced.run.job.Job` of up to ``cells_per_job`` cells whose config is the
    :class:`~landscape.rollout_settings.RolloutSettings`. ``progress(done, total)`` counts
    finished cells. A job that fails raises its error.
    """
    settings = RolloutSettings(steps_per_cycle, efficiency)
    # With workers forked at the first job, each robot's first cell runs here first: it loads
    # Numba's compiler, the rollout's compiled kernels and the robot's extreme points (SciPy's
    # hull), which the workers then start with instead of each loading them again.
    here = 1 if engine.forks else 0
    total = sum(len(mine) for mine in cells)
    shape = (len(models), len(cells[0]) if cells else 0, protocol.trials)
    out = CellTrials(np.zeros(shape, dtype=np.int64), np.zeros(shape))
    if efficiency:
        out.measures = np.zeros((*shape, len(TRIAL_MEASURES)))
    done = 0

    def store(part: CellTrials, at: list[tuple[int, int]]) -> None:
        nonlocal done
        for i, start in at:
            rows = slice(start, start + len(part.seeds))
            out.seeds[i, rows], out.rolls[i, rows] = part.seeds, part.rolls
            if out.measures is not None:
                out.measures[i, rows] = part.measures
            done += len(part.seeds)
        if progress is not None:
            progress(done, total)

    places: dict[Job[RolloutSettings], list[tuple[int, int]]] = {}  # job → (robot, first cell)
    for i, (model, mine) in enumerate(zip(models, cells, strict=True)):
        robot = RobotRef.of(model)
        if here and mine:
            store(run_cells_job(Job(robot, (mine[0],), protocol, settings)), [(i, 0)])
        for start in range(here, len(mine), cells_per_job):
            job = Job(robot, tuple(mine[start : start + cells_per_job]), protocol, settings)
            places.setdefault(job, []).append((i, start))
    for outcome in engine.outcomes(run_cells_job, places):
        if not outcome.ok:
            raise outcome.exception or EngineError(outcome.error)
        store(outcome.result, places[outcome.job])
    return out
