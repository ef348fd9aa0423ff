"""The simulated behaviour diagram: independent seeded trials over the grid, in parallel.

Each trial is a job (:mod:`validation.trial_jobs`), a pure function of its robot, cell,
protocol and settings, whichever worker runs it and in whatever order. Jobs go through the
run's :class:`reduced.run.engine.Engine` (local processes or a Dask cluster); each result is
journaled the moment it arrives (validation.store), so an interrupted sweep resumes where it
stopped. A trial the engine cannot run is journaled as failed-to-run with its error
(:func:`validation.trial_jobs.failed_row`) and the sweep goes on. The folder is held for the
whole run (:func:`reduced.run.folder.writing`).
"""

from __future__ import annotations

import platform
import sys
import time
import warnings
from collections.abc import Callable, Iterator
from importlib import metadata
from pathlib import Path

from reduced import protocol
from reduced.cli.progress import progress_bar
from reduced.diagram.table import Diagram
from reduced.gait import Gait
from reduced.model.limits import check_amplitudes, check_speed, overspeed
from reduced.model.robot import RobotModel
from reduced.run.engine import Engine, LocalEngine, Outcome
from reduced.run.files import write_json
from reduced.run.folder import writes
from reduced.run.job import RunContext
from reduced.run.meta import check_settings
from validation import health
from validation.sim import SimConfig
from validation.store import (
    DIAGRAM,
    JOURNAL,
    META,
    Journal,
    TrialRow,
    trial_key,
    write_diagram,
)
from validation.trial_jobs import TrialJob, cell_jobs, failed_row, run_job, trial_seed_of

# Protocol fields a sweep's fingerprint names only when they differ from the standard protocol
LATER_FIELDS = (
    "perturbation_scale",
    "index_from",
    "phase_index",
    "vertical_sign",
    "start",
    "start_phase",
)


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


@writes("out_dir")
def sweep(
    models: dict[float, RobotModel],
    out_dir: Path,
    grid: protocol.Grid = protocol.FULL_GRID,
    proto: protocol.Protocol = protocol.STANDARD,
    config: SimConfig | None = None,
    engine: Engine | None = None,
    *,
    run: RunContext | None = None,
    cells: dict[float, list[protocol.Cell]] | None = None,
    on_row: Callable[[TrialRow, int, int], None] | None = None,
    plots: bool = False,
) -> list[TrialRow]:
    """Run (or resume) the simulated behaviour diagram and write its files in ``out_dir``.

    Args:
        models: Robot per leg length [cm].
        out_dir: Directory of ``trials.csv``, ``diagram.csv`` and ``meta.json``.
        grid: Amplitudes A = A_lat = A_vert [rad] (within every robot's joint limits) and ξ.
        proto: Trials, cycles, seed, perturbation size and period.
        config: Simulation settings.
        engine: Deprecated (0.2's positional engine; this release only): give
            ``run=RunContext(engine)``.
        run: The engine (default: :class:`~reduced.run.engine.LocalEngine` on every CPU), the
            progress bar (``quiet``), and whether gaits faster than the servos' no-load speed
            run (``allow_overspeed``, marked in ``meta.json``) instead of raising.
        cells: Only these cells per leg length [cm] (each on the grid) instead of the whole
            grid: a resumable subset (the diagram then holds those cells only).
        on_row: Called with (row, finished, total) after each trial is stored.
        plots: Also draw, per leg, the P_sr heatmap and the efficiency maps
            (:mod:`validation.simulated_plots`; their paths in ``meta.json``'s ``plots``).

    Returns:
        The diagram's rows (this grid only), sorted.

    Raises:
        FolderLocked: Another run holds ``out_dir`` (reduced.run.lock).
    """
    if engine is not None:
        warnings.warn(
            "sweep(..., engine) is deprecated: pass run=RunContext(engine=...)",
            DeprecationWarning,
            stacklevel=2,
        )
        run = RunContext(engine, *(() if run is None else (run.quiet, run.allow_overspeed)))
    run, config, out = run or RunContext(), config or SimConfig(), Path(out_dir)
    engine = run.engine or LocalEngine()
    fastest = check_sweep(models, grid, proto, run.allow_overspeed)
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
    check_settings(out / META, fingerprint, "sweep")
    journal = Journal(out / JOURNAL)
    jobs = [
        job
        for leg, model in sorted(models.items())
        for cell in (grid.cells(leg) if cells is None else cells.get(leg, []))
        for job in cell_jobs(model, cell, proto, config)
    ]
    wanted = {_key(j) for j in jobs}
    todo = [j for j in jobs if _key(j) not in journal.done]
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
    write_json(out / META, meta)
    wall0 = time.perf_counter()
    finished = len(jobs) - len(todo)
    with progress_bar(len(jobs), "trials", run.quiet, "trial", initial=finished) as bar:
        for row in _rows(engine, todo):
            journal.append(row)
            finished += 1
            bar.update()
            if on_row is not None:
                on_row(row, finished, len(jobs))
    rows = [r for r in journal.rows if r.key() in wanted]
    write_diagram(out / DIAGRAM, rows)
    meta["summary"] = {
        "trials": len(rows),
        "invalid": sum(not r.valid for r in rows),
        "invalid_by_state": health.invalid_by_state(r.health for r in rows),
        "failed": sum(r.failed for r in rows),
        "run_wall_s": time.perf_counter() - wall0,
        "ran": len(todo),
        "sim_s": float(sum(r.steps for r in rows) * config.timestep),
    }
    if plots:
        meta["plots"] = _plot(out)
    write_json(out / META, meta)
    return sorted(rows, key=lambda r: (r.leg_cm, r.A_rad, r.xi, r.trial))


def _key(job: TrialJob) -> tuple:
    cell = job.cells[0]
    return trial_key(cell.leg_cm, cell.A_lat, cell.xi, job.config.trial, trial_seed_of(job))


def _plot(out: Path) -> dict[str, dict[str, str]]:
    """Per leg of the folder's diagram, the P_sr heatmap and the efficiency maps: their
    paths by leg (``%g`` cm)."""
    from validation.simulated_plots import plot_diagram, plot_efficiency

    diagram, paths = Diagram.read_csv(out / DIAGRAM), {}
    for leg in diagram.legs_cm.tolist():
        png = plot_diagram(diagram, leg, out / f"diagram_leg{leg:g}cm.png")
        work, time_ = plot_efficiency(diagram, leg, out)
        paths[f"{leg:g}"] = {"plot": str(png), "work_plot": str(work), "time_plot": str(time_)}
    return paths


def _rows(engine: Engine, jobs: list[TrialJob]) -> Iterator[TrialRow]:
    if jobs:
        for outcome in engine.outcomes(run_job, jobs):
            yield _stored(outcome)


def _stored(outcome: Outcome[TrialJob, TrialRow]) -> TrialRow:
    if outcome.ok:
        return outcome.result
    return failed_row(outcome.job, outcome.error)
