"""The simulated behaviour diagram: independent seeded trials over the grid, in parallel.

Trial k of a cell uses the seed and perturbation that :class:`reduced.protocol.Protocol`
gives it — the same definition as the quasi-static trials — so a trial is a pure function of
its :class:`TrialJob`, whichever worker runs it and in whatever order. Jobs go through a
:class:`reduced.run.engine.Engine` (local processes or a Dask cluster); each result is journaled
the moment it arrives (validation.store), so an interrupted sweep resumes where it stopped. A
trial the engine cannot run is journaled as failed-to-run with its error (:func:`failed_row`)
and the sweep goes on.
"""

from __future__ import annotations

import json
import platform
import sys
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path

from reduced import protocol
from reduced.cli.progress import progress_bar
from reduced.gait import DEFAULT_PERIOD, Gait
from reduced.model.limits import check_amplitudes, check_speed, overspeed
from reduced.model.robot import RobotModel
from reduced.run.engine import Engine, LocalEngine, Outcome
from reduced.run.files import write_atomic
from reduced.run.lock import locks_folder
from validation import health
from validation.sim import SimConfig, Simulator
from validation.state import Trial
from validation.store import (
    DIAGRAM,
    FAILED,
    JOURNAL,
    META,
    Journal,
    TrialRow,
    check_meta,
    json_safe,
    trial_key,
    write_diagram,
)

# Protocol fields a sweep's fingerprint names only when they differ from the standard protocol
LATER_FIELDS = (
    "perturbation_scale",
    "index_from",
    "phase_index",
    "vertical_sign",
    "start",
    "start_phase",
)


@dataclass(frozen=True)
class TrialJob:
    """Everything one trial depends on (picklable; the robot travels as its URDF text).

    Attributes:
        urdf: Robot description (URDF text).
        roles: Joint roles by joint name.
        base_link: Head link name.
        leg_cm: Leg length [cm] (a label of the cell; the URDF holds the geometry).
        A_lat: Lateral amplitude [rad].
        A_vert: Vertical amplitude [rad].
        xi: Spatial frequency ξ.
        trial: Trial index k in the cell.
        seed: The trial's own seed (reduced.protocol.trial_seed).
        cycles: Gait cycles.
        period: Gait period [s].
        config: Simulation settings.
        inverted: Inverted (True) or upright start.
        perturbation_scale: Multiplier of the perturbation half-widths.
        index_from: Gait convention (reduced.gait): the end joint 1 is.
        phase_index: Gait convention: what a joint's phase index counts.
        vertical_sign: Gait convention: the sign of the vertical wave.
        start: Start state (reduced.protocol.STARTS): ``settled`` or ``straight``.
        start_phase: Gait phase ωt at which the gait begins [rad].
    """

    urdf: str
    roles: tuple[tuple[str, str], ...]
    base_link: str
    leg_cm: float
    A_lat: float
    A_vert: float
    xi: float
    trial: int
    seed: int
    cycles: float = protocol.CYCLES
    period: float = DEFAULT_PERIOD  # [s]
    config: SimConfig = field(default_factory=SimConfig)
    inverted: bool = True
    perturbation_scale: float = 1.0
    index_from: str = "head"
    phase_index: str = "role"
    vertical_sign: int = 1
    start: str = "settled"
    start_phase: float = 0.0  # [rad]

    def gait(self) -> Gait:
        """The job's gait."""
        return Gait(
            self.A_lat,
            self.A_vert,
            self.xi,
            self.period,
            0.0,
            self.index_from,
            self.phase_index,
            self.vertical_sign,
        )

    def perturbation(self) -> protocol.Perturbation:
        """The trial's seeded perturbation."""
        return protocol.perturbation(self.seed, self.perturbation_scale)


_WORKER: dict[tuple, Simulator] = {}


