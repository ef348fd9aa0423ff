"""One grid cell's trials, and the sidewinding displacement, through an engine.

Trials run as the sweep's trial jobs (:mod:`validation.trial_jobs`), so `validate run` gives
the same rows as the sweep's for the same cell and seed. A saved gait of any family
(:class:`reduced.joint_waves.JointWaves`) runs as trial jobs that play it, seeded as the cell
of its amplitude and ξ. Every function takes its run context (engine, progress, overspeed) by
keyword: ``run=RunContext(...)``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np

from reduced import protocol
from reduced.cli.progress import progress_bar
from reduced.errors import InvalidValue
from reduced.joint_waves import JointWaves
from reduced.model.limits import check_gait, check_reach, check_speed
from reduced.model.robot import RobotModel
from reduced.run.engine import LocalEngine
from reduced.run.job import RunContext
from validation.render import HEIGHT, WIDTH, GifRecorder
from validation.sim import SimConfig, Simulator
from validation.store import TrialRow, cell_medians, cell_p_sr
from validation.trial_jobs import (
    TrialJob,
    cell_jobs,
    run_job,
    trial_gait,
    trial_perturbation,
    trial_row,
)


@dataclass
class CellResult:
    """The trials of one cell and their P_sr.

    Attributes:
        leg_cm: Leg length [cm].
        A_lat: Lateral amplitude [rad].
        A_vert: Vertical amplitude [rad].
        xi: Spatial frequency ξ.
        rows: One row per trial, in trial order.
        P_sr: reduced.protocol.p_sr over the valid trials (NaN if none is valid).
    """

    leg_cm: float
    A_lat: float
    A_vert: float
    xi: float
    rows: list[TrialRow]
    P_sr: float

    def succeeded(self) -> bool:
        """Whether the cell is in the righting class (P_sr ≥ SUCCESS_P_SR)."""
        return bool(self.P_sr >= protocol.SUCCESS_P_SR)

    def mean_lateral(self) -> float:
        """Mean lateral displacement per cycle of the valid trials [body lengths]."""
        values = [r.lateral_bl_per_cycle for r in self.rows if r.valid]
        return float(np.mean(values)) if values else float("nan")

    def to_dict(self) -> dict:
        """Plain data (trials as dicts), with the cell's medians of the measures
        (validation.store.cell_medians)."""
        return {
            "leg_cm": self.leg_cm,
            "A_lat_rad": self.A_lat,
            "A_vert_rad": self.A_vert,
            "xi": self.xi,
            "P_sr": self.P_sr,
            "succeeded": self.succeeded(),
            "lateral_bl_per_cycle": self.mean_lateral(),
            **cell_medians(self.rows),
            "trials": [asdict(r) for r in self.rows],
        }


def run_cells(
    models: dict[float, RobotModel],
    cells: list[tuple[float, float, float]],
    proto: protocol.Protocol = protocol.STANDARD,
    config: SimConfig | None = None,
    *,
    run: RunContext | None = None,
    inverted: bool = True,
    gif: Path | None = None,
    gif_size: tuple[int, int] = (WIDTH, HEIGHT),
) -> list[CellResult]:
    """Run the trials of several cells through one engine.

    Args:
        models: Robot per leg length label [cm] (the label enters the trial seeds).
        cells: (A_lat [rad], A_vert [rad], ξ) of each cell, run for every robot; the
            amplitudes must lie within each robot's joint limits.
        proto: Trials, cycles, seed, perturbation size and period.
        config: Simulation settings.
        run: The engine (default: serial), the progress bar, and whether gaits faster than
            the servos' no-load speed run instead of raising.
        inverted: Inverted start (protocol) or upright (sidewinding).
        gif: Path of an animated GIF of the first cell's trial 0 (run in this process).
        gif_size: Width and height of the GIF [px].

    Returns:
        One result per (robot, cell), robots in ascending leg length, cells in order.
    """
    config, run = config or SimConfig(), run or RunContext()
    if len({(a, x) for a, _, x in cells}) != len(cells):
        raise InvalidValue("cells", cells, "two cells share (A_lat, ξ)")
    keys, jobs = [], []
    for leg, model in sorted(models.items()):
        for A_lat, A_vert, xi in cells:
            cell = protocol.Cell(float(leg), float(A_lat), float(A_vert), float(xi))
            check_gait(model, proto.gait(cell), run.allow_overspeed)
            keys.append(cell)
            jobs += cell_jobs(model, cell, proto, config, inverted=inverted)
    rows = _run(models[min(models)], jobs, run, gif, gif_size)
    out = []
    for cell in keys:
        mine = [rows[(cell.leg_cm, cell.A_lat, cell.xi, k)] for k in range(proto.trials)]
        out.append(CellResult(cell.leg_cm, cell.A_lat, cell.A_vert, cell.xi, mine, cell_p_sr(mine)))
    return out


def run_cell(model: RobotModel, cell: protocol.Cell, **kwargs: object) -> CellResult:
    """Run the trials of one cell on ``model`` (labelled ``cell.leg_cm``).

    ``kwargs`` are those of :func:`run_cells` (proto, config, run, inverted, gif, gif_size).
    """
    waves = [(cell.A_lat, cell.A_vert, cell.xi)]
    (result,) = run_cells({cell.leg_cm: model}, waves, **kwargs)
    return result


def run_gait(
    model: RobotModel,
    waves: JointWaves,
    cell: protocol.Cell,
    proto: protocol.Protocol = protocol.STANDARD,
    config: SimConfig | None = None,
    *,
    run: RunContext | None = None,
    gif: Path | None = None,
    gif_size: tuple[int, int] = (WIDTH, HEIGHT),
) -> CellResult:
    """Run the protocol's trials of a saved gait at ``proto.period``, from the inverted start.

    Args:
        model: The robot the gait was made for.
        waves: The gait.
        cell: The two-wave cell that labels and seeds its trials (A = the gait's peak
            amplitude [rad], its ξ), as the rollout's trials of that gait are seeded.
        proto: Trials, cycles, seed, perturbation size and period.
        config: Simulation settings.
        run: The engine (default: serial), the progress bar, and whether a gait faster than
            the servos' no-load speed runs.
        gif: Path of an animated GIF of trial 0 (run in this process).
        gif_size: Width and height of the GIF [px].
    """
    run = run or RunContext()
    played = replace(waves, period=proto.period)
    check_reach(model, played, "--gait")  # before any trial runs
    if not run.allow_overspeed:
        check_speed(model, played.peak_speed(), played.period)
    jobs = cell_jobs(model, cell, proto, config or SimConfig(), waves=waves)
    rows = _run(model, jobs, run, gif, gif_size)
    mine = [rows[(cell.leg_cm, cell.A_lat, cell.xi, k)] for k in range(proto.trials)]
    return CellResult(cell.leg_cm, cell.A_lat, cell.A_vert, cell.xi, mine, cell_p_sr(mine))


def _run(
    model: RobotModel,
    jobs: list[TrialJob],
    run: RunContext,
    gif: Path | None,
    gif_size: tuple[int, int],
) -> dict[tuple, TrialRow]:
    """Rows of ``jobs`` by (leg, A, ξ, trial); with ``gif`` the first runs here, recorded."""
    rows: dict[tuple, TrialRow] = {}
    engine = run.engine or LocalEngine(1)
    with progress_bar(len(jobs), "trials", run.quiet, "trial") as bar:
        if gif is not None:
            row = _render(model, jobs[0], gif, gif_size)
            rows[(row.leg_cm, row.A_rad, row.xi, row.trial)] = row
            jobs = jobs[1:]
            bar.update()
        for row in engine.map_unordered(run_job, jobs):
            rows[(row.leg_cm, row.A_rad, row.xi, row.trial)] = row
            bar.update()
    return rows


def _render(model: RobotModel, job: TrialJob, path: Path, size: tuple[int, int]) -> TrialRow:
    """Run ``job`` in this process with a GIF recorder, save the GIF, return its row."""
    sim_config, proto = job.config.sim, job.protocol
    with Simulator(model, sim_config) as sim:
        recorder = GifRecorder(sim_config.timestep, proto.period, *size, cycles=proto.cycles)
        trial = sim.trial(
            trial_gait(job, model.n_joints),
            trial_perturbation(job),
            proto.cycles,
            job.config.inverted,
            observer=recorder,
            start=proto.start,
            start_phase=proto.start_phase,
        )
        recorder.save(path)
    return trial_row(job, trial)
