"""One grid cell's trials, and the sidewinding displacement, through an engine.

Trials run as :class:`validation.sweep.TrialJob` s, exactly as in a sweep, so `validate run`
gives the same rows as the sweep's for the same cell and seed. A saved gait of any family
(:class:`reduced.joint_waves.JointWaves`) runs as :class:`WavesJob` s seeded as the cell of its
amplitude and ξ.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path

import numpy as np

from reduced import protocol
from reduced.engine import Engine, LocalEngine
from reduced.errors import InvalidValue
from reduced.gait import DEFAULT_PERIOD
from reduced.joint_waves import JointWaves
from reduced.model import RobotModel
from validation.render import GifRecorder
from validation.sim import SimConfig, Simulator
from validation.store import TrialRow, cell_p_sr
from validation.sweep import TrialJob, cell_jobs, run_job, trial_row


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
        """Plain data (trials as dicts)."""
        return {
            "leg_cm": self.leg_cm,
            "A_lat_rad": self.A_lat,
            "A_vert_rad": self.A_vert,
            "xi": self.xi,
            "P_sr": self.P_sr,
            "succeeded": self.succeeded(),
            "lateral_bl_per_cycle": self.mean_lateral(),
            "trials": [asdict(r) for r in self.rows],
        }


def run_cells(
    models: dict[float, RobotModel],
    cells: list[tuple[float, float, float]],
    trials: int = protocol.TRIALS,
    cycles: float = protocol.CYCLES,
    period: float = DEFAULT_PERIOD,
    seed: int = 0,
    config: SimConfig | None = None,
    engine: Engine | None = None,
    inverted: bool = True,
    gif: Path | None = None,
) -> list[CellResult]:
    """Run the trials of several cells through one engine.

    Args:
        models: Robot per leg length label [cm] (the label enters the trial seeds).
        cells: (A_lat [rad], A_vert [rad], ξ) of each cell, run for every robot.
        trials: Seeded trials per cell.
        cycles: Gait cycles per trial.
        period: Gait period [s].
        seed: Base seed.
        config: Simulation settings.
        engine: Executor of the trials (default: serial).
        inverted: Inverted start (protocol) or upright (sidewinding).
        gif: Path of an animated GIF of the first cell's trial 0 (run in this process).

    Returns:
        One result per (robot, cell), robots in ascending leg length, cells in order.
    """
    config = config or SimConfig()
    engine = engine or LocalEngine(1)
    if len({(a, x) for a, _, x in cells}) != len(cells):
        raise InvalidValue("cells", cells, "two cells share (A_lat, ξ)")
    keys, jobs = [], []
    for leg, model in sorted(models.items()):
        for A_lat, A_vert, xi in cells:
            keys.append((float(leg), float(A_lat), float(A_vert), float(xi)))
            jobs += cell_jobs(
                model,
                leg,
                A_lat,
                xi,
                trials,
                seed,
                A_vert,
                cycles=cycles,
                period=period,
                config=config,
                inverted=inverted,
            )
    rows = _run(models[min(models)], jobs, engine, gif)
    out = []
    for leg, A_lat, A_vert, xi in keys:
        mine = [rows[(leg, A_lat, xi, k)] for k in range(trials)]
        out.append(CellResult(leg, A_lat, A_vert, xi, mine, cell_p_sr(mine)))
    return out


def run_cell(
    model: RobotModel, leg_cm: float, amplitude: float, xi: float, **kwargs: object
) -> CellResult:
    """Run the trials of one two-wave cell (A_lat = A_vert = ``amplitude`` [rad]).

    ``kwargs`` are those of :func:`run_cells` (trials, cycles, period, seed, config, engine,
    inverted, gif).
    """
    (cell,) = run_cells({leg_cm: model}, [(amplitude, amplitude, xi)], **kwargs)
    return cell


@dataclass(frozen=True)
class WavesJob(TrialJob):
    """A trial of a saved gait: ``waves`` played at the job's period; the two-wave fields
    label the row and seed it (A_lat = A_vert = the gait's peak amplitude [rad], ξ)."""

    waves: JointWaves | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.waves, JointWaves):
            raise InvalidValue("waves", self.waves, "must be a JointWaves gait")

    def gait(self) -> JointWaves:
        """The saved gait at the job's period."""
        return replace(self.waves, period=self.period)


def run_gait(
    model: RobotModel,
    waves: JointWaves,
    amplitude: float,
    xi: float,
    trials: int = protocol.TRIALS,
    cycles: float = protocol.CYCLES,
    seed: int = 0,
    config: SimConfig | None = None,
    engine: Engine | None = None,
    gif: Path | None = None,
) -> CellResult:
    """Run the protocol's trials of a saved gait, from the inverted start.

    Args:
        model: The robot the gait was made for.
        waves: The gait (its own period [s]).
        amplitude: Its peak amplitude A [rad], with ``xi`` the cell that seeds the trials
            (trial k: ``trial_seed(seed, model.leg_cm, A, ξ, k)``, as the rollout's replicas).
        xi: Its spatial frequency ξ.
        trials: Seeded trials.
        cycles: Gait cycles per trial.
        seed: Base seed.
        config: Simulation settings.
        engine: Executor of the trials (default: serial).
        gif: Path of an animated GIF of trial 0 (run in this process).
    """
    leg = model.leg_cm
    cell = cell_jobs(
        model,
        leg,
        amplitude,
        xi,
        trials,
        seed,
        cycles=cycles,
        period=waves.period,
        config=config or SimConfig(),
    )
    jobs = [WavesJob(**{f.name: getattr(j, f.name) for f in fields(j)}, waves=waves) for j in cell]
    rows = _run(model, jobs, engine or LocalEngine(1), gif)
    mine = [rows[(float(leg), float(amplitude), float(xi), k)] for k in range(trials)]
    a = float(amplitude)
    return CellResult(float(leg), a, a, float(xi), mine, cell_p_sr(mine))


def _run(
    model: RobotModel, jobs: list[TrialJob], engine: Engine, gif: Path | None
) -> dict[tuple, TrialRow]:
    """Rows of ``jobs`` by (leg, A, ξ, trial); with ``gif`` the first runs here, recorded."""
    rows: dict[tuple, TrialRow] = {}
    if gif is not None:
        row = _render(model, jobs[0], gif)
        rows[(row.leg_cm, row.A_rad, row.xi, row.trial)] = row
        jobs = jobs[1:]
    for row in engine.map_unordered(run_job, jobs):
        rows[(row.leg_cm, row.A_rad, row.xi, row.trial)] = row
    return rows


def _render(model: RobotModel, job: TrialJob, path: Path) -> TrialRow:
    """Run ``job`` in this process with a GIF recorder, save the GIF, return its row."""
    with Simulator(model, job.config) as sim:
        recorder = GifRecorder(job.config.timestep)
        trial = sim.trial(
            job.gait(), protocol.perturbation(job.seed), job.cycles, job.inverted, recorder
        )
        recorder.save(path)
    return trial_row(job, trial)