def _simulator(job: TrialJob) -> Simulator:
    """This process's simulator for the job's robot and settings (one client, reused)."""
    key = (job.urdf, job.roles, job.base_link, job.config)
    if key not in _WORKER:
        for sim in _WORKER.values():
            sim.close()
        _WORKER.clear()
        model = RobotModel.from_urdf_text(job.urdf, dict(job.roles), job.base_link)
        _WORKER[key] = Simulator(model, job.config)
    return _WORKER[key]


def run_job(job: TrialJob) -> TrialRow:
    """Run one trial and return its stored row (deterministic in ``job``)."""
    sim = _simulator(job)
    trial = sim.trial(
        job.gait(),
        job.perturbation(),
        job.cycles,
        job.inverted,
        start=job.start,
        start_phase=job.start_phase,
    )
    return trial_row(job, trial)


def trial_row(job: TrialJob, trial: Trial) -> TrialRow:
    """The stored row of a finished trial."""
    count = trial.count
    return TrialRow(
        leg_cm=float(job.leg_cm),
        A_rad=float(job.A_lat),
        xi=float(job.xi),
        trial=job.trial,
        seed=job.seed,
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
    nan = float("nan")
    return TrialRow(
        leg_cm=float(job.leg_cm),
        A_rad=float(job.A_lat),
        xi=float(job.xi),
        trial=job.trial,
        seed=job.seed,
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


def cell_jobs(
    model: RobotModel,
    cell: protocol.Cell,
    proto: protocol.Protocol,
    config: SimConfig | None = None,
    inverted: bool = True,
) -> list[TrialJob]:
    """The protocol's trial jobs of one cell, trial 0 first."""
    roles = tuple(zip(model.joint_names, model.roles, strict=True))
    return [
        TrialJob(
            model.urdf,
            roles,
            model.chain.base_link,
            float(cell.leg_cm),
            float(cell.A_lat),
            float(cell.A_vert),
            float(cell.xi),
            k,
            seed,
            cycles=proto.cycles,
            period=proto.period,
            config=config or SimConfig(),
            inverted=inverted,
            perturbation_scale=proto.perturbation_scale,
            start=proto.start,
            start_phase=proto.start_phase,
            **proto.conventions(),
        )
        for k, seed in enumerate(proto.seeds(cell))
    ]


def _versions() -> dict[str, str]:
    out = {"python": platform.python_version()}
    for dist in ("selfright", "numpy", "scipy", "pybullet", "pin", "matplotlib"):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = "not installed"
    return out


def check_sweep(
    models: dict[float, RobotModel],
    grid: protocol.Grid,
    proto: protocol.Protocol,
    allow_overspeed: bool = False,
    name: str = "amplitudes",
) -> Gait:
    """Raise InvalidValue for grid amplitudes beyond a robot's joint limits or, unless allowed,
    a gait faster than its servos; returns the grid's fastest gait."""
    fastest = proto.gait(protocol.Cell.two_wave(0.0, max(grid.amplitudes), 0.0))
    for model in models.values():
        check_amplitudes(model, grid.amplitudes, name)
        if not allow_overspeed:
            check_speed(model, fastest.peak_speed(), proto.period)
    return fastest


@locks_folder("out_dir")  # one run at a time: a second one raises FolderLocked
def sweep(
    models: dict[float, RobotModel],
    out_dir: Path,
    grid: protocol.Grid = protocol.FULL_GRID,
    proto: protocol.Protocol = protocol.STANDARD,
    config: SimConfig | None = None,
    engine: Engine | None = None,
    on_row: Callable[[TrialRow, int, int], None] | None = None,
    quiet: bool = True,
    allow_overspeed: bool = False,
    cells: dict[float, list[protocol.Cell]] | None = None,
) -> list[TrialRow]:
    """Run (or resume) the simulated behaviour diagram and write its files in ``out_dir``.

    Args:
        models: Robot per leg length [cm].
        out_dir: Directory of ``trials.csv``, ``diagram.csv`` and ``meta.json``.
        grid: Amplitudes A = A_lat = A_vert [rad] (within every robot's joint limits) and ξ.
        proto: Trials, cycles, seed, perturbation size and period.
        config: Simulation settings.
        engine: Executor (default: :class:`~reduced.run.engine.LocalEngine` on every CPU).
        on_row: Called with (row, finished, total) after each trial is stored.
        quiet: No progress bar (the bar is on stderr, only when it is a terminal).
        allow_overspeed: Run gaits whose peak commanded speed exceeds the servos' no-load
            speed (marked in ``meta.json``) instead of raising.
        cells: Only these cells per leg length [cm] (each on the grid) instead of the whole
            grid: a resumable subset (the diagram then holds those cells only).

    Returns:
        The diagram's rows (this grid only), sorted.

    Raises:
        FolderLocked: Another run holds ``out_dir`` (reduced.run.lock).
    """
    config = config or SimConfig()
    fastest = check_sweep(models, grid, proto, allow_overspeed)
    engine = engine or LocalEngine()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    fingerprint = {
        "robots": {repr(float(leg)): m.urdf_sha256 for leg, m in sorted(models.items())},
        "config": config.fingerprint(),
        "seed": proto.seed,
        "cycles": proto.cycles,
        "period_s": proto.period,
        "health": health.bounds(),
    }
    # the protocol fields added since 0.1.0 only when not the default: older folders resume
    for name in LATER_FIELDS:
        if getattr(proto, name) != getattr(protocol.STANDARD, name):
            fingerprint[name] = getattr(proto, name)
    check_meta(out_dir / META, fingerprint)
    journal = Journal(out_dir / JOURNAL)
    jobs = [
        job
        for leg, model in sorted(models.items())
        for cell in (grid.cells(leg) if cells is None else cells.get(leg, []))
        for job in cell_jobs(model, cell, proto, config)
    ]
    wanted = {trial_key(j.leg_cm, j.A_lat, j.xi, j.trial, j.seed) for j in jobs}
    todo = [
        j for j in jobs if trial_key(j.leg_cm, j.A_lat, j.xi, j.trial, j.seed) not in journal.done
    ]
    meta = {
        "fingerprint": fingerprint,
        "versions": _versions(),
        "protocol": proto.constants(),
        "grid": {
            "legs_cm": sorted(models),
            "A_rad": list(grid.amplitudes),
            "xi": list(grid.xis),
            "trials": proto.trials,
        },
        "command": sys.argv,
        "started_unix": time.time(),
        "peak_speed_rad_s": fastest.peak_speed(),
        "overspeed": any(overspeed(m, fastest.peak_speed()) for m in models.values()),
    }
    write_atomic(out_dir / META, json.dumps(json_safe(meta), indent=2) + "\n")
    wall0 = time.perf_counter()
    finished = len(jobs) - len(todo)
    with progress_bar(len(jobs), "trials", quiet, "trial", initial=finished) as bar:
        for row in _rows(engine, todo):
            journal.append(row)
            finished += 1
            bar.update()
            if on_row is not None:
                on_row(row, finished, len(jobs))
    rows = [r for r in journal.rows if r.key() in wanted]
    write_diagram(out_dir / DIAGRAM, rows)
    meta["summary"] = {
        "trials": len(rows),
        "invalid": sum(not r.valid for r in rows),
        "invalid_by_state": health.invalid_by_state(r.health for r in rows),
        "failed": sum(r.failed for r in rows),
        "run_wall_s": time.perf_counter() - wall0,
        "ran": len(todo),
        "sim_s": float(sum(r.steps for r in rows) * config.timestep),
    }
    write_atomic(out_dir / META, json.dumps(json_safe(meta), indent=2) + "\n")
    return sorted(rows, key=lambda r: (r.leg_cm, r.A_rad, r.xi, r.trial))


def _rows(engine: Engine, jobs: list[TrialJob]) -> Iterator[TrialRow]:
    if jobs:
        for outcome in engine.outcomes(run_job, jobs):
            yield _stored(outcome)


def _stored(outcome: Outcome[TrialJob, TrialRow]) -> TrialRow:
    if outcome.ok:
        return outcome.result
    return failed_row(outcome.job, outcome.error)
