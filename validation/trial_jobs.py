"""One PyBullet trial as a job of the one job shape, and the row it leaves in a journal.

A trial job is a :class:`reduced.run.job.Job` of one cell whose config is a
:class:`TrialConfig`: the simulation settings, which of the cell's trials it is (k), the start
(inverted, or upright for sidewinding), and what a study adds (a saved gait played instead of
the cell's two-wave gait, an extra initial roll, a per-joint phase jitter). Trial k's seed and
perturbation are those :class:`reduced.protocol.Protocol` gives it — the same definition as the
quasi-static trials — so a trial is a pure function of its job, whichever worker runs it. The
robot travels as a :class:`reduced.run.job.RobotRef`; each worker process builds it and its
:class:`~validation.sim.Simulator` once and reuses them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace

from reduced.experiment.robustness import JitteredGait, jitter_offsets
from reduced.gait import GaitLike
from reduced.joint_waves import JointWaves
from reduced.model.robot import RobotModel
from reduced.protocol import Cell, Perturbation, Protocol, perturbation, trial_seed
from reduced.run.job import Job, RobotRef
from validation.sim import SimConfig, Simulator
from validation.state import Trial
from validation.store import FAILED, TrialRow


@dataclass(frozen=True)
class TrialConfig:
    """The simulator's side of one trial job.

    Attributes:
        sim: Simulation settings.
        trial: Trial index k in the cell.
        inverted: Inverted start (the protocol's) or upright (sidewinding).
        waves: A saved gait to play at the protocol's period instead of the cell's two-wave
            gait (the cell then only labels and seeds the trial).
        roll_extra: Roll added to the trial's seeded roll offset [rad] (a margin's axis).
        phase_jitter: Amplitude J of the per-joint phase jitter [rad]
            (:func:`reduced.experiment.robustness.jitter_offsets`; a margin's axis).
    """

    sim: SimConfig = field(default_factory=SimConfig)
    trial: int = 0
    inverted: bool = True
    waves: JointWaves | None = None
    roll_extra: float = 0.0  # [rad]
    phase_jitter: float = 0.0  # [rad]


TrialJob = Job[TrialConfig]  # one trial: Job(robot, (cell,), protocol, TrialConfig(...))


def trial_seed_of(job: TrialJob) -> int:
    """The trial's own seed (:func:`reduced.protocol.trial_seed` of its cell and index)."""
    cell = job.cells[0]
    return trial_seed(job.protocol.seed, cell.leg_cm, cell.A_lat, cell.xi, job.config.trial)


def trial_gait(job: TrialJob, n_joints: int) -> GaitLike:
    """The gait the trial plays (its saved gait, or the cell's), with its phase jitter."""
    cfg = job.config
    if cfg.waves is not None:
        gait: GaitLike = replace(cfg.waves, period=job.protocol.period)
    else:
        gait = job.protocol.gait(job.cells[0])
    if cfg.phase_jitter == 0.0:
        return gait
    offsets = jitter_offsets(trial_seed_of(job), n_joints, cfg.phase_jitter)
    return JitteredGait(**{f.name: getattr(gait, f.name) for f in fields(gait)}, offsets=offsets)


def trial_perturbation(job: TrialJob) -> Perturbation:
    """The trial's seeded perturbation, its roll offset increased by the job's extra roll."""
    pert = perturbation(trial_seed_of(job), job.protocol.perturbation_scale)
    if job.config.roll_extra == 0.0:
        return pert
    return replace(pert, roll_offset=pert.roll_offset + job.config.roll_extra)


def cell_jobs(
    model: RobotModel,
    cell: Cell,
    protocol: Protocol,
    config: SimConfig | None = None,
    *,
    inverted: bool = True,
    waves: JointWaves | None = None,
) -> list[TrialJob]:
    """The protocol's trial jobs of one cell, trial 0 first (``waves``: a saved gait played
    instead of the cell's)."""
    robot, sim = RobotRef.of(model), config or SimConfig()
    return [
        Job(robot, (cell,), protocol, TrialConfig(sim, k, inverted, waves))
        for k in range(protocol.trials)
    ]


_WORKER: dict[tuple[str, SimConfig], Simulator] = {}


def simulator(job: TrialJob) -> Simulator:
    """This process's simulator for the job's robot and settings (one client, reused)."""
    key = (job.robot.urdf_sha256, job.config.sim)
    if key not in _WORKER:
        for sim in _WORKER.values():
            sim.close()
        _WORKER.clear()
        _WORKER[key] = Simulator(job.robot.model(), job.config.sim)
    return _WORKER[key]


def run_job(job: TrialJob) -> TrialRow:
    """Run one trial and return its stored row (deterministic in ``job``)."""
    sim = simulator(job)
    trial = sim.trial(
        trial_gait(job, sim.model.n_joints),
        trial_perturbation(job),
        job.protocol.cycles,
        job.config.inverted,
        start=job.protocol.start,
        start_phase=job.protocol.start_phase,
    )
    return trial_row(job, trial)


def _identity(job: TrialJob) -> dict[str, float | int]:
    """The fields that name a trial in its row: the cell (leg [cm], A [rad], ξ), k, seed."""
    cell = job.cells[0]
    return {
        "leg_cm": float(cell.leg_cm),
        "A_rad": float(cell.A_lat),
        "xi": float(cell.xi),
        "trial": job.config.trial,
        "seed": trial_seed_of(job),
    }


def trial_row(job: TrialJob, trial: Trial) -> TrialRow:
    """The stored row of a finished trial."""
    count = trial.count
    return TrialRow(
        **_identity(job),
        rolls_per_cycle=trial.rolls_per_cycle,
        rightings=0 if count is None else count.rightings,
        valid=trial.valid,
        health=trial.health.reason,
        lateral_bl_per_cycle=trial.lateral_bl_per_cycle,
        displacement_bl_per_cycle=trial.displacement_bl_per_cycle,
        tracking_error_rad=trial.tracking_error,
        settle_s=trial.settle_time,
        steps=trial.steps,
        wall_s=trial.wall_time,
        time_to_right_s=trial.time_to_right_s,
        work_J=trial.work_J,
        work_to_right_J=trial.work_to_right_J,
        peak_torque_Nm=trial.peak_torque_Nm,
        work_per_righting_J=trial.work_per_righting_J,
    )


def failed_row(job: TrialJob, error: str) -> TrialRow:
    """The stored row of a trial the engine could not run (not valid, measures NaN)."""
    nan = math.nan
    return TrialRow(
        **_identity(job),
        rolls_per_cycle=nan,
        rightings=0,
        valid=False,
        health=FAILED,
        lateral_bl_per_cycle=nan,
        displacement_bl_per_cycle=nan,
        tracking_error_rad=nan,
        settle_s=nan,
        steps=0,
        wall_s=0.0,
        error=error,
    )
