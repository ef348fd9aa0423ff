"""The quasi-static trials as engine jobs: the one job shape, the rows of the in-process batch."""

from __future__ import annotations

import math
import pickle
from collections.abc import Callable, Iterable, Iterator

import numpy as np
import pytest

from landscape.rollout_settings import STEPS_PER_CYCLE, RolloutSettings
from landscape.trials import cell_rolls, engine_rolls, run_cells_job
from reduced.errors import InvalidField
from reduced.model.robot import RobotModel
from reduced.protocol import Grid, Protocol
from reduced.run import job as job_module
from reduced.run.engine import LocalEngine, Outcome
from reduced.run.job import Job, RobotRef

PROTO = Protocol(trials=2)
GRID = Grid((math.pi / 6, math.pi / 3), (0.0, 0.5, 1.0))
STEPS = 48  # shapes per cycle: a coarse rollout is enough to compare two ways of running it


class RecordingEngine(LocalEngine):
    """The serial engine, keeping the jobs it was given."""

    def __init__(self) -> None:
        super().__init__(1)
        self.jobs: list[object] = []

    def outcomes(self, fn: Callable, jobs: Iterable) -> Iterator[Outcome]:
        jobs = list(jobs)
        self.jobs += jobs
        return super().outcomes(fn, jobs)


@pytest.mark.parametrize("efficiency", [False, True])
def test_jobs_carry_the_robot_reference_and_give_the_in_process_rows(
    legged: RobotModel, efficiency: bool
) -> None:
    """Each job is a Job of the robot's reference, a chunk of its cells, the protocol and the
    rollout's settings; the chunks together give the seeds, rolls and measures of one
    in-process batch, bit for bit."""
    cells = GRID.cells(11.0)
    engine = RecordingEngine()
    got = engine_rolls(
        engine, [legged], [cells], PROTO, STEPS, cells_per_job=4, efficiency=efficiency
    )
    want = cell_rolls(legged, cells, PROTO, STEPS, efficiency=efficiency)
    assert [len(job.cells) for job in engine.jobs] == [4, 2]
    assert [c for job in engine.jobs for c in job.cells] == list(cells)
    for job in engine.jobs:
        assert isinstance(job, Job) and job.protocol == PROTO
        assert job.robot == RobotRef.of(legged)
        assert job.config == RolloutSettings(STEPS, efficiency)
    np.testing.assert_array_equal(got.seeds[0], want.seeds)
    np.testing.assert_array_equal(got.rolls[0], want.rolls)
    if efficiency:
        np.testing.assert_array_equal(got.measures[0], want.measures)
    else:
        assert got.measures is None


def test_a_worker_rebuilds_the_robot_from_the_job(legged: RobotModel) -> None:
    """A job pickles without its Pinocchio model (a fraction of the URDF's size); in a process
    that has built no robot yet it rebuilds the robot and gives the same rows."""
    cells = tuple(GRID.cells(11.0)[:2])
    job = Job(RobotRef.of(legged), cells, PROTO, RolloutSettings(STEPS))
    text = pickle.dumps(job)
    assert len(text) < len(legged.urdf) / 4
    built = dict(job_module._BUILT)
    job_module._BUILT.clear()
    try:
        rebuilt = run_cells_job(pickle.loads(text))
        assert job_module._BUILT[legged.urdf_sha256] is not legged
    finally:
        job_module._BUILT.clear()
        job_module._BUILT.update(built)
    want = cell_rolls(legged, cells, PROTO, STEPS)
    np.testing.assert_array_equal(rebuilt.rolls, want.rolls)
    np.testing.assert_array_equal(rebuilt.seeds, want.seeds)


def test_two_robots_that_are_one_share_their_jobs(limbless: RobotModel) -> None:
    """The same robot listed twice with the same cells runs each job once, and both rows get
    its trials."""
    cells = GRID.cells(0.0)
    engine = RecordingEngine()
    got = engine_rolls(engine, [limbless, limbless], [cells, cells], PROTO, STEPS, cells_per_job=3)
    assert len(engine.jobs) == 2
    want = cell_rolls(limbless, cells, PROTO, STEPS)
    for row in (0, 1):
        np.testing.assert_array_equal(got.rolls[row], want.rolls)


class ForkingEngine(RecordingEngine):
    """The recording engine, saying that its workers fork at the first job."""

    @property
    def forks(self) -> bool:
        return True


def test_with_forked_workers_each_robots_first_cell_runs_here(
    limbless: RobotModel, legged: RobotModel
) -> None:
    """Before workers fork, each robot's first cell runs in this process (the workers then
    start with the compiled kernels it loaded); the engine gets the other cells, and the rows
    are those of the in-process batches."""
    cells = [GRID.cells(0.0), GRID.cells(11.0)]
    engine = ForkingEngine()
    got = engine_rolls(engine, [limbless, legged], cells, PROTO, STEPS, cells_per_job=3)
    sent = [c for job in engine.jobs for c in job.cells]
    assert sent == [*cells[0][1:], *cells[1][1:]]
    for row, model in enumerate((limbless, legged)):
        want = cell_rolls(model, cells[row], PROTO, STEPS)
        np.testing.assert_array_equal(got.rolls[row], want.rolls)
        np.testing.assert_array_equal(got.seeds[row], want.seeds)


def test_jobs_on_forked_workers_give_the_in_process_rows(limbless: RobotModel) -> None:
    """On two forked worker processes (which start with this process's robot and compiled
    kernels) the rows are the in-process ones."""
    cells = GRID.cells(0.0)
    with LocalEngine(2) as engine:
        got = engine_rolls(engine, [limbless], [cells], PROTO, STEPS, cells_per_job=2)
    want = cell_rolls(limbless, cells, PROTO, STEPS)
    np.testing.assert_array_equal(got.rolls[0], want.rolls)
    np.testing.assert_array_equal(got.seeds[0], want.seeds)


def test_the_settings_default_to_the_rollout_and_are_checked() -> None:
    """The settings' default is the rollout's shapes per cycle without efficiency; a whole
    float is taken as an integer; fewer than 4 shapes or a non-boolean efficiency is refused
    by name."""
    assert RolloutSettings() == RolloutSettings(192, False) and STEPS_PER_CYCLE == 192
    assert RolloutSettings(96.0).steps_per_cycle == 96
    with pytest.raises(InvalidField, match="steps_per_cycle"):
        RolloutSettings(3)
    with pytest.raises(InvalidField, match="efficiency"):
        RolloutSettings(192, "yes")
