"""The simulated behaviour diagram: independent seeded trials over the grid, in parallel.

Trial k of cell (leg, A, ξ) uses seed ``reduced.protocol.trial_seed(seed, leg_cm, A, ξ, k)``
and ``reduced.protocol.perturbation`` of it — the same definition as the quasi-static
replicas — so a trial is a pure function of its :class:`TrialJob`, whichever worker runs it
and in whatever order. Jobs go through a :class:`reduced.engine.Engine` (local processes or a
Dask cluster); each result is journaled the moment it arrives (validation.store), so an
interrupted sweep resumes where it stopped. A trial the engine cannot run is journaled as
failed-to-run with its error (:func:`failed_row`) and the sweep goes on.
"""

from __future__ import annotations

import hashlib
import json
import platform
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import asdict, dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Any, TextIO

from reduced import protocol
from reduced.engine import Engine, LocalEngine, Outcome
from reduced.gait import DEFAULT_PERIOD, Gait
from reduced.lock import locks_folder
from reduced.model import RobotModel
from validation.progress import Progress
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
    write_atomic,
    write_diagram,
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

    def gait(self) -> Gait:
        """The job's gait."""
        return Gait(self.A_lat, self.A_vert, self.xi, self.period)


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
    trial = sim.trial(job.gait(), protocol.perturbation(job.seed), job.cycles, job.inverted)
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
    leg_cm: float,
    A_lat: float,
    xi: float,
    trials: int,
    seed: int,
    A_vert: float | None = None,
    **kwargs: Any,
) -> list[TrialJob]:
    """The ``trials`` jobs of one cell (seeded from the lateral amplitude, see the module)."""
    roles = tuple(zip(model.joint_names, model.roles, strict=True))
    return [
        TrialJob(
            model.urdf,
            roles,
            model.chain.base_link,
            float(leg_cm),
            float(A_lat),
            float(A_lat if A_vert is None else A_vert),
            float(xi),
            k,
            protocol.trial_seed(seed, leg_cm, A_lat, xi, k),
            **kwargs,
        )
        for k in range(trials)
    ]


def robot_hash(model: RobotModel) -> str:
    """SHA-256 of the robot description (URDF text)."""
    return hashlib.sha256(model.urdf.encode()).hexdigest()


def _versions() -> dict[str, str]:
    out = {"python": platform.python_version()}
    for dist in ("selfright", "numpy", "scipy", "pybullet", "pin", "matplotlib"):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = "not installed"
    return out


def protocol_constants() -> dict[str, Any]:
    """The shared protocol's constants, for the metadata."""
    names = (
        "CYCLES",
        "TRIALS",
        "SUCCESS_P_SR",
        "ROLL_OFFSET_MAX",
        "PITCH_OFFSET_MAX",
        "PHASE_OFFSET_MAX",
        "FRICTION_SPREAD",
        "CAPTURE",
    )
    return {name: getattr(protocol, name) for name in names}


@locks_folder("out_dir")  # one run at a time: a second one raises FolderLocked
def sweep(
    models: dict[float, RobotModel],
    out_dir: Path,
    amplitudes: Sequence[float] = protocol.GRID_AMPLITUDES,
    xis: Sequence[float] = protocol.GRID_XIS,
    trials: int = protocol.TRIALS,
    cycles: float = protocol.CYCLES,
    seed: int = 0,
    period: float = DEFAULT_PERIOD,
    config: SimConfig | None = None,
    engine: Engine | None = None,
    on_row: Callable[[TrialRow, int, int], None] | None = None,
    progress: TextIO | None = None,
) -> list[TrialRow]:
    """Run (or resume) the simulated behaviour diagram and write its files in ``out_dir``.

    Args:
        models: Robot per leg length [cm].
        out_dir: Directory of ``trials.csv``, ``diagram.csv`` and ``meta.json``.
        amplitudes: Grid amplitudes A = A_lat = A_vert [rad].
        xis: Grid spatial frequencies ξ.
        trials: Trials per cell.
        cycles: Gait cycles per trial.
        seed: Base seed.
        period: Gait period [s].
        config: Simulation settings.
        engine: Executor (default: :class:`~reduced.engine.LocalEngine` on every CPU).
        on_row: Called with (row, finished, total) after each trial is stored.
        progress: Stream for a progress bar with ETA (e.g. ``sys.stderr``); none if ``None``.

    Returns:
        The diagram's rows (this grid only), sorted.

    Raises:
        FolderLocked: Another run holds ``out_dir`` (reduced.lock).
    """
    config = config or SimConfig()
    engine = engine or LocalEngine()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    fingerprint = {
        "robots": {repr(float(leg)): robot_hash(m) for leg, m in sorted(models.items())},
        "config": asdict(config),
        "seed": seed,
        "cycles": cycles,
        "period_s": period,
    }
    check_meta(out_dir / META, fingerprint)
    journal = Journal(out_dir / JOURNAL)
    jobs = [
        job
        for leg, model in sorted(models.items())
        for A in amplitudes
        for xi in xis
        for job in cell_jobs(
            model, leg, A, xi, trials, seed, cycles=cycles, period=period, config=config
        )
    ]
    wanted = {trial_key(j.leg_cm, j.A_lat, j.xi, j.trial, j.seed) for j in jobs}
    todo = [
        j for j in jobs if trial_key(j.leg_cm, j.A_lat, j.xi, j.trial, j.seed) not in journal.done
    ]
    meta = {
        "fingerprint": fingerprint,
        "versions": _versions(),
        "protocol": protocol_constants(),
        "grid": {
            "legs_cm": sorted(models),
            "A_rad": [float(a) for a in amplitudes],
            "xi": [float(x) for x in xis],
            "trials": trials,
        },
        "command": sys.argv,
        "started_unix": time.time(),
    }
    write_atomic(out_dir / META, json.dumps(json_safe(meta), indent=2) + "\n")
    wall0 = time.perf_counter()
    finished = len(jobs) - len(todo)
    bar = Progress(len(todo), stream=progress, skipped=finished) if progress else None
    try:
        for row in _rows(engine, todo):
            journal.append(row)
            finished += 1
            if bar is not None:
                bar.update()
            if on_row is not None:
                on_row(row, finished, len(jobs))
    finally:
        if bar is not None:
            bar.close()
    rows = [r for r in journal.rows if r.key() in wanted]
    write_diagram(out_dir / DIAGRAM, rows)
    meta["summary"] = {
        "trials": len(rows),
        "invalid": sum(not r.valid for r in rows),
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
