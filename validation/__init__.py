"""PyBullet validation: dynamic trials, the simulated behaviour diagram, comparison plots."""

from validation.cell import CellResult, run_cell, run_cells
from validation.compare import Agreement, agreement, compare
from validation.health import Health, assess
from validation.sim import SimConfig, SimulationError, Simulator
from validation.state import Trial
from validation.store import TrialRow
from validation.sweep import TrialJob, run_job, sweep

__all__ = [
    "Agreement",
    "CellResult",
    "Health",
    "SimConfig",
    "SimulationError",
    "Simulator",
    "Trial",
    "TrialJob",
    "TrialRow",
    "agreement",
    "assess",
    "compare",
    "run_cell",
    "run_cells",
    "run_job",
    "sweep",
]
