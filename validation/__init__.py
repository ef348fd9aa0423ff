"""PyBullet validation: dynamic trials, the simulated behaviour diagram, comparison plots."""

from __future__ import annotations

from reduced._imports import lazy

_EXPORTS = {  # name → the module that defines it, imported on first use
    "Agreement": "validation.compare",
    "CellResult": "validation.cell",
    "Health": "validation.health",
    "SimConfig": "validation.sim",
    "SimulationError": "validation.sim",
    "Simulator": "validation.sim",
    "Trial": "validation.state",
    "TrialJob": "validation.trial_jobs",
    "TrialRow": "validation.store",
    "agreement": "validation.compare",
    "assess": "validation.health",
    "compare": "validation.compare",
    "run_cell": "validation.cell",
    "run_cells": "validation.cell",
    "run_job": "validation.trial_jobs",
    "sweep": "validation.sweep",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy(__name__, _EXPORTS)
